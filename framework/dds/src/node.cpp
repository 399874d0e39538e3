// A robot's node: hears every robot's state, perceives from what it heard
// (RobotNode, the simulator's own perception code), publishes its command.
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "common.hpp"
#include "gibbsflock/sensing.hpp"

namespace gibbsflock::dds {

namespace {

struct Heard {
  int64_t received_seq = -1;  // newest sample that arrived (before the loss option)
  int64_t seq = -1;           // newest sample kept
  RobotState state;
  Vec3 u_prev = Vec3::Zero();
  int group = -1;
  uint32_t flags = 0;
  int64_t published_ns = 0;  // the sample's source timestamp
};

template <class T>
struct Buffer {
  std::vector<T> data;
  std::vector<void*> ptrs;
  std::vector<dds_sample_info_t> infos;
  explicit Buffer(size_t n) : data(n), ptrs(n), infos(n) {
    for (size_t k = 0; k < n; ++k) ptrs[k] = &data[k];
  }
  int take(dds_entity_t reader) {
    return dds_take(reader, ptrs.data(), infos.data(), ptrs.size(), static_cast<uint32_t>(ptrs.size()));
  }
};

// One node's run: its DDS entities, what it heard, and the loop that answers
// each of its robot's states with a command.
class NodeRun {
 public:
  NodeRun(const LoadedScene& scene, const Registry& registry, int robot, const NodeOptions& o)
      : o_(o),
        robot_(robot),
        node_(scene, registry, robot),
        n_(node_.robot_count()),
        dt_(node_.dt()),
        me_(node_.group_runtime().name + "/" + std::to_string(robot - node_.group_runtime().first)),
        noise_(static_cast<uint64_t>(scene.params.get_int("seed"))),
        pp_(o.connection),
        ticks_(8),
        states_(static_cast<size_t>(std::max(64, 4 * n_))) {
    dds_qos_t* tq = tick_qos();
    tick_rd_ = check_entity(dds_create_reader(pp_.handle(), pp_.tick_topic(), tq, nullptr), "tick reader");
    dds_delete_qos(tq);
    ws_ = check_entity(dds_create_waitset(pp_.handle()), "waitset");
    const dds_entity_t tick_cond = check_entity(dds_create_readcondition(tick_rd_, DDS_ANY_STATE), "read condition");
    check(dds_waitset_attach(ws_, tick_cond, 0), "waitset attach");
  }

  int run() {
    start_ = wall_now();
    wait_first_tick();
    if (done_) return 0;  // a finished run's last tick
    mode_ = tick_.mode == gibbsflock_msg_MODE_LOCKSTEP ? Mode::kLockstep : Mode::kRealtime;
    gather_ = mode_ == Mode::kRealtime ? 0.2 * dt_ / std::max(1e-6, tick_.rate) : 0.0;
    open_states();
    if (!wait_start()) return 0;
    if (!o_.quiet) std::cerr << "node " << me_ << ": running (" << to_string(mode_) << ")\n";
    for (;;) {
      take_ticks();
      if (done_) return 0;
      if (sim_gone_) throw RunError("node " + me_ + ": the simulator is gone (its writer is no longer alive)");
      take_states();
      if (wall_now() - last_heard_ > o_.idle_timeout)
        throw RunError("node " + me_ + ": nothing heard from the simulator for " +
                       std::to_string(static_cast<int>(o_.idle_timeout)) + " s");
      const int64_t s = heard_[static_cast<size_t>(robot_)].seq;
      if (!ready(s)) {
        const double wait =
            mode_ == Mode::kRealtime && s > last_done_ ? std::max(0.0, gather_ - (wall_now() - own_arrival_)) : 0.1;
        dds_waitset_wait(ws_, nullptr, 0, static_cast<dds_duration_t>(std::max(wait, 1e-4) * 1e9));
        continue;
      }
      if (o_.die_at >= 0.0 && static_cast<double>(s) * dt_ >= o_.die_at - 1e-9) {
        if (!o_.quiet)
          std::cerr << "node " << me_ << ": killing itself (SIGKILL) at t = " << static_cast<double>(s) * dt_
                    << " s as asked\n";
        raise(SIGKILL);
      }
      answer(s);
    }
  }

 private:
  // The simulator's first tick says the mode (transient-local: it is there even if we start late).
  void wait_first_tick() {
    while (!have_tick_) {
      take_ticks();
      if (have_tick_) break;
      if (wall_now() - start_ > o_.start_timeout)
        throw RunError("node " + me_ + ": no simulator on DDS domain " + std::to_string(o_.connection.domain) +
                       " within " + std::to_string(static_cast<int>(o_.start_timeout)) +
                       " s (start it: gibbsflock sim SCENE --transport dds)");
      dds_waitset_wait(ws_, nullptr, 0, DDS_MSECS(100));
    }
    if (tick_.robots != n_ || tick_.total != node_.total_steps())
      throw RunError("node " + me_ + ": the simulator runs " + std::to_string(tick_.robots) + " robots for " +
                     std::to_string(tick_.total) + " steps, this node's scene has " + std::to_string(n_) +
                     " robots and " + std::to_string(node_.total_steps()) +
                     " steps: give both the same SCENE, --controller, --set and --seed");
  }

