// The subcommands of the gibbsflock command line, as a list.
//
// Every library that brings subcommands has one registration function,
// `void NS::register_cli_commands(gibbsflock::cli::CommandList&)`, and declares it
// in CMake with gibbsflock_cli_commands(TARGET lib SOURCES ... FUNCTION NS::register_cli_commands)
// (cmake/GibbsflockCli.cmake). framework/cli/CMakeLists.txt links those libraries
// into `gibbsflock` and generates the function that calls each registration in
// turn: no static initialiser (which a static library would lose), no #ifdef.
//
// The host's own commands (run, compare, plan, validate, plugins) register in
// framework/cli; tuning/ registers `tune` and `compare --tuned`; framework/dds/
// registers sim, node and launch. A command of the full build that this build
// lacks is still listed and says so (exit 2).
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "gibbsflock/cli/fwd.hpp"

namespace gibbsflock::cli {

class CommandList;

// What a command's action gets once the command line is parsed.
struct Context {
  Registry& registry;                            // the plugins found (--plugin-path, ...)
  const std::vector<std::string>& plugin_paths;  // --plugin-path folders, in order
  int argc;                                      // the whole command line
  char** argv;
  const CommandList& commands;                   // for hooks such as compare_tuned()
};

// Runs the command: returns the exit code, throws for errors (main maps them to exit codes).
using Action = std::function<int(Context&)>;

struct Command {
  std::string name;  // the subcommand: gibbsflock NAME ...
  std::string help;  // one line, for gibbsflock --help
  int order = 0;     // place in gibbsflock --help (ascending; see the orders in command.cpp)
  // Declares the options on the subcommand and returns the action that reads them.
  std::function<Action(CLI::App& cmd)> add;
  // A run ends honestly on SIGINT/SIGTERM (interrupt.hpp); false for a command that must die on
  // the signal (a robot's node) or handles it itself (a launcher forwarding it to its children).
  bool ends_on_signal = true;
};

// The usual command: `declare(cmd, args)` puts its options on the subcommand, filling one Args that
// the action reads: `run(args, ctx)`, or `run(cmd, args, ctx)` where it asks which options were given.
template <class Args, class Declare, class Run>
Command options_command(std::string name, std::string help, int order, Declare declare, Run run) {
  return Command{std::move(name), std::move(help), order, [declare, run](CLI::App& cmd) -> Action {
                   auto args = std::make_shared<Args>();
                   declare(cmd, *args);
                   return [args, run, &cmd](Context& ctx) -> int {
                     if constexpr (std::is_invocable_v<Run, const CLI::App&, Args&, Context&>)
                       return run(cmd, *args, ctx);
                     else
                       return run(*args, ctx);
                   };
                 },
                 true};
}

// `compare --tuned DIR,...`: what a tuned folder adds to a comparison (tuning/ provides it).
struct TunedControllers {
  std::map<std::string, std::string> preset_files;                   // SceneOptions::preset_files
  std::map<std::string, std::map<std::string, std::string>> group_controllers;  // label -> SceneOptions::group_controllers
  std::map<std::string, std::string> sources;                        // label -> its preset file, for the user
};
// Adds each folder's controllers to `controllers` (right after their defaults); throws ConfigError.
using TunedResolver = std::function<TunedControllers(const std::vector<std::string>& dirs, std::vector<std::string>& controllers)>;

class CommandList {
 public:
  void add(Command command);  // a second command of the same name is a programming error (throws std::logic_error)
  bool has(const std::string& name) const;
  // The commands in --help order.
  std::vector<const Command*> sorted() const;

  void set_compare_tuned(TunedResolver resolver) { compare_tuned_ = std::move(resolver); }
  const TunedResolver& compare_tuned() const { return compare_tuned_; }  // empty: tuning is not in this build

 private:
  std::vector<Command> commands_;
  TunedResolver compare_tuned_;
};

// The places in --help of the commands of the full build.
enum Order { kOrderRun = 10, kOrderCompare = 20, kOrderPlan = 30, kOrderTune = 40, kOrderPlugins = 50,
             kOrderSim = 60, kOrderNode = 70, kOrderLaunch = 80, kOrderValidate = 90,
             kOrderNew = 100 };

// The message of a command (or option) that needs a part this build lacks.
extern const char* const kNoTuningBuild;
extern const char* const kNoDdsBuild;

// Lists every command of the full build that `list` lacks (tune, sim, node, launch) as one that
// accepts anything and fails with exit 2, naming the build option that brings it.
void add_absent_commands(CommandList& list);

// The host's commands (framework/cli) and the generated call of every linked library's registration.
void register_host_commands(CommandList& list);
void register_library_commands(CommandList& list);

}  // namespace gibbsflock::cli
