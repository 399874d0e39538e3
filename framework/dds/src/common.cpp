#include "common.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>

#include "gibbsflock/params.hpp"
#include "gibbsflock/simulator.hpp"

namespace fs = std::filesystem;

namespace gibbsflock::dds {

Mode parse_mode(const std::string& text) {
  if (text == "lockstep") return Mode::kLockstep;
  if (text == "realtime") return Mode::kRealtime;
  throw ConfigError(SourceLoc{"--mode " + text, 0, 0}, "", "expected lockstep or realtime");
}

const char* to_string(Mode m) { return m == Mode::kLockstep ? "lockstep" : "realtime"; }

std::string shipped_loopback_config() {
  for (const std::string& p : {std::string(GIBBSFLOCK_SOURCE_DIR) + "/framework/dds/loopback.xml",
                               std::string(GIBBSFLOCK_SHARE_DIR) + "/dds/loopback.xml"})
    if (fs::exists(p)) return p;
  return "";
}

void check_connection(const Connection& c) {
  if (c.domain < 0 || c.domain > 232)
    throw ConfigError(SourceLoc{"--domain " + std::to_string(c.domain), 0, 0}, "", "a DDS domain id is 0-232");
  if (!c.config.empty()) {
    std::error_code ec;
    if (!fs::is_regular_file(c.config, ec))
      throw ConfigError(SourceLoc{"--dds-config " + c.config, 0, 0}, "", "no such file");
    if (access(c.config.c_str(), R_OK) != 0)
      throw ConfigError(SourceLoc{"--dds-config " + c.config, 0, 0}, "", "file not readable");
  }
}

dds_return_t check(dds_return_t rc, const std::string& what) {
  if (rc < 0) throw RunError("DDS: " + what + " failed: " + dds_strretcode(-rc));
  return rc;
}

namespace {
dds_qos_t* base_qos(bool reliable) {
  dds_qos_t* q = dds_create_qos();
  if (reliable) dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  else dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  return q;
}
}  // namespace

dds_qos_t* state_qos(Mode mode) { return base_qos(mode == Mode::kLockstep); }

dds_qos_t* command_qos(Mode mode) {
  dds_qos_t* q = base_qos(mode == Mode::kLockstep);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, kLease);
  return q;
}

dds_qos_t* tick_qos() {
  dds_qos_t* q = base_qos(true);
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, kLease);
  return q;
}

Participant::Participant(const Connection& c) {
  check_connection(c);
  if (!c.config.empty()) setenv("CYCLONEDDS_URI", ("file://" + fs::absolute(c.config).string()).c_str(), 1);
  pp_ = dds_create_participant(static_cast<dds_domainid_t>(c.domain), nullptr, nullptr);
  if (pp_ < 0) {
    const char* uri = std::getenv("CYCLONEDDS_URI");
    throw RunError(std::string("DDS: cannot create a participant on domain ") + std::to_string(c.domain) + ": " +
                   dds_strretcode(-pp_) + " (CYCLONEDDS_URI=" + (uri ? uri : "unset") +
                   "; too many processes for MaxAutoParticipantIndex, or a bad configuration)");
  }
  state_ = check_entity(dds_create_topic(pp_, &gibbsflock_msg_RobotState_desc, kStateTopic, nullptr, nullptr), "state topic");
  command_ = check_entity(dds_create_topic(pp_, &gibbsflock_msg_Command_desc, kCommandTopic, nullptr, nullptr), "command topic");
  tick_ = check_entity(dds_create_topic(pp_, &gibbsflock_msg_Tick_desc, kTickTopic, nullptr, nullptr), "tick topic");
}

Participant::~Participant() {
  if (pp_ > 0) dds_delete(pp_);
}

double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace gibbsflock::dds
