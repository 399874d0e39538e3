// noisy: imperfect sensing and communication, the realism knobs of
// Vasarhelyi's robotsim (docs/sensing.md).
//
// Which robots are in reach is decided on the states the host has (the truth
// in the simulator). Each of them is then *heard*: its state of `delay` ago
// (before t = 0: its start state) plus seeded Gaussian noise, or, when its
// packet is lost, the last state the observer received from it while that is
// at most max_age old; otherwise it is not perceived. Static closest points
// stay exact; moving obstacles get the noise (obstacle_noise) but no delay or
// loss. Every draw is keyed by (seed, step, observer, robot, component), so a
// view does not depend on threads or on which host makes it. All knobs at
// zero: exact() is true and the host uses the truth directly.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/sensing_model.hpp"

namespace gibbsflock {

namespace {
// Robot states kept for the delay, all robots together.
constexpr int64_t kMaxDelayHistory = 20'000'000;
}  // namespace

class NoisySensing final : public SensingModel {
 public:
  static const ParamBindings<NoisySensing>& bindings() {
    const double inf = std::numeric_limits<double>::infinity();
    static const ParamBindings<NoisySensing> b{
        {ParamSpec::real("position_noise", 0.0, "m", 0.0, inf,
                         "sigma of seeded Gaussian noise per axis on perceived positions of other robots"),
         &NoisySensing::position_noise_},
        {ParamSpec::real("velocity_noise", 0.0, "m/s", 0.0, inf, "sigma of the noise on perceived velocities"),
         &NoisySensing::velocity_noise_},
        {ParamSpec::real("delay", 0.0, "s", 0.0, inf, "age of every heard robot state; a multiple of time.dt"),
         &NoisySensing::delay_s_},
        {ParamSpec::real("packet_loss", 0.0, "", 0.0, 1.0,
                         "probability that a robot misses another robot's state in a step; the last state "
                         "received is used instead, with its age")
             .open_upper(),
         &NoisySensing::packet_loss_},
        {ParamSpec::positive("max_age", 0.5, "s", "a held state older than this is forgotten: that robot is not perceived"),
         &NoisySensing::max_age_},
        {ParamSpec::boolean("obstacle_noise", true, "apply the position and velocity noise to moving obstacles too"),
         &NoisySensing::obstacle_noise_},
        {ParamSpec::boolean("extrapolate", true,
                            "perceive a delayed or held state moved forward by its age at its heard velocity "
                            "(false: where it was when measured)"),
         &NoisySensing::extrapolate_},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    const SceneInfo& scene = ctx.scene();
    dt_ = scene.dt;
    limits_ = scene.limits;
    noise_ = SensingNoise(scene.seed);
    bindings().apply(p, *this);
    delay_ = delay_in_steps(p, delay_s_, dt_);
    const int64_t history = static_cast<int64_t>(scene.robot_count) * (delay_ + 1);
    if (history > kMaxDelayHistory)
      p.fail("delay", "the delay history would hold " + std::to_string(history) +
                          " robot states (robots x (delay/dt + 1)); at most " + std::to_string(kMaxDelayHistory));
    if (packet_loss_ > 0 && max_age_ + 1e-9 < delay_ * dt_)
      p.fail("max_age", "max_age is shorter than the delay: every held state would be too old to use");
  }

  bool exact() const override {
    return position_noise_ == 0.0 && velocity_noise_ == 0.0 && delay_ == 0 && packet_loss_ == 0.0;
  }

  void start(const SensingStart& s) override {
    const size_t n = s.start.size();
    n_ = static_cast<int>(n);
    initial_.assign(s.start.begin(), s.start.end());
    if (delay_ > 0) {
      history_.assign(n * static_cast<size_t>(delay_ + 1), RobotState{});
      history_u_.assign(history_.size(), Vec3::Zero());
    }
    heard_.resize(n);
    if (packet_loss_ > 0.0)
      for (size_t i = 0; i < n; ++i)
        if (i < s.observers.size() && s.observers[i]) heard_[i].reserve(std::min<size_t>(n - 1, 128));
  }

  void record(const SensingInput& in) override {
    if (delay_ == 0) return;
    const size_t slot = static_cast<size_t>(in.step % (delay_ + 1)) * static_cast<size_t>(n_);
    std::copy(in.states.begin(), in.states.end(), history_.begin() + static_cast<std::ptrdiff_t>(slot));
    std::copy(in.u_prev.begin(), in.u_prev.end(), history_u_.begin() + static_cast<std::ptrdiff_t>(slot));
  }

  void view(const SensingInput& in, const SensingTruth& truth, std::vector<Agent>& neighbours,
            std::vector<BetaPoint>& obstacles, SensingStats& stats) override {
    const int i = truth.observer;
    const size_t ui = static_cast<size_t>(i);
    for (const BetaPoint& b : truth.obstacles)
      if (!b.dynamic) obstacles.push_back(b);
    RobotState x;
    Vec3 u;
    double age = 0.0;
    for (int j : truth.neighbours)
      if (hear(in, i, j, x, u, age, stats)) {
        Agent a;
        a.id = j;
        a.state = x;
        a.u_prev = u;
        a.age = age;
        neighbours.push_back(a);
      }
    for (int j : truth.others)
      if (hear(in, i, j, x, u, age, stats)) {
        BetaPoint b;
        b.p = x.p;
        b.v = x.v;
        b.radius = limits_.radius;
        b.dynamic = true;
        b.source = -1;
        b.age = age;
        obstacles.push_back(b);
      }
    const Vec3& p = in.states[ui].p;
    for (size_t k = 0; k < in.moving.size(); ++k) {
      BetaPoint b = in.moving[k];
      if ((b.p - p).norm() > limits_.sensing_radius + b.radius) continue;
      if (obstacle_noise_) {
        const int key = n_ + static_cast<int>(k);  // moving obstacles draw after the robots
        if (position_noise_ > 0) b.p += position_noise_ * noise_.gaussian3(in.step, i, key, 0);
        if (velocity_noise_ > 0) b.v += velocity_noise_ * noise_.gaussian3(in.step, i, key, 3);
      }
      obstacles.push_back(b);
    }
    // Forget what is too old to be used again (keeps the list short).
    auto& heard = heard_[ui];
    if (packet_loss_ > 0.0)
      heard.erase(std::remove_if(heard.begin(), heard.end(),
                                 [&](const Heard& h) { return (in.step - h.stamp) * dt_ > max_age_ + 1e-9; }),
                  heard.end());
  }

 private:
  struct Heard {
    int32_t id = -1;
    int64_t stamp = 0;  // step the state was measured at
    RobotState state;   // as heard, noise included
    Vec3 u_prev = Vec3::Zero();
  };

  // Robot j as robot i hears it at in.step: measured delay steps ago, plus
  // noise, unless its packet is lost this step; then the last state received
  // is used while it is younger than max_age. False: not perceived.
  bool hear(const SensingInput& in, int i, int j, RobotState& x, Vec3& u, double& age, SensingStats& st) {
    const int64_t step = in.step;
    const size_t uj = static_cast<size_t>(j);
    const int d = delay_;
    auto& heard = heard_[static_cast<size_t>(i)];
    if (packet_loss_ == 0.0 || noise_.uniform(step, i, j, 7) >= packet_loss_) {
      if (d == 0) {
        x = in.states[uj];
        u = in.u_prev[uj];
      } else if (step < d) {  // before t = 0 the robots hovered at their start
        x = initial_[uj];
        u = Vec3::Zero();
      } else {
        const size_t slot = static_cast<size_t>((step - d) % (d + 1)) * static_cast<size_t>(n_);
        x = history_[slot + uj];
        u = history_u_[slot + uj];
      }
      if (position_noise_ > 0) x.p += position_noise_ * noise_.gaussian3(step, i, j, 0);
      if (velocity_noise_ > 0) x.v += velocity_noise_ * noise_.gaussian3(step, i, j, 3);
      age = d * dt_;
      ++st.heard;
      if (packet_loss_ > 0.0) {
        auto it = std::find_if(heard.begin(), heard.end(), [j](const Heard& h) { return h.id == j; });
        if (it == heard.end()) it = heard.insert(heard.end(), Heard{});
        *it = Heard{j, step - d, x, u};
      }
    } else {
      ++st.lost;
      auto it = std::find_if(heard.begin(), heard.end(), [j](const Heard& h) { return h.id == j; });
      if (it == heard.end() || (step - it->stamp) * dt_ > max_age_ + 1e-9) {
        ++st.dropped;
        return false;
      }
      ++st.held;
      x = it->state;
      u = it->u_prev;
      age = static_cast<double>(step - it->stamp) * dt_;
    }
    st.sum_age += age;
    st.max_age = std::max(st.max_age, age);
    if (extrapolate_) x.p += age * x.v;  // what a robot would do with a stamped message
    return true;
  }

  double position_noise_ = 0.0, velocity_noise_ = 0.0, packet_loss_ = 0.0, max_age_ = 0.5;
  bool obstacle_noise_ = true, extrapolate_ = true;
  double delay_s_ = 0.0;  // as declared; delay_ in steps
  int delay_ = 0;
  double dt_ = 0.05;
  Limits limits_;
  SensingNoise noise_;
  int n_ = 0;
  std::vector<RobotState> history_, initial_;  // ring of the last delay+1 steps' states, robot-major per slot
  std::vector<Vec3> history_u_;
  std::vector<std::vector<Heard>> heard_;  // per observer: the last state received from each robot (with packet loss)
};

}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::NoisySensing, "noisy",
                  "Gaussian noise, delay and packet loss with held states on what a robot perceives of the others")
