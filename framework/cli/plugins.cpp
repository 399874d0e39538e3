// gibbsflock plugins [--describe TYPE]: every plugin found, with its declared parameters.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "gibbsflock/cli/common.hpp"
#include "gibbsflock/params.hpp"
#include "gibbsflock/registry.hpp"

namespace gibbsflock::cli {

namespace {

void print_params(const std::vector<ParamSpec>& specs, int depth) {
  for (const auto& s : specs) {
    std::cout << std::string(static_cast<size_t>(4 + 2 * depth), ' ') << s.name << " (" << to_string(s.type);
    if (!s.unit.empty()) std::cout << ", " << s.unit;
    if (!s.plugin_kind.empty()) std::cout << ", kind " << s.plugin_kind;
    std::cout << ") default " << s.default_str();
    const std::string b = s.bounds_str();
    if (!b.empty()) std::cout << " " << b;
    std::cout << ": " << s.doc << "\n";
    if (!s.fields.empty()) print_params(s.fields, depth + 1);
  }
}

int describe_plugins(const Registry& reg, const std::string& only) {
  bool found = false;
  for (const PluginInfo* p : reg.all()) {
    if (!only.empty() && p->type != only) continue;
    found = true;
    std::cout << p->kind << " " << p->type << " - " << p->summary << "\n    library: " << p->library_path << "\n";
    if (p->parameters.empty()) std::cout << "    (no parameters)\n";
    print_params(p->parameters, 0);
  }
  if (!found) {
    std::cerr << "error: no plugin of type '" << only << "'\n";
    return kBadInput;
  }
  return kOk;
}

}  // namespace

Command plugins_command() {
  return options_command<std::string>(
      "plugins", "list the plugins found, with their parameters", kOrderPlugins,
      [](CLI::App& cmd, std::string& only) { cmd.add_option("--describe", only, "show one plugin type only"); },
      [](const std::string& only, Context& ctx) { return describe_plugins(ctx.registry, only); });
}

}  // namespace gibbsflock::cli
