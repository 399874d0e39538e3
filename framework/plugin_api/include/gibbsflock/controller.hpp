// A control law: the control of one robot from its observation. One object per
// robot, so a controller may keep its own workspace between steps.
#pragma once
#include "gibbsflock/plugin.hpp"

namespace gibbsflock {

class Controller : public Plugin {
 public:
  static constexpr const char* kKind = "controller";
  // Returns the commanded acceleration (the host saturates it at u_max).
  virtual Vec3 compute(const Observation& obs, ControlReport& report) = 0;
};

}  // namespace gibbsflock
