// The planning behind the `ompl` reference (ompl_reference.cpp, whose comment
// says how it plans): the free space of a reference centre and its motion
// check (ompl_free_space.cpp), and the planning and post-processing of the
// free-space legs under one process-wide OMPL session (ompl_legs.cpp).
#pragma once
#include <ompl/base/SpaceInformation.h>
#include <ompl/util/Console.h>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/narrowphase/collision_object.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "gibbsflock/obstacle.hpp"
#include "gibbsflock/plugin.hpp"

namespace gibbsflock::ompl_planner {

constexpr double kTolerance = 1e-6;   // [m] a point counts as free down to clearance - kTolerance
constexpr double kMinStep = 5e-4;     // [m] shortest step of the motion check (a corner can cut
                                      // (kMinStep/2)^2 / (2 clearance) < 1e-6 m between two steps)
constexpr double kAutoMargin = 0.1;   // [m] automatic clearance = robot.radius + this margin

// Iteration budget per leg when `iterations` is 0: well inside a 1 s budget on the doors scene.
int64_t default_iterations(const std::string& planner);
// SplitMix64 over the scene seed, the group and the leg: the leg's OMPL seed (32-bit, never 0).
std::uint_fast32_t leg_seed(uint64_t scene_seed, const std::string& group, int leg);
// CPU time of the calling thread: the planning runs in one thread, so its time
// limit does not shrink when other processes or batch workers load the machine.
double thread_cpu_seconds();
std::string fmt_point(const Vec3& p);
std::string fmt_seconds(double s);
std::string opening_name(const Opening& o);

// While planning: OMPL's console output is captured (warnings and errors kept
// for error messages, the rest dropped), then the previous handler is restored.
class CapturedLog final : public ompl::msg::OutputHandler {
 public:
  void log(const std::string& text, ompl::msg::LogLevel level, const char*, int) override;
  std::string last() const { return messages.empty() ? std::string() : messages.back(); }
  std::vector<std::string> messages;
};

// Every use of OMPL in the process goes through one lock held by a session:
// OMPL's seed generator and log level are process-global.
class OmplSession {
 public:
  OmplSession();
  ~OmplSession();
  OmplSession(const OmplSession&) = delete;
  OmplSession& operator=(const OmplSession&) = delete;
  const CapturedLog& log() const { return log_; }

 private:
  std::lock_guard<std::mutex> lock_;
  ompl::msg::LogLevel previous_level_;
  CapturedLog log_;
};

// The free space of a reference centre: inside the arena, at least `clearance`
// from every static shape of the world.
class FreeSpace {
 public:
  FreeSpace(const World& world, double clearance, const Vec3& lo, const Vec3& hi);

  double clearance() const { return clearance_; }
  bool inside(const Vec3& p) const { return (p.array() >= lo_.array()).all() && (p.array() <= hi_.array()).all(); }

  // State validity, through FCL: the inflated sphere at p touches no static shape.
  bool state_free(const Vec3& p) const;

  // Distance of p to the inflated obstacles (exact: the shapes' analytic distances).
  double slack(const Vec3& p) const { return world_.clearance(p) - clearance_; }

  // Walks a -> b by conservative advancement. Returns 1 if every point of the
  // segment keeps the clearance (to within kTolerance), else the fraction of
  // the last point that passed. The end points' FCL check is the caller's.
  double free_fraction(const Vec3& a, const Vec3& b) const;

  bool segment_free(const Vec3& a, const Vec3& b) const {
    return state_free(a) && state_free(b) && free_fraction(a, b) >= 1.0;
  }
  bool path_free(const std::vector<Vec3>& pts) const;

 private:
  const World& world_;
  double clearance_;
  Vec3 lo_, hi_;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects_;
  mutable fcl::DynamicAABBTreeCollisionManagerd manager_;
  std::unique_ptr<fcl::CollisionObjectd> query_;  // used only under the OMPL lock, in configure()
};

// A state of the RealVectorStateSpace(3) as a point, and back.
Vec3 to_vec(const ompl::base::State* s);
void set_state(ompl::base::State* s, const Vec3& p);

// RealVectorStateSpace(3) bounded by the arena, its states valid in `free`,
// its motions checked by conservative advancement.
ompl::base::SpaceInformationPtr make_space(const FreeSpace& free, const SceneInfo& scene);

// What every leg of a group's plan shares.
struct PlanSettings {
  std::string planner;     // RRTstar, InformedRRTstar, BITstar or PRMstar
  int64_t iterations = 0;  // deterministic budget per leg
  double clearance = 0.0;
  bool simplify = true;
};

// What a leg's planning did, for describe() and the messages.
struct LegInfo {
  std::string from, to;
  std::uint_fast32_t seed = 0;
  int64_t iterations = 0;
  double seconds = 0.0;
  double length = 0.0;
  bool planned = false;       // false: zero length, nothing to plan
  bool hit_time_limit = false;
  bool simplified = false;    // the simplified leg was kept
};

// Plans one free-space leg a -> b within `budget` CPU seconds, seeded with
// info.seed; fails the entry's `via` naming the leg's end points when no path
// is found. Call within an OmplSession (`log` is its log).
std::vector<Vec3> plan_leg(const Params& p, const PlanSettings& settings, const FreeSpace& free,
                           const SceneInfo& scene, const Vec3& a, const Vec3& b, double budget, LegInfo& info,
                           const CapturedLog& log);

// OMPL's B-spline smoothing of the whole path (not checked here). The path is
// first cut into pieces of at most `piece` m: the B-spline rounds a corner over
// about one piece on each side, so the passages through the openings (straight
// for `approach` m on both sides of the centre) stay straight near the walls.
std::vector<Vec3> smooth_path(const FreeSpace& free, const SceneInfo& scene, const std::vector<Vec3>& pts,
                              double piece);

}  // namespace gibbsflock::ompl_planner
