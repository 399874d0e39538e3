// Every robot's node (RobotNode) in this process, fed with the true states
// through the transport seam: what framework/dds does over the network, without
// the network. Tests compare it with the in-process run.
#pragma once
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "gibbsflock/node.hpp"
#include "gibbsflock/simulator.hpp"

namespace gibbsflock::testing {

class NodesInProcess : public CommandTransport {
 public:
  NodesInProcess(const LoadedScene& scene, const Registry& registry, int n) {
    for (int i = 0; i < n; ++i) nodes_.push_back(std::make_unique<RobotNode>(scene, registry, i));
  }
  std::string name() const override { return "nodes_in_process"; }
  void commands(const Simulation& sim, std::span<Vec3> u, std::span<ControlReport> report, std::span<double>) override {
    const size_t n = static_cast<size_t>(sim.robot_count());
    known_.assign(n, 1);
    HeardStates h;
    h.states = std::span<const RobotState>(sim.states().data(), n);
    h.u_prev = std::span<const Vec3>(sim.u_prev().data(), n);
    h.group = std::span<const int>(sim.robot_group().data(), n);
    h.known = std::span<const uint8_t>(known_.data(), n);
    for (size_t i = 0; i < n; ++i) u[i] = nodes_[i]->compute(sim.step_index(), h, report[i]);
    last_.assign(u.begin(), u.end());
  }
  const RobotNode& node(int i) const { return *nodes_[static_cast<size_t>(i)]; }
  // The commands of the last step, as the nodes returned them (before the plant saturates them).
  const std::vector<Vec3>& last_commands() const { return last_; }
  // What every node's own robot heard through its sensing model, summed.
  SensingStats sensing_stats() const {
    SensingStats total;
    for (const auto& node : nodes_) total.add(node->sensing_stats());
    return total;
  }

 private:
  std::vector<std::unique_ptr<RobotNode>> nodes_;
  std::vector<uint8_t> known_;
  std::vector<Vec3> last_;
};

}  // namespace gibbsflock::testing
