// The gibbsflock command line: the global options, then one subcommand from the
// command list (gibbsflock/cli/command.hpp): the host's (run, compare, plan,
// plugins, validate: one file each beside this one) and those of the libraries
// linked in (tune from tuning/; sim, node and launch from framework/dds/).
//
// Exit codes: 0 done; 2 invalid input (scene, preset, option); 3 a plugin
// library could not be loaded; 4 a fault during the run (the result folder is
// marked failed); 5 the output cannot be written (folder, disk full, free space); 6 the figures
// could not be made; 130 interrupted by SIGINT/SIGTERM (the folder says where).
#include <CLI/CLI.hpp>
#include <iostream>
#include <utility>

#include "commands.hpp"
#include "gibbsflock/cli/common.hpp"
#include "gibbsflock/interrupt.hpp"
#include "gibbsflock/registry.hpp"

using namespace gibbsflock;

namespace gibbsflock::cli {

void register_host_commands(CommandList& list) {
  for (Command (*make)() : {run_command, compare_command, plan_command, plugins_command, validate_command, new_command})
    list.add(make());
}

}  // namespace gibbsflock::cli

int main(int argc, char** argv) {
  CLI::App app{"gibbsflock: multi-robot flocking in congested places (GRF predictive control and baselines)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("gibbsflock ") + GIBBSFLOCK_VERSION);
  std::vector<std::string> plugin_paths;
  app.add_option("--plugin-path", plugin_paths, "extra plugin folder, searched first; repeatable");
  app.footer(
      "Exit codes: 0 done, 2 invalid input, 3 plugin library not loadable, 4 fault during the run, 5 output folder "
      "unusable or full, 6 figures could not be made (the metrics are complete), 130 interrupted (SIGINT/SIGTERM).");

  cli::CommandList commands;
  cli::register_host_commands(commands);
  cli::register_library_commands(commands);
  cli::add_absent_commands(commands);
  struct Parsed {
    CLI::App* sub;
    cli::Action action;
    bool ends_on_signal;
  };
  std::vector<Parsed> actions;
  for (const cli::Command* c : commands.sorted()) {
    CLI::App* sub = app.add_subcommand(c->name, c->help);
    actions.push_back({sub, c->add(*sub), c->ends_on_signal});
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : cli::kBadInput;
  }

  Registry registry;
  try {
    registry = cli::make_registry(plugin_paths);
  } catch (const PluginLoadError& e) {
    return cli::report(e, cli::kPluginLoad);
  } catch (const ConfigError& e) {
    return cli::report(e, cli::kBadInput);
  }

  cli::Context ctx{registry, plugin_paths, argc, argv, commands};
  // A run ends honestly on SIGINT/SIGTERM, unless its command says otherwise (cli::Command).
  for (const Parsed& p : actions)
    if (p.sub->parsed() && p.ends_on_signal) install_interrupt_handlers();
  return cli::run_guarded([&] {
    for (const auto& [lib, why] : registry.load_failures()) std::cerr << "warning: " << why << "\n";
    for (const Parsed& p : actions)
      if (p.sub->parsed()) return p.action(ctx);
    return static_cast<int>(cli::kOk);
  });
}
