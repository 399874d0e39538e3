// The `external` controller: a group whose commands come from outside the
// process's controllers, set each step by whoever steps the simulation
// (gibbsflock.Simulation.set_commands, over Simulation::set_commands). The
// simulation never asks these robots' controllers; this one only names the
// group's controller in the scene. It ships with the Python module (in its
// `plugins` folder), so the command line, which has no one to set the
// commands, does not find it.
#include <stdexcept>

#include "gibbsflock/controller.hpp"

namespace gibbsflock {
namespace {

class ExternalController final : public Controller {
 public:
  void configure(const Params& params, const BuildContext& ctx) override { (void)params, (void)ctx; }

  Vec3 compute(const Observation& obs, ControlReport& report) override {
    (void)obs, (void)report;
    throw std::runtime_error(
        "an external controller takes its commands from outside: step the scene with gibbsflock.Simulation and "
        "set them with set_commands (SimulationOptions::external_groups in C++)");
  }
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::ExternalController, "external",
                  "commands set from outside each step (gibbsflock.Simulation.set_commands); no control law")
