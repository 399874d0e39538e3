// A robot's node: hears every robot's state, perceives from what it heard
// (RobotNode, the simulator's own perception code), publishes its command.
#include <signal.h>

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

}  // namespace

int run_node(const LoadedScene& scene, const Registry& registry, int robot, const NodeOptions& o) {
  if (!(o.loss >= 0.0 && o.loss < 1.0)) throw ConfigError(SourceLoc{"--loss", 0, 0}, "", "the loss must be in [0, 1)");
  if (!(o.max_age > 0.0)) throw ConfigError(SourceLoc{"--max-age", 0, 0}, "", "max-age must be positive");
  RobotNode node(scene, registry, robot);
  const int n = node.robot_count();
  const double dt = node.dt();
  const GroupRuntime& g = node.group_runtime();
  const std::string me = g.name + "/" + std::to_string(robot - g.first);
  const SensingNoise noise(static_cast<uint64_t>(scene.params.get_int("seed")));

  Participant pp(o.connection);
  dds_qos_t* tq = tick_qos();
  const dds_entity_t tick_rd = check_entity(dds_create_reader(pp.handle(), pp.tick_topic(), tq, nullptr), "tick reader");
  dds_delete_qos(tq);
  const dds_entity_t ws = check_entity(dds_create_waitset(pp.handle()), "waitset");
  const dds_entity_t tick_cond = check_entity(dds_create_readcondition(tick_rd, DDS_ANY_STATE), "read condition");
  check(dds_waitset_attach(ws, tick_cond, 0), "waitset attach");
  Buffer<gibbsflock_msg_Tick> ticks(8);
  Buffer<gibbsflock_msg_RobotState> states(static_cast<size_t>(std::max(64, 4 * n)));

  // The simulator's first tick says the mode (transient-local: it is there even if we start late).
  gibbsflock_msg_Tick tick{};
  bool have_tick = false, done = false, sim_gone = false;
  auto take_ticks = [&] {
    for (;;) {
      const int got = ticks.take(tick_rd);
      if (got <= 0) break;
      for (int s = 0; s < got; ++s) {
        if (!ticks.infos[static_cast<size_t>(s)].valid_data) {
          if (have_tick && ticks.infos[static_cast<size_t>(s)].instance_state != DDS_IST_ALIVE) sim_gone = true;
          continue;
        }
        tick = ticks.data[static_cast<size_t>(s)];
        have_tick = true;
        if (tick.phase == gibbsflock_msg_PHASE_DONE) done = true;
      }
    }
  };
  const double start = wall_now();
  while (!have_tick) {
    take_ticks();
    if (have_tick) break;
    if (wall_now() - start > o.start_timeout)
      throw RunError("node " + me + ": no simulator on DDS domain " + std::to_string(o.connection.domain) + " within " +
                     std::to_string(static_cast<int>(o.start_timeout)) + " s (start it: gibbsflock sim SCENE --transport dds)");
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100));
  }
  if (tick.robots != n || tick.total != node.total_steps())
    throw RunError("node " + me + ": the simulator runs " + std::to_string(tick.robots) + " robots for " +
                   std::to_string(tick.total) + " steps, this node's scene has " + std::to_string(n) + " robots and " +
                   std::to_string(node.total_steps()) + " steps: give both the same SCENE, --controller, --set and --seed");
  if (done) return 0;  // a finished run's last tick
  const Mode mode = tick.mode == gibbsflock_msg_MODE_LOCKSTEP ? Mode::kLockstep : Mode::kRealtime;
  const double gather = mode == Mode::kRealtime ? 0.2 * dt / std::max(1e-6, tick.rate) : 0.0;

  dds_qos_t* sq = state_qos(mode);
  dds_qos_t* cq = command_qos(mode);
  const dds_entity_t state_rd = check_entity(dds_create_reader(pp.handle(), pp.state_topic(), sq, nullptr), "state reader");
  const dds_entity_t cmd_wr = check_entity(dds_create_writer(pp.handle(), pp.command_topic(), cq, nullptr), "command writer");
  dds_delete_qos(sq);
  dds_delete_qos(cq);
  const dds_entity_t state_cond = check_entity(dds_create_readcondition(state_rd, DDS_ANY_STATE), "read condition");
  check(dds_waitset_attach(ws, state_cond, 1), "waitset attach");

  std::vector<Heard> heard(static_cast<size_t>(n));
  std::vector<RobotState> xs(static_cast<size_t>(n));
  std::vector<Vec3> us(static_cast<size_t>(n));
  std::vector<int> groups(static_cast<size_t>(n));
  std::vector<uint8_t> known(static_cast<size_t>(n));
  std::vector<double> ages(static_cast<size_t>(n));
  int64_t received = 0, lost_since = 0, last_done = -1;
  double own_arrival = 0.0, last_heard = wall_now();
  const double listen0 = wall_now();

  auto take_states = [&] {
    for (;;) {
      const int got = states.take(state_rd);
      if (got <= 0) break;
      for (int s = 0; s < got; ++s) {
        const dds_sample_info_t& info = states.infos[static_cast<size_t>(s)];
        if (!info.valid_data) continue;
        const gibbsflock_msg_RobotState& m = states.data[static_cast<size_t>(s)];
        if (m.id < 0 || m.id >= n) continue;
        ++received;
        last_heard = wall_now();
        Heard& h = heard[static_cast<size_t>(m.id)];
        h.received_seq = std::max(h.received_seq, m.seq);
        if (m.seq <= h.seq) continue;
        // Receive-side loss: a seeded draw per (tick, observer, robot), so a lockstep run is reproducible.
        if (m.id != robot && o.loss > 0.0 && noise.uniform(m.seq, robot, m.id, 11) < o.loss) {
          ++lost_since;
          continue;
        }
        h.seq = m.seq;
        h.state.p = Vec3(m.position[0], m.position[1], m.position[2]);
        h.state.v = Vec3(m.velocity[0], m.velocity[1], m.velocity[2]);
        h.u_prev = Vec3(m.command[0], m.command[1], m.command[2]);
        h.group = m.group;
        h.flags = m.flags;
        h.published_ns = info.source_timestamp;
        if (m.id == robot) own_arrival = wall_now();
      }
    }
  };

  // Hello until the simulator starts (its first state arrives): readers and writer matched both ways.
  double last_hello = 0.0;
  while (heard[static_cast<size_t>(robot)].seq < 0) {
    take_ticks();
    if (done) return 0;
    if (sim_gone) throw RunError("node " + me + ": the simulator went away before the start");
    take_states();
    if (heard[static_cast<size_t>(robot)].seq >= 0) break;
    dds_subscription_matched_status_t sm{};
    dds_publication_matched_status_t pm{};
    dds_get_subscription_matched_status(state_rd, &sm);
    dds_get_publication_matched_status(cmd_wr, &pm);
    if (sm.current_count > 0 && pm.current_count > 0 && wall_now() - last_hello > 0.1) {
      gibbsflock_msg_Command hello{};
      hello.id = robot;
      hello.seq = -1;
      check(dds_write(cmd_wr, &hello), "hello write");
      last_hello = wall_now();
    }
    if (wall_now() - start > o.start_timeout)
      throw RunError("node " + me + ": the simulator did not start within " + std::to_string(static_cast<int>(o.start_timeout)) + " s");
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(50));
  }
  if (!o.quiet) std::cerr << "node " << me << ": running (" << to_string(mode) << ")\n";

  for (;;) {
    take_ticks();
    if (done) return 0;
    if (sim_gone) throw RunError("node " + me + ": the simulator is gone (its writer is no longer alive)");
    take_states();
    if (wall_now() - last_heard > o.idle_timeout)
      throw RunError("node " + me + ": nothing heard from the simulator for " + std::to_string(static_cast<int>(o.idle_timeout)) + " s");
    const Heard& self = heard[static_cast<size_t>(robot)];
    const int64_t s = self.seq;
    bool ready = s > last_done;
    if (ready) {
      bool all = true;
      for (const Heard& h : heard) all = all && h.received_seq >= s;
      ready = all || (mode == Mode::kRealtime && wall_now() - own_arrival >= gather);
    }
    if (!ready) {
      const double wait = mode == Mode::kRealtime && s > last_done ? std::max(0.0, gather - (wall_now() - own_arrival)) : 0.1;
      dds_waitset_wait(ws, nullptr, 0, static_cast<dds_duration_t>(std::max(wait, 1e-4) * 1e9));
      continue;
    }
    if (o.die_at >= 0.0 && static_cast<double>(s) * dt >= o.die_at - 1e-9) {
      if (!o.quiet) std::cerr << "node " << me << ": killing itself (SIGKILL) at t = " << static_cast<double>(s) * dt << " s as asked\n";
      raise(SIGKILL);
    }
    // What this robot heard, as of its own newest state.
    gibbsflock_msg_Command c{};
    const int64_t now_ns = dds_time();
    for (int j = 0; j < n; ++j) {
      const size_t uj = static_cast<size_t>(j);
      const Heard& h = heard[uj];
      xs[uj] = h.state;
      us[uj] = h.u_prev;
      groups[uj] = (h.flags & gibbsflock_msg_FLAG_LOST) && j != robot ? -1 : h.group;
      ages[uj] = 0.0;
      known[uj] = 0;
      if (h.seq < 0) continue;
      if (j == robot) {
        known[uj] = 1;
        continue;
      }
      const int64_t age = std::max<int64_t>(0, s - h.seq);
      if (static_cast<double>(age) * dt > o.max_age + 1e-9) {
        ++c.dropped;
        continue;
      }
      known[uj] = 1;
      ages[uj] = static_cast<double>(age) * dt;
      ++c.used;
      if (age > 0) ++c.held;
      c.age_sum += static_cast<double>(age);
      c.age_max = std::max(c.age_max, static_cast<double>(age));
      const double wall_age = std::max(0.0, static_cast<double>(now_ns - h.published_ns) * 1e-9);
      c.wall_age_sum += wall_age;
      c.wall_age_max = std::max(c.wall_age_max, wall_age);
    }
    HeardStates hs;
    hs.states = std::span<const RobotState>(xs.data(), xs.size());
    hs.u_prev = std::span<const Vec3>(us.data(), us.size());
    hs.group = std::span<const int>(groups.data(), groups.size());
    hs.known = std::span<const uint8_t>(known.data(), known.size());
    if (o.loss > 0.0 || mode == Mode::kRealtime) hs.age = std::span<const double>(ages.data(), ages.size());
    ControlReport report;
    const double c0 = wall_now();
    const Vec3 u = node.compute(s, hs, report);
    c.compute_seconds = wall_now() - c0;
    c.id = robot;
    c.seq = s;
    c.stamp = static_cast<double>(s) * dt;
    for (int a = 0; a < 3; ++a) c.u[a] = u[a];
    c.candidates = report.candidates;
    c.iterations = report.iterations;
    c.energy_evaluations = report.energy_evaluations;
    c.lost = static_cast<int32_t>(lost_since);
    lost_since = 0;
    c.received = received;
    c.uptime = wall_now() - listen0;
    check(dds_write(cmd_wr, &c), "command write");
    last_done = s;
  }
}

}  // namespace gibbsflock::dds