  void open_states() {
    dds_qos_t* sq = state_qos(mode_);
    dds_qos_t* cq = command_qos(mode_);
    state_rd_ = check_entity(dds_create_reader(pp_.handle(), pp_.state_topic(), sq, nullptr), "state reader");
    cmd_wr_ = check_entity(dds_create_writer(pp_.handle(), pp_.command_topic(), cq, nullptr), "command writer");
    dds_delete_qos(sq);
    dds_delete_qos(cq);
    const dds_entity_t state_cond = check_entity(dds_create_readcondition(state_rd_, DDS_ANY_STATE), "read condition");
    check(dds_waitset_attach(ws_, state_cond, 1), "waitset attach");
    const size_t n = static_cast<size_t>(n_);
    heard_.assign(n, Heard{});
    xs_.assign(n, RobotState{});
    us_.assign(n, Vec3::Zero());
    groups_.assign(n, 0);
    known_.assign(n, 0);
    ages_.assign(n, 0.0);
    last_heard_ = wall_now();
    listen0_ = wall_now();
  }

  // Hello until the simulator starts (its first state arrives): readers and
  // writer matched both ways. False: the run is already over.
  bool wait_start() {
    double last_hello = 0.0;
    while (heard_[static_cast<size_t>(robot_)].seq < 0) {
      take_ticks();
      if (done_) return false;
      if (sim_gone_) throw RunError("node " + me_ + ": the simulator went away before the start");
      take_states();
      if (heard_[static_cast<size_t>(robot_)].seq >= 0) break;
      dds_subscription_matched_status_t sm{};
      dds_publication_matched_status_t pm{};
      dds_get_subscription_matched_status(state_rd_, &sm);
      dds_get_publication_matched_status(cmd_wr_, &pm);
      if (sm.current_count > 0 && pm.current_count > 0 && wall_now() - last_hello > 0.1) {
        gibbsflock_msg_Command hello{};
        hello.id = robot_;
        hello.seq = -1;
        check(dds_write(cmd_wr_, &hello), "hello write");
        last_hello = wall_now();
      }
      if (wall_now() - start_ > o_.start_timeout)
        throw RunError("node " + me_ + ": the simulator did not start within " +
                       std::to_string(static_cast<int>(o_.start_timeout)) + " s");
      dds_waitset_wait(ws_, nullptr, 0, DDS_MSECS(50));
    }
    return true;
  }

  void take_ticks() {
    for (;;) {
      const int got = ticks_.take(tick_rd_);
      if (got <= 0) break;
      for (int s = 0; s < got; ++s) {
        if (!ticks_.infos[static_cast<size_t>(s)].valid_data) {
          if (have_tick_ && ticks_.infos[static_cast<size_t>(s)].instance_state != DDS_IST_ALIVE) sim_gone_ = true;
          continue;
        }
        tick_ = ticks_.data[static_cast<size_t>(s)];
        have_tick_ = true;
        if (tick_.phase == gibbsflock_msg_PHASE_DONE) done_ = true;
      }
    }
  }

  void take_states() {
    for (;;) {
      const int got = states_.take(state_rd_);
      if (got <= 0) break;
      for (int s = 0; s < got; ++s) {
        const dds_sample_info_t& info = states_.infos[static_cast<size_t>(s)];
        if (!info.valid_data) continue;
        const gibbsflock_msg_RobotState& m = states_.data[static_cast<size_t>(s)];
        if (m.id < 0 || m.id >= n_) continue;
        ++received_;
        last_heard_ = wall_now();
        Heard& h = heard_[static_cast<size_t>(m.id)];
        h.received_seq = std::max(h.received_seq, m.seq);
        if (m.seq <= h.seq) continue;
        // Receive-side loss: a seeded draw per (tick, observer, robot), so a lockstep run is reproducible.
        if (m.id != robot_ && o_.loss > 0.0 && noise_.uniform(m.seq, robot_, m.id, 11) < o_.loss) {
          ++lost_since_;
          continue;
        }
        h.seq = m.seq;
        h.state.p = Vec3(m.position[0], m.position[1], m.position[2]);
        h.state.v = Vec3(m.velocity[0], m.velocity[1], m.velocity[2]);
        h.u_prev = Vec3(m.command[0], m.command[1], m.command[2]);
        h.group = m.group;
        h.flags = m.flags;
        h.published_ns = info.source_timestamp;
        if (m.id == robot_) own_arrival_ = wall_now();
      }
    }
  }

  // Whether to answer state s now: not yet answered, and every robot's state
  // of s heard (realtime: or the gathering time is up).
  bool ready(int64_t s) const {
    if (s <= last_done_) return false;
    bool all = true;
    for (const Heard& h : heard_) all = all && h.received_seq >= s;
    return all || (mode_ == Mode::kRealtime && wall_now() - own_arrival_ >= gather_);
  }

