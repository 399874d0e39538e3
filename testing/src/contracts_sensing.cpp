// The sensing models' contracts (contracts.hpp): views within the truth,
// consistent counters, the same views whatever the observers' order, no
// allocation once the buffers are sized.
#include <algorithm>
#include <bit>
#include <functional>
#include <tuple>

#include "contract_support.hpp"
#include "gibbsflock/testing/alloc_counter.hpp"

namespace gibbsflock::testing {

using namespace internal;

namespace {

// A small world that moves: two groups of `per_group` robots crossing near the
// arena's middle, one moving obstacle and one static point per robot, the
// truth computed by brute force as the host's perception does.
class SensingWorld {
 public:
  SensingWorld(uint64_t seed, int per_group, const Limits& limits) : rnd_(seed), limits_(limits) {
    const int n = 2 * per_group;
    for (int i = 0; i < n; ++i) {
      group_.push_back(i < per_group ? 0 : 1);
      RobotState x;
      x.p = Vec3(8.0, 0.0, 1.5) + rnd_.in_ball(0.6);
      x.v = rnd_.in_ball(limits.v_max);
      states_.push_back(x);
      u_prev_.push_back(rnd_.in_ball(limits.u_max));
    }
    start_ = states_;
    observers_.assign(static_cast<size_t>(n), 1);
  }
  int robots() const { return static_cast<int>(states_.size()); }
  SensingStart start() const { return {start_, group_, observers_}; }

  // Moves every robot by one step of dt with a random bounded change of velocity.
  void advance(int64_t step, double dt) {
    step_ = step;
    for (size_t i = 0; i < states_.size(); ++i) {
      u_prev_[i] = rnd_.in_ball(limits_.u_max);
      states_[i].v += dt * u_prev_[i];
      if (states_[i].v.norm() > limits_.v_max) states_[i].v *= limits_.v_max / states_[i].v.norm();
      states_[i].p += dt * states_[i].v;
      states_[i].p = Vec3(8.0, 0.0, 1.5) + (states_[i].p - Vec3(8.0, 0.0, 1.5)).cwiseMax(-0.8).cwiseMin(0.8);
    }
    moving_.assign(1, BetaPoint{});
    moving_[0].p = Vec3(8.0 + 0.5 * std::sin(0.1 * static_cast<double>(step)), 0.2, 1.5);
    moving_[0].v = Vec3(0.05 * std::cos(0.1 * static_cast<double>(step)), 0.0, 0.0);
    moving_[0].radius = 0.15;
    moving_[0].dynamic = true;
    moving_[0].source = 0;
  }
  SensingInput input(double dt) const { return {step_, static_cast<double>(step_) * dt, states_, u_prev_, moving_}; }

  // Robot i's true perception of the current states.
  void truth(int i, std::vector<int>& nb, std::vector<int>& others, std::vector<BetaPoint>& obstacles) const {
    nb.clear();
    others.clear();
    obstacles.clear();
    const Vec3& p = states_[static_cast<size_t>(i)].p;
    BetaPoint wall;  // a static closest point below the robot
    wall.p = Vec3(p.x(), p.y(), 1.0);
    obstacles.push_back(wall);
    for (int j = 0; j < robots(); ++j) {
      if (j == i) continue;
      const double d = (states_[static_cast<size_t>(j)].p - p).norm();
      if (group_[static_cast<size_t>(j)] == group_[static_cast<size_t>(i)]) {
        if (d <= limits_.sensing_radius) nb.push_back(j);
      } else if (d <= limits_.sensing_radius + limits_.radius) {
        others.push_back(j);
        BetaPoint b;
        b.p = states_[static_cast<size_t>(j)].p;
        b.v = states_[static_cast<size_t>(j)].v;
        b.radius = limits_.radius;
        b.dynamic = true;
        obstacles.push_back(b);
      }
    }
    for (const BetaPoint& m : moving_)
      if ((m.p - p).norm() <= limits_.sensing_radius + m.radius) obstacles.push_back(m);
  }

