// The simulator's side of the distributed mode: a CommandTransport that
// publishes every robot's state each step and collects the nodes' commands.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <optional>
#include <thread>

#include "common.hpp"
#include "gibbsflock/simulator.hpp"

namespace gibbsflock::dds {

namespace {

struct RobotLink {
  std::string name;  // GROUP/INDEX
  bool hello = false;
  bool lost = false;
  bool gone = false;  // its command writer is gone
  int64_t lost_step = -1;
  std::string lost_reason;
  int consecutive_timeouts = 0;
  // The newest command received.
  int64_t seq = -2;
  Vec3 u = Vec3::Zero();
  ControlReport report;
  double compute_seconds = 0.0;
  int64_t applied_seq = -2;  // the command applied last
  // Counters.
  int64_t commands = 0, timeouts = 0, braked = 0, late = 0, stale = 0, applied = 0;
  double command_age_sum = 0.0;  // [ticks], applied commands (realtime)
  int64_t command_age_max = 0;
  double command_wall_sum = 0.0, command_wall_max = 0.0;  // publication to arrival [s]
  // As the node reported them.
  int64_t used = 0, held = 0, lost_states = 0, dropped = 0, received = 0;
  double age_sum = 0.0, age_max = 0.0, wall_age_sum = 0.0, wall_age_max = 0.0, uptime = 0.0;
  SensingStats sensing;  // the scene's sensing model in the node, for its robot (totals)
};

struct Event {
  std::string kind;  // node_lost, timeout
  int robot;
  int64_t step;
  double t;
  std::string detail;
};

// The mean (scale sum / count, 0 without any) and the largest value (scale max).
MeanMax mean_max(double sum, double max, double count, double scale = 1.0) {
  MeanMax m;
  m.mean = count > 0 ? scale * sum / count : 0.0;
  m.max = scale * max;
  return m;
}

// What a node's sensing model counted: none when the scene's sensing is exact.
std::optional<SensingStats> sensing_counts(bool exact, const SensingStats& st) {
  return exact ? std::nullopt : std::optional<SensingStats>(st);
}

// States a node received per second of its uptime.
double state_rate(const RobotLink& r) { return r.uptime > 0 ? static_cast<double>(r.received) / r.uptime : 0.0; }

class SimTransport final : public CommandTransport {
 public:
  explicit SimTransport(const SimOptions& o) : o_(o) {}
  ~SimTransport() override = default;
  std::string name() const override { return "dds"; }
  void start(const Simulation& sim) override;
  void commands(const Simulation& sim, std::span<Vec3> u, std::span<ControlReport> report,
                std::span<double> compute_seconds) override;
  void stop(const Simulation& sim) override;
  TransportStats stats() const override;

 private:
  void publish_tick(const Simulation& sim, int32_t phase);
  void publish_states(const Simulation& sim);
  void drain();
  void mark_lost(int i, int64_t step, double t, const std::string& why);
  bool all_answered(int64_t k) const;
  Vec3 lockstep_command(const Simulation& sim, int i, int64_t k, const Vec3& brake, ControlReport& report,
                        double& compute_seconds);
  Vec3 realtime_command(RobotLink& r, int64_t k, const Vec3& brake, ControlReport& report, double& compute_seconds);
  RobotLinkStats robot_stats(const RobotLink& r) const;
  void fill_mode(LinkStats& l) const;
  void fill_node_totals(LinkStats& l) const;
  MeanMax state_age_ms(int64_t used) const;
  // A counter summed, or its largest value, over the robots (in robot order).
  template <class T>
  T sum(T RobotLink::*counter) const {
    T total{};
    for (const auto& r : robots_) total += r.*counter;
    return total;
  }
  template <class T>
  T most(T RobotLink::*counter) const {
    T largest{};
    for (const auto& r : robots_) largest = std::max(largest, r.*counter);
    return largest;
  }