  // What this robot heard, as of its own newest state s, and its counters in c.
  HeardStates heard_as_of(int64_t s, gibbsflock_msg_Command& c) {
    const int64_t now_ns = dds_time();
    for (int j = 0; j < n_; ++j) {
      const size_t uj = static_cast<size_t>(j);
      const Heard& h = heard_[uj];
      xs_[uj] = h.state;
      us_[uj] = h.u_prev;
      groups_[uj] = (h.flags & gibbsflock_msg_FLAG_LOST) && j != robot_ ? -1 : h.group;
      ages_[uj] = 0.0;
      known_[uj] = 0;
      if (h.seq < 0) continue;
      if (j == robot_) {
        known_[uj] = 1;
        continue;
      }
      const int64_t age = std::max<int64_t>(0, s - h.seq);
      if (static_cast<double>(age) * dt_ > o_.max_age + 1e-9) {
        ++c.dropped;
        continue;
      }
      known_[uj] = 1;
      ages_[uj] = static_cast<double>(age) * dt_;
      ++c.used;
      if (age > 0) ++c.held;
      c.age_sum += static_cast<double>(age);
      c.age_max = std::max(c.age_max, static_cast<double>(age));
      const double wall_age = std::max(0.0, static_cast<double>(now_ns - h.published_ns) * 1e-9);
      c.wall_age_sum += wall_age;
      c.wall_age_max = std::max(c.wall_age_max, wall_age);
    }
    HeardStates hs;
    hs.states = std::span<const RobotState>(xs_.data(), xs_.size());
    hs.u_prev = std::span<const Vec3>(us_.data(), us_.size());
    hs.group = std::span<const int>(groups_.data(), groups_.size());
    hs.known = std::span<const uint8_t>(known_.data(), known_.size());
    if (o_.loss > 0.0 || mode_ == Mode::kRealtime) hs.age = std::span<const double>(ages_.data(), ages_.size());
    return hs;
  }

  // Computes and publishes the command for state s.
  void answer(int64_t s) {
    gibbsflock_msg_Command c{};
    const HeardStates hs = heard_as_of(s, c);
    ControlReport report;
    const double c0 = wall_now();
    const Vec3 u = node_.compute(s, hs, report);
    c.compute_seconds = wall_now() - c0;
    c.id = robot_;
    c.seq = s;
    c.stamp = static_cast<double>(s) * dt_;
    for (int a = 0; a < 3; ++a) c.u[a] = u[a];
    c.candidates = report.candidates;
    c.iterations = report.iterations;
    c.energy_evaluations = report.energy_evaluations;
    c.lost = static_cast<int32_t>(lost_since_);
    lost_since_ = 0;
    c.received = received_;
    c.uptime = wall_now() - listen0_;
    const SensingStats& st = node_.sensing_stats();
    c.sensing_heard = st.heard;
    c.sensing_lost = st.lost;
    c.sensing_held = st.held;
    c.sensing_dropped = st.dropped;
    c.sensing_age_sum = st.sum_age;
    c.sensing_age_max = st.max_age;
    check(dds_write(cmd_wr_, &c), "command write");
    last_done_ = s;
  }

  const NodeOptions& o_;
  const int robot_;
  RobotNode node_;
  const int n_;
  const double dt_;
  const std::string me_;
  const SensingNoise noise_;
  Participant pp_;
  dds_entity_t tick_rd_ = 0, ws_ = 0, state_rd_ = 0, cmd_wr_ = 0;
  Buffer<gibbsflock_msg_Tick> ticks_;
  Buffer<gibbsflock_msg_RobotState> states_;
  gibbsflock_msg_Tick tick_{};
  bool have_tick_ = false, done_ = false, sim_gone_ = false;
  Mode mode_ = Mode::kLockstep;
  double gather_ = 0.0;
  double start_ = 0.0;
  std::vector<Heard> heard_;
  std::vector<RobotState> xs_;
  std::vector<Vec3> us_;
  std::vector<int> groups_;
  std::vector<uint8_t> known_;
  std::vector<double> ages_;
  int64_t received_ = 0, lost_since_ = 0, last_done_ = -1;
  double own_arrival_ = 0.0, last_heard_ = 0.0, listen0_ = 0.0;
};

}  // namespace

int run_node(const LoadedScene& scene, const Registry& registry, int robot, const NodeOptions& o) {
  if (!(o.loss >= 0.0 && o.loss < 1.0)) throw ConfigError(SourceLoc{"--loss", 0, 0}, "", "the loss must be in [0, 1)");
  if (!(o.max_age > 0.0)) throw ConfigError(SourceLoc{"--max-age", 0, 0}, "", "max-age must be positive");
  NodeRun run(scene, registry, robot, o);
  return run.run();
}

}  // namespace gibbsflock::dds
