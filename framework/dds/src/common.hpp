// Shared by the simulator's side and the node: participant, topics and QoS.
#pragma once
#include <dds/dds.h>

#include <string>

#include "gibbsflock/dds/distributed.hpp"
#include "gibbsflock_msgs.h"

namespace gibbsflock::dds {

constexpr const char* kStateTopic = "gibbsflock_state";
constexpr const char* kCommandTopic = "gibbsflock_command";
constexpr const char* kTickTopic = "gibbsflock_tick";
// A writer not heard from for this long is not alive (a killed node is noticed after it).
constexpr dds_duration_t kLease = DDS_MSECS(1000);

// Throws RunError with the DDS return code when rc < 0.
dds_return_t check(dds_return_t rc, const std::string& what);
inline dds_entity_t check_entity(dds_entity_t e, const std::string& what) { return check(e, what); }

// The QoS of each topic. States and commands: keep-last 1 per robot (keyed by
// id); reliable in lockstep, best-effort in realtime. Commands carry a
// liveliness lease so that a dead node is noticed. The clock: reliable and
// transient-local, so a node that starts late still gets the current tick.
dds_qos_t* state_qos(Mode mode);
dds_qos_t* command_qos(Mode mode);
dds_qos_t* tick_qos();

// One participant with the three topics; deleted (with every child) on destruction.
class Participant {
 public:
  explicit Participant(const Connection& c);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  dds_entity_t handle() const { return pp_; }
  dds_entity_t state_topic() const { return state_; }
  dds_entity_t command_topic() const { return command_; }
  dds_entity_t tick_topic() const { return tick_; }

 private:
  dds_entity_t pp_ = 0;
  dds_entity_t state_ = 0, command_ = 0, tick_ = 0;
};

// Monotonic wall time in seconds.
double wall_now();

}  // namespace gibbsflock::dds