 private:
  RandomInputs rnd_;
  Limits limits_;
  int64_t step_ = 0;
  std::vector<int> group_;
  std::vector<uint8_t> observers_;
  std::vector<RobotState> states_, start_;
  std::vector<Vec3> u_prev_;
  std::vector<BetaPoint> moving_;
};

// One observer's view, comparable bit for bit (obstacles in a canonical order:
// the host sorts them, so their order is free).
struct View {
  std::vector<Agent> neighbours;
  std::vector<BetaPoint> obstacles;
  SensingStats stats;
};

std::vector<double> bits_of(const BetaPoint& b) {
  return {b.p.x(), b.p.y(), b.p.z(), b.v.x(), b.v.y(), b.v.z(), b.radius, b.dynamic ? 1.0 : 0.0,
          static_cast<double>(b.source), b.age};
}
bool same_view(const View& a, const View& b) {
  if (a.neighbours.size() != b.neighbours.size() || a.obstacles.size() != b.obstacles.size()) return false;
  for (size_t k = 0; k < a.neighbours.size(); ++k) {
    const Agent &x = a.neighbours[k], &y = b.neighbours[k];
    if (x.id != y.id || !same_bits(x.state.p, y.state.p) || !same_bits(x.state.v, y.state.v) ||
        !same_bits(x.u_prev, y.u_prev) || std::bit_cast<uint64_t>(x.age) != std::bit_cast<uint64_t>(y.age))
      return false;
  }
  auto sorted = [](const std::vector<BetaPoint>& v) {
    std::vector<std::vector<double>> s;
    for (const BetaPoint& b : v) s.push_back(bits_of(b));
    std::sort(s.begin(), s.end(), [](const auto& l, const auto& r) {
      return std::lexicographical_compare(l.begin(), l.end(), r.begin(), r.end(), [](double x, double y) {
        return std::bit_cast<uint64_t>(x) < std::bit_cast<uint64_t>(y);
      });
    });
    return s;
  };
  const auto sa = sorted(a.obstacles), sb = sorted(b.obstacles);
  for (size_t k = 0; k < sa.size(); ++k)
    if (!same_bits(sa[k].data(), sb[k].data(), sa[k].size())) return false;
  return std::tie(a.stats.heard, a.stats.lost, a.stats.held, a.stats.dropped) ==
         std::tie(b.stats.heard, b.stats.lost, b.stats.held, b.stats.dropped);
}

constexpr int kPerGroup = 4;

// How drive() steps the world: the world's seed offset, steps, the observers'
// order, and what wraps each view() call (nothing, or an allocation count).
struct Drive {
  uint64_t seed_offset = 20;
  int steps = 10;
  bool reverse_observers = false;
};
inline void plain_call(int64_t, const std::function<void()>& view) { view(); }

// Runs the world through the model: around(step, view) makes each view() call,
// then fn(step, observer, view, true neighbours, true others).
template <class Fn, class Around = decltype(&plain_call)>
void drive(SensingModel& m, const ContractOptions& o, const Drive& d, Fn&& fn, Around around = &plain_call) {
  const double dt = default_scene().dt;
  SensingWorld w(o.seed + d.seed_offset, kPerGroup, o.limits);
  m.start(w.start());
  std::vector<int> nb, others;
  std::vector<BetaPoint> truth_obstacles;
  View v;
  v.neighbours.reserve(static_cast<size_t>(w.robots()));
  v.obstacles.reserve(static_cast<size_t>(w.robots()) + 4);
  for (int64_t step = 0; step < d.steps; ++step) {
    w.advance(step, dt);
    const SensingInput in = w.input(dt);
    m.record(in);
    for (int k = 0; k < w.robots(); ++k) {
      const int i = d.reverse_observers ? w.robots() - 1 - k : k;
      w.truth(i, nb, others, truth_obstacles);
      v.neighbours.clear();
      v.obstacles.clear();
      v.stats = SensingStats{};
      around(step, [&] { m.view(in, SensingTruth{i, nb, others, truth_obstacles}, v.neighbours, v.obstacles, v.stats); });
      fn(step, i, v, nb, others);
    }
  }
}

bool skip_exact(Findings& f, const SensingModel& m) {
  if (!m.exact()) return false;
  f.skipped = "exact(): the host never asks an exact model for a view";
  return true;
}

}  // namespace

Findings sensing_within_truth(SensingModel& m, const ContractOptions& o) {
  Findings f("sensing.within_truth");
  if (skip_exact(f, m)) return f;
  const int steps = std::max(10, o.trials);
  guarded(f, "the views", [&] {
    drive(m, o, Drive{20, steps, false}, [&](int64_t step, int i, const View& v, const std::vector<int>& nb,
                                  const std::vector<int>& others) {
      const std::string at = "view(step " + std::to_string(step) + ", observer " + std::to_string(i) + ")";
      for (const Agent& a : v.neighbours) {
        f.expect(std::find(nb.begin(), nb.end(), a.id) != nb.end(), [&] {
          return at + " heard robot " + std::to_string(a.id) + ", which is not among its true neighbours";
        });
        f.expect(a.state.p.allFinite() && a.state.v.allFinite() && a.u_prev.allFinite() && a.age >= 0.0 &&
                     std::isfinite(a.age),
                 [&] { return at + ": neighbour " + std::to_string(a.id) + " has a non-finite state or a negative age"; });
      }
      const int64_t robots_seen = static_cast<int64_t>(v.neighbours.size()) +
                                  std::count_if(v.obstacles.begin(), v.obstacles.end(),
                                                [](const BetaPoint& b) { return b.dynamic && b.source < 0; });
      f.expect(robots_seen <= static_cast<int64_t>(nb.size() + others.size()), [&] {
        return at + " perceives " + std::to_string(robots_seen) + " robots; " +
               std::to_string(nb.size() + others.size()) + " are in reach";
      });
      for (const BetaPoint& b : v.obstacles)
        f.expect(b.p.allFinite() && b.v.allFinite() && b.radius >= 0.0 && (!b.dynamic || b.radius > 0.0) && b.age >= 0.0,
                 [&] { return at + ": a beta-point is non-finite, has a negative radius or age, or is dynamic with radius 0"; });
      const SensingStats& s = v.stats;
      f.expect(s.lost == s.held + s.dropped && s.heard >= 0 && s.held >= 0 && s.dropped >= 0, [&] {
        return at + " counted lost " + std::to_string(s.lost) + " = held " + std::to_string(s.held) + " + dropped " +
               std::to_string(s.dropped) + " does not hold";
      });
      f.expect(s.heard + s.held >= robots_seen && s.sum_age >= 0.0, [&] {
        return at + " used " + std::to_string(robots_seen) + " robot states but counted heard " + std::to_string(s.heard) +
               " + held " + std::to_string(s.held);
      });
    });
  });
  return f;
}

Findings sensing_order_independent(SensingModel& a, SensingModel& b, const ContractOptions& o) {
  Findings f("sensing.order_independent");
  if (skip_exact(f, a)) return f;
  const int steps = std::max(10, o.trials);
  std::vector<View> forward;
  guarded(f, "the views in robot order", [&] {
    drive(a, o, Drive{20, steps, false}, [&](int64_t, int, const View& v, const std::vector<int>&, const std::vector<int>&) {
      forward.push_back(v);
    });
  });
  size_t k = 0;
  const int n = 2 * kPerGroup;
  guarded(f, "the views in reverse order", [&] {
    drive(b, o, Drive{20, steps, true}, [&](int64_t step, int i, const View& v, const std::vector<int>&, const std::vector<int>&) {
      const size_t same = static_cast<size_t>(step) * static_cast<size_t>(n) + static_cast<size_t>(i);
      ++k;
      if (same >= forward.size()) return;
      f.expect(same_view(forward[same], v), [&] {
        return "view(step " + std::to_string(step) + ", observer " + std::to_string(i) +
               ") differs between two objects built from the same entry when the observers are asked in another "
               "order (a view may depend only on its inputs and the seed)";
      });
    });
  });
  return f;
}

Findings sensing_no_allocation(SensingModel& m, const ContractOptions& o) {
  Findings f("sensing.no_allocation");
  if (skip_exact(f, m)) return f;
  if (!allocation_counting()) {
    f.skipped = "allocations are not counted in this build (sanitizers)";
    return f;
  }
  const int warm = std::max(10, o.trials / 2);
  long allocations = 0;
  int64_t first = -1;
  auto counted = [&](int64_t step, const std::function<void()>& view) {
    const AllocationScope scope;
    view();
    if (step < warm || scope.count() == 0) return;
    allocations += scope.count();
    if (first < 0) first = step;
  };
  auto nothing = [](int64_t, int, const View&, const std::vector<int>&, const std::vector<int>&) {};
  guarded(f, "the views", [&] { drive(m, o, Drive{21, 2 * warm, false}, nothing, counted); });
  f.expect(allocations == 0, [&] {
    return "view() allocated " + std::to_string(allocations) + " time(s) after a warm-up of " + std::to_string(warm) +
           " steps (first at step " + std::to_string(first) + "), with the output buffers reserved for every robot";
  });
  return f;
}

}  // namespace gibbsflock::testing
