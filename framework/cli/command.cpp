// The command list (gibbsflock/cli/command.hpp) and the commands of the full build that this build lacks.
#include "gibbsflock/cli/command.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <stdexcept>

#include "gibbsflock/params.hpp"

namespace gibbsflock::cli {

const char* const kNoTuningBuild =
    "this gibbsflock was built without tuning (NLopt or Ceres not found): install libnlopt-dev and libceres-dev and "
    "configure with -DGIBBSFLOCK_TUNING=ON";
const char* const kNoDdsBuild =
    "this gibbsflock was built without the distributed mode (Cyclone DDS not found): install cyclonedds-dev and "
    "cyclonedds-tools and configure with -DGIBBSFLOCK_DDS=ON";

void CommandList::add(Command command) {
  if (has(command.name)) throw std::logic_error("gibbsflock command '" + command.name + "' registered twice");
  commands_.push_back(std::move(command));
}

bool CommandList::has(const std::string& name) const {
  return std::any_of(commands_.begin(), commands_.end(), [&](const Command& c) { return c.name == name; });
}

std::vector<const Command*> CommandList::sorted() const {
  std::vector<const Command*> out;
  for (const auto& c : commands_) out.push_back(&c);
  std::stable_sort(out.begin(), out.end(), [](const Command* a, const Command* b) { return a->order < b->order; });
  return out;
}

namespace {

// A command that takes any arguments and fails as its part of the build is missing.
Command absent(const std::string& name, int order, const std::string& help, const char* message) {
  return Command{name, help, order, [name, message](CLI::App& cmd) -> Action {
                   cmd.allow_extras();
                   cmd.prefix_command();
                   return [name, message](Context&) -> int { throw ConfigError(SourceLoc{name, 0, 0}, "", message); };
                 },
                 true};
}

}  // namespace

void add_absent_commands(CommandList& list) {
  const std::string tuning = " [not in this build: -DGIBBSFLOCK_TUNING=ON]";
  const std::string dds = " [not in this build: -DGIBBSFLOCK_DDS=ON]";
  const Command all[] = {
      absent("tune", kOrderTune, "tune a controller's gains on a scene (NLopt or Ceres); docs/tuning.md" + tuning,
             kNoTuningBuild),
      absent("sim", kOrderSim, "the physics, clock and recorder of a distributed run" + dds, kNoDdsBuild),
      absent("node", kOrderNode, "one robot's controller in its own process" + dds, kNoDdsBuild),
      absent("launch", kOrderLaunch, "the simulator and one node per robot on this machine" + dds, kNoDdsBuild),
  };
  for (const auto& c : all)
    if (!list.has(c.name)) list.add(c);
}

}  // namespace gibbsflock::cli