  SimOptions o_;
  std::unique_ptr<Participant> pp_;
  dds_entity_t state_wr_ = 0, tick_wr_ = 0, cmd_rd_ = 0, ws_ = 0, cond_ = 0;
  int n_ = 0;
  double dt_ = 0.05;
  std::vector<RobotLink> robots_;
  std::map<dds_instance_handle_t, int> instance_robot_;
  std::vector<Event> events_;
  std::vector<gibbsflock_msg_Command> buf_;
  std::vector<void*> ptrs_;
  std::vector<dds_sample_info_t> infos_;
  std::vector<double> wall_age_max_samples_;  // per command: the oldest state it used [s]
  bool started_ = false, stopped_ = false, exact_sensing_ = true;
  int64_t step_ = 0;
  double t_sim_ = 0.0;
  double wall_start_ = 0.0, wall_end_ = 0.0, wait_seconds_ = 0.0, next_deadline_ = 0.0;
  int64_t ticks_ = 0, states_published_ = 0, commands_received_ = 0, late_ticks_ = 0;
};

void SimTransport::start(const Simulation& sim) {
  n_ = sim.robot_count();
  dt_ = sim.dt();
  exact_sensing_ = sim.sensing_model().exact();
  const double wait0 = wall_now();
  pp_ = std::make_unique<Participant>(o_.connection);
  dds_qos_t* sq = state_qos(o_.mode);
  dds_qos_t* cq = command_qos(o_.mode);
  dds_qos_t* tq = tick_qos();
  state_wr_ = check_entity(dds_create_writer(pp_->handle(), pp_->state_topic(), sq, nullptr), "state writer");
  tick_wr_ = check_entity(dds_create_writer(pp_->handle(), pp_->tick_topic(), tq, nullptr), "tick writer");
  cmd_rd_ = check_entity(dds_create_reader(pp_->handle(), pp_->command_topic(), cq, nullptr), "command reader");
  dds_delete_qos(sq);
  dds_delete_qos(cq);
  dds_delete_qos(tq);
  ws_ = check_entity(dds_create_waitset(pp_->handle()), "waitset");
  cond_ = check_entity(dds_create_readcondition(cmd_rd_, DDS_ANY_STATE), "read condition");
  check(dds_waitset_attach(ws_, cond_, 0), "waitset attach");
  buf_.resize(static_cast<size_t>(std::max(64, 4 * n_)));
  ptrs_.resize(buf_.size());
  infos_.resize(buf_.size());
  for (size_t k = 0; k < buf_.size(); ++k) ptrs_[k] = &buf_[k];
  wall_age_max_samples_.reserve(static_cast<size_t>(sim.total_steps() * n_ + 16));

  robots_.assign(static_cast<size_t>(n_), RobotLink{});
  for (const auto& g : sim.groups())
    for (int k = 0; k < g.count; ++k) robots_[static_cast<size_t>(g.first + k)].name = g.name + "/" + std::to_string(k);

  publish_tick(sim, gibbsflock_msg_PHASE_WAITING);
  if (!o_.quiet)
    std::cerr << "sim: waiting for " << n_ << " robot nodes on DDS domain " << o_.connection.domain << " ("
              << to_string(o_.mode) << ")\n";
  const double deadline = wall_now() + o_.start_timeout;
  for (;;) {
    drain();
    int ready = 0;
    for (const auto& r : robots_) ready += r.hello ? 1 : 0;
    dds_publication_matched_status_t pm{};
    dds_get_publication_matched_status(state_wr_, &pm);
    if (ready == n_ && static_cast<int>(pm.current_count) >= n_) break;
    if (wall_now() > deadline) {
      std::string missing;
      for (const auto& r : robots_)
        if (!r.hello) missing += (missing.empty() ? "" : ", ") + r.name;
      throw RunError("waited " + std::to_string(static_cast<int>(o_.start_timeout)) + " s for the robots' nodes; none from " +
                     (missing.empty() ? std::string("(all said hello, but their state readers did not match)") : missing) +
                     " (start one per robot: gibbsflock node SCENE --robot GROUP/INDEX --domain " +
                     std::to_string(o_.connection.domain) + ")");
    }
    dds_waitset_wait(ws_, nullptr, 0, DDS_MSECS(100));
  }
  if (!o_.quiet)
    std::cerr << "sim: all " << n_ << " nodes ready after " << static_cast<int>(1000 * (wall_now() - wait0)) << " ms\n";
  started_ = true;
  wall_start_ = wall_now();
  next_deadline_ = wall_start_;
  publish_tick(sim, gibbsflock_msg_PHASE_RUNNING);
}

void SimTransport::publish_tick(const Simulation& sim, int32_t phase) {
  gibbsflock_msg_Tick t{};
  t.seq = sim.step_index();
  t.stamp = sim.time();
  t.total = sim.total_steps();
  t.phase = phase;
  t.mode = o_.mode == Mode::kLockstep ? gibbsflock_msg_MODE_LOCKSTEP : gibbsflock_msg_MODE_REALTIME;
  t.rate = o_.rate;
  t.robots = sim.robot_count();
  check(dds_write(tick_wr_, &t), "tick write");
  ++ticks_;
}

void SimTransport::publish_states(const Simulation& sim) {
  const int64_t k = sim.step_index();
  const double t = sim.time();
  for (int i = 0; i < n_; ++i) {
    const size_t ui = static_cast<size_t>(i);
    gibbsflock_msg_RobotState m{};
    m.id = i;
    m.group = sim.robot_group()[ui];
    m.seq = k;
    m.stamp = t;
    const RobotState& x = sim.states()[ui];
    const Vec3& up = sim.u_prev()[ui];
    for (int a = 0; a < 3; ++a) {
      m.position[a] = x.p[a];
      m.velocity[a] = x.v[a];
      m.command[a] = up[a];
    }
    m.flags = robots_[ui].lost ? gibbsflock_msg_FLAG_LOST : 0u;
    check(dds_write(state_wr_, &m), "state write");
    ++states_published_;
  }
}

void SimTransport::mark_lost(int i, int64_t step, double t, const std::string& why) {
  RobotLink& r = robots_[static_cast<size_t>(i)];
  if (r.lost) return;
  r.lost = true;
  r.lost_step = step;
  r.lost_reason = why;
  events_.push_back(Event{"node_lost", i, step, t, why});
  if (!o_.quiet)
    std::cerr << "\nsim: the node of " << r.name << " is lost at step " << step << " (t = " << t << " s): " << why
              << "; the robot brakes and stays an obstacle\n";
}

// Takes every command waiting; keeps each robot's newest.
void SimTransport::drain() {
  for (;;) {
    const int got = dds_take(cmd_rd_, ptrs_.data(), infos_.data(), ptrs_.size(), static_cast<uint32_t>(ptrs_.size()));
    if (got <= 0) break;
    const int64_t now_ns = dds_time();
    for (int s = 0; s < got; ++s) {
      const dds_sample_info_t& info = infos_[static_cast<size_t>(s)];
      if (!info.valid_data) {
        if (info.instance_state != DDS_IST_ALIVE) {
          auto it = instance_robot_.find(info.instance_handle);
          if (it == instance_robot_.end()) continue;
          robots_[static_cast<size_t>(it->second)].gone = true;
          if (started_ && !stopped_) mark_lost(it->second, step_, t_sim_, "its writer is no longer alive (process gone)");
          else if (!started_) robots_[static_cast<size_t>(it->second)].hello = false;
        }
        continue;
      }
      const gibbsflock_msg_Command& c = buf_[static_cast<size_t>(s)];
      if (c.id < 0 || c.id >= n_) continue;
      instance_robot_[info.instance_handle] = c.id;
      RobotLink& r = robots_[static_cast<size_t>(c.id)];
      if (c.seq == -1) {
        r.hello = true;
        continue;
      }
      ++commands_received_;
      ++r.commands;
      const double wall = std::max(0.0, static_cast<double>(now_ns - info.source_timestamp) * 1e-9);
      r.command_wall_sum += wall;
      r.command_wall_max = std::max(r.command_wall_max, wall);
      r.used += c.used;
      r.held += c.held;
      r.lost_states += c.lost;
      r.dropped += c.dropped;
      r.age_sum += c.age_sum;
      r.age_max = std::max(r.age_max, c.age_max);
      r.wall_age_sum += c.wall_age_sum;
      r.wall_age_max = std::max(r.wall_age_max, c.wall_age_max);
      r.received = c.received;
      r.uptime = c.uptime;
      if (c.used > 0) wall_age_max_samples_.push_back(c.wall_age_max);
      if (c.seq <= r.seq) continue;
      r.seq = c.seq;
      r.u = Vec3(c.u[0], c.u[1], c.u[2]);
      r.report.candidates = c.candidates;
      r.report.iterations = c.iterations;
      r.report.energy_evaluations = c.energy_evaluations;
      r.compute_seconds = c.compute_seconds;
      r.sensing = SensingStats{c.sensing_heard, c.sensing_lost, c.sensing_held,
                               c.sensing_dropped, c.sensing_age_sum, c.sensing_age_max};
    }
  }
}

bool SimTransport::all_answered(int64_t k) const {
  for (const auto& r : robots_)
    if (!r.lost && r.seq < k) return false;
  return true;
}

void SimTransport::commands(const Simulation& sim, std::span<Vec3> u, std::span<ControlReport> report,
                            std::span<double> compute_seconds) {
  const int64_t k = sim.step_index();
  step_ = k;
  t_sim_ = sim.time();
  const bool lockstep = o_.mode == Mode::kLockstep;
  const double period = dt_ / o_.rate;
  if (!lockstep) {
    // Tick k is due at start + k period; a simulator that fell behind by more than a period starts afresh.
    const double now = wall_now();
    if (now > next_deadline_ + period) {
      ++late_ticks_;
      next_deadline_ = now;
    }
  }
  if (k > 0 && k % std::max<int64_t>(1, std::llround(1.0 / dt_)) == 0) publish_tick(sim, gibbsflock_msg_PHASE_RUNNING);
  publish_states(sim);
  const double w0 = wall_now();
  if (lockstep) {
    const double deadline = w0 + o_.timeout;
    for (;;) {
      drain();
      if (all_answered(k)) break;
      const double left = deadline - wall_now();
      if (left <= 0) break;
      dds_waitset_wait(ws_, nullptr, 0, static_cast<dds_duration_t>(std::min(left, 0.2) * 1e9));
    }
  } else {
    next_deadline_ += period;
    for (;;) {
      const double left = next_deadline_ - wall_now();
      if (left <= 0) break;
      dds_waitset_wait(ws_, nullptr, 0, static_cast<dds_duration_t>(left * 1e9));
      drain();
    }
    drain();
  }
  wait_seconds_ += wall_now() - w0;
  for (int i = 0; i < n_; ++i) {
    const size_t ui = static_cast<size_t>(i);
    RobotLink& r = robots_[ui];
    const Vec3 brake = -sim.states()[ui].v / dt_;  // the plant saturates it at u_max
    if (r.lost) {
      u[ui] = brake;
      ++r.braked;
    } else if (lockstep) {
      u[ui] = lockstep_command(sim, i, k, brake, report[ui], compute_seconds[ui]);
    } else {
      u[ui] = realtime_command(r, k, brake, report[ui], compute_seconds[ui]);
    }
  }
}

// Lockstep: robot i's command for step k, or braking (a timeout) if none came.
Vec3 SimTransport::lockstep_command(const Simulation& sim, int i, int64_t k, const Vec3& brake, ControlReport& report,
                                    double& compute_seconds) {
  RobotLink& r = robots_[static_cast<size_t>(i)];
  if (r.seq >= k) {
    report = r.report;
    compute_seconds = r.compute_seconds;
    r.consecutive_timeouts = 0;
    ++r.applied;
    return r.u;
  }
  ++r.braked;
  ++r.timeouts;
  ++r.consecutive_timeouts;
  if (events_.size() < 1000)
    events_.push_back(Event{"timeout", i, k, sim.time(), "no command within " + std::to_string(o_.timeout) + " s: braked"});
  if (!o_.quiet) std::cerr << "\nsim: no command from " << r.name << " for step " << k << " within the timeout; it brakes\n";
  if (r.consecutive_timeouts >= o_.lost_after)
    mark_lost(i, k, sim.time(), "no command for " + std::to_string(r.consecutive_timeouts) + " ticks in a row");
  return brake;
}

// Realtime: the newest command while it is at most `hold` old, else braking.
Vec3 SimTransport::realtime_command(RobotLink& r, int64_t k, const Vec3& brake, ControlReport& report,
                                    double& compute_seconds) {
  const bool fresh_enough = r.seq >= 0 && static_cast<double>(k - r.seq) * dt_ <= o_.hold + 1e-9;
  if (!fresh_enough) {
    ++r.braked;
    ++r.stale;
    return brake;
  }
  const int64_t age = k - r.seq;
  r.command_age_sum += static_cast<double>(age);
  r.command_age_max = std::max(r.command_age_max, age);
  ++r.applied;
  if (r.seq != r.applied_seq) {
    report = r.report;
    compute_seconds = r.compute_seconds;
    r.applied_seq = r.seq;
  }
  return r.u;
}

void SimTransport::stop(const Simulation& sim) {
  if (stopped_ || !pp_) return;
  stopped_ = true;
  wall_end_ = wall_now();
  publish_tick(sim, gibbsflock_msg_PHASE_DONE);
  // The nodes exit on it: wait until every live node's writer is gone (so it was delivered), at most 2 s.
  // (Not dds_wait_for_acks: a killed node's reader stays matched until its participant's lease ends.)
  const double deadline = wall_now() + 2.0;
  for (;;) {
    drain();
    bool all_gone = true;
    for (const auto& r : robots_) all_gone = all_gone && (r.lost || r.gone);
    if (all_gone || wall_now() > deadline) break;
    dds_waitset_wait(ws_, nullptr, 0, DDS_MSECS(50));
  }
}

// A node's figures as it reported them, and the simulator's of its commands.
RobotLinkStats SimTransport::robot_stats(const RobotLink& r) const {
  RobotLinkStats e;
  e.robot = r.name;
  e.commands = r.commands;
  e.braked_steps = r.braked;
  if (o_.mode == Mode::kLockstep) e.timeouts = r.timeouts;
  else {
    e.stale_steps = r.stale;
    e.command_age_ticks =
        mean_max(r.command_age_sum, static_cast<double>(r.command_age_max), static_cast<double>(r.applied));
  }
  e.command_latency_ms = mean_max(r.command_wall_sum, r.command_wall_max, static_cast<double>(r.commands), 1e3);
  if (r.lost) e.lost = NodeLoss{r.lost_step, static_cast<double>(r.lost_step) * dt_, r.lost_reason};
  NodeReport& n = e.node;
  n.states_received = r.received;
  n.state_rate_hz = state_rate(r);
  n.states_used = r.used;
  n.states_held = r.held;
  n.states_lost = r.lost_states;
  n.robots_dropped = r.dropped;
  n.state_age_ticks = mean_max(r.age_sum, r.age_max, static_cast<double>(r.used));
  n.state_age_ms = mean_max(r.wall_age_sum, r.wall_age_max, static_cast<double>(r.used), 1e3);
  n.sensing = sensing_counts(exact_sensing_, r.sensing);
  return e;
}

// The settings and counters of the mode.
void SimTransport::fill_mode(LinkStats& l) const {
  l.mode = to_string(o_.mode);
  l.domain = o_.connection.domain;
  if (o_.mode == Mode::kRealtime) {
    l.rate = o_.rate;
    l.hold = o_.hold;
    l.late_ticks = late_ticks_;
    l.stale_robot_steps = sum(&RobotLink::stale);
    l.command_age_ticks = mean_max(sum(&RobotLink::command_age_sum),
                                   static_cast<double>(most(&RobotLink::command_age_max)),
                                   static_cast<double>(sum(&RobotLink::applied)));
  } else {
    l.timeout = o_.timeout;
    l.timeouts = sum(&RobotLink::timeouts);
  }
}

// What the nodes reported, summed over them.
void SimTransport::fill_node_totals(LinkStats& l) const {
  double node_rate_sum = 0;
  int64_t rate_nodes = 0;
  for (const auto& r : robots_)
    if (r.uptime > 0) {
      node_rate_sum += state_rate(r);
      ++rate_nodes;
    }
  l.node_state_rate_hz = rate_nodes > 0 ? node_rate_sum / static_cast<double>(rate_nodes) : 0.0;
  const int64_t received = sum(&RobotLink::received), used = sum(&RobotLink::used), lost = sum(&RobotLink::lost_states);
  l.states_received_by_nodes = received;
  l.states_used = used;
  l.states_held = sum(&RobotLink::held);
  l.states_lost = lost;
  // Of the other robots' states received (every node also receives its own robot's).
  const double others = static_cast<double>(received) * (n_ > 1 ? static_cast<double>(n_ - 1) / n_ : 0.0);
  l.loss_rate = others > 0 ? static_cast<double>(lost) / others : 0.0;
  l.robots_dropped = sum(&RobotLink::dropped);
  l.state_age_ticks = mean_max(sum(&RobotLink::age_sum), most(&RobotLink::age_max), static_cast<double>(used));
  l.state_age_ms = state_age_ms(used);
  SensingStats total;
  for (const auto& r : robots_) total.add(r.sensing);
  l.sensing = sensing_counts(exact_sensing_, total);
}

TransportStats SimTransport::stats() const {
  const double wall = std::max(1e-9, (stopped_ ? wall_end_ : wall_now()) - wall_start_);
  LinkStats l;
  fill_mode(l);
  l.robots = n_;
  l.wall_seconds = wall;
  l.wait_per_step = step_ > 0 ? wait_seconds_ / static_cast<double>(step_ + 1) : 0.0;
  l.ticks_published = ticks_;
  l.states_published = states_published_;
  l.state_publish_rate_hz = static_cast<double>(states_published_) / wall;
  l.commands_received = commands_received_;
  l.command_rate_hz = static_cast<double>(commands_received_) / wall;
  l.braked_robot_steps = sum(&RobotLink::braked);
  l.command_latency_ms = mean_max(sum(&RobotLink::command_wall_sum), most(&RobotLink::command_wall_max),
                               static_cast<double>(sum(&RobotLink::commands)), 1e3);
  l.lost_nodes = std::count_if(robots_.begin(), robots_.end(), [](const RobotLink& r) { return r.lost; });
  fill_node_totals(l);
  for (const auto& e : events_)
    l.events.push_back(TransportEvent{e.kind, robots_[static_cast<size_t>(e.robot)].name, e.step, e.t, e.detail});
  for (const auto& r : robots_) l.per_robot.push_back(robot_stats(r));
  return TransportStats{name(), std::move(l)};
}

// How old the other robots' states were when a node used them, and the 95th
// percentile of each command's oldest.
MeanMax SimTransport::state_age_ms(int64_t used) const {
  MeanMax wa = mean_max(sum(&RobotLink::wall_age_sum), most(&RobotLink::wall_age_max), static_cast<double>(used), 1e3);
  if (!wall_age_max_samples_.empty()) {
    std::vector<double> v = wall_age_max_samples_;
    const size_t q = static_cast<size_t>(0.95 * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(q), v.end());
    wa.p95_of_oldest_per_command = 1e3 * v[q];
  }
  return wa;
}

}  // namespace

std::unique_ptr<CommandTransport> make_sim_transport(const SimOptions& options) {
  if (!(options.rate > 0) || !std::isfinite(options.rate))
    throw ConfigError(SourceLoc{"--rate", 0, 0}, "", "the rate must be a positive number");
  if (!(options.timeout > 0)) throw ConfigError(SourceLoc{"--timeout", 0, 0}, "", "the timeout must be positive");
  check_connection(options.connection);
  return std::make_unique<SimTransport>(options);
}

}  // namespace gibbsflock::dds
