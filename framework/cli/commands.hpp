// The host's subcommands, one file each (registered by register_host_commands in main.cpp).
#pragma once
#include "gibbsflock/cli/command.hpp"

namespace gibbsflock::cli {

Command run_command();       // run.cpp: one run, or a sweep (--sweep)
Command compare_command();   // compare.cpp
Command plan_command();      // plan.cpp
Command plugins_command();   // plugins.cpp
Command validate_command();  // validate.cpp
Command new_command();       // new.cpp: a plugin project (scaffold.cpp)

}  // namespace gibbsflock::cli
