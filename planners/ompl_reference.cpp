// ompl: a group's reference planned with OMPL 1.5 from its start to its goal
// through the openings tagged in `via`, then followed at constant speed and
// held at the goal (docs/ompl.md is the long version).
//
//  * Openings: every opening of the scene's static world whose tag is listed in
//    `via`, in the order they lie along start -> goal (projection on that
//    direction), or in the order the tags are listed (`order: listed`).
//  * Waypoints `approach` m before and after each opening's centre along its
//    normal; the passage before -> centre -> after is a straight line through
//    the centre. OMPL solves only the free-space legs start -> before_1,
//    after_1 -> before_2, ..., after_K -> goal, in RealVectorStateSpace(3)
//    bounded by the arena, with the path-length objective.
//  * Validity: the centre inside the arena and an FCL sphere of radius
//    `clearance` around it free of the world's static shapes. Motions are
//    checked by conservative advancement on the exact distance to the shapes:
//    each step is at most the slack of the point it starts from, never
//    shorter than kMinStep, so no part of a segment is skipped and nothing
//    tunnels through a wall of any thickness.
//  * Post-processing: each leg is simplified, the whole path is smoothed with
//    OMPL's B-spline and checked again; when that check fails, the unsmoothed
//    (checked) path is kept.
//  * Determinism: each leg's planning stops at an iteration budget (once a
//    path exists), not on the clock, and every OMPL random generator it uses
//    is created right after ompl::RNG::setSeed(seed derived from the scene
//    seed, the group and the leg). In OMPL 1.5.2 a later setSeed still
//    reseeds the generator that seeds every new ompl::RNG (it only logs an
//    error, which is swallowed here), so each leg is reproducible even after
//    other OMPL use in the process. All OMPL use is serialised by one
//    process-wide mutex (batch runs build scenes from several threads).
//    PRM* runs in a single-threaded variant (OMPL's PRM::solve polls from a
//    second thread). `time_limit` caps the planning thread's CPU time: a leg
//    that reaches it before its iteration budget still gives a valid path,
//    but one that depends on the machine's speed (a warning says so).
#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/config.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "gibbsflock/fcl_shapes.hpp"
#include "gibbsflock/geometry.hpp"
#include "gibbsflock/obstacle.hpp"
#include "gibbsflock/reference.hpp"

namespace gibbsflock {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using Clock = std::chrono::steady_clock;

constexpr double kTolerance = 1e-6;   // [m] a point counts as free down to clearance - kTolerance
constexpr double kMinStep = 5e-4;     // [m] shortest step of the motion check (a corner can cut
                                      // (kMinStep/2)^2 / (2 clearance) < 1e-6 m between two steps)
constexpr double kAutoMargin = 0.1;   // [m] automatic clearance = robot.radius + this margin
constexpr double kGoalThreshold = 1e-9;  // [m] a leg ends exactly at its end point
constexpr double kWallFactor = 10.0;     // wall-clock cap of a leg, in multiples of its CPU-time budget

// Iteration budget per leg when `iterations` is 0: well inside a 1 s budget on the doors scene.
int64_t default_iterations(const std::string& planner) {
  if (planner == "BITstar") return 4000;
  if (planner == "PRMstar") return 600;
  return 1000;  // RRTstar, InformedRRTstar
}

std::string fmt_point(const Vec3& p) {
  std::string s(1, '(');  // appended piece by piece (GCC 12 warns falsely on "(" + std::string)
  for (int a = 0; a < 3; ++a) s.append(a ? ", " : "").append(json_number(p[a]));
  return s.append(")");
}

std::string fmt_seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", s);
  return buf;
}

// CPU time of the calling thread: the planning runs in one thread, so its time
// limit does not shrink when other processes or batch workers load the machine.
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string opening_name(const Opening& o) { return "opening '" + o.tag + "' at " + fmt_point(o.center); }

// SplitMix64: the per-leg OMPL seeds from the scene seed, the group and the leg.
uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}
uint64_t fnv1a(const std::string& s) {
  uint64_t h = 0xCBF29CE484222325ULL;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001B3ULL;
  return h;
}
// OMPL seeds are 32-bit and must not be 0.
std::uint_fast32_t leg_seed(uint64_t scene_seed, const std::string& group, int leg) {
  const uint64_t h = mix(mix(scene_seed) ^ fnv1a(group) ^ mix(static_cast<uint64_t>(leg) + 0x51ED));
  return static_cast<std::uint_fast32_t>(h % 2147483646ULL + 1ULL);
}

// Every use of OMPL in the process goes through this lock: OMPL's seed
// generator and log level are process-global.
std::mutex& ompl_mutex() {
  static std::mutex m;
  return m;
}

// While planning: OMPL's console output is captured (warnings and errors kept
// for error messages, the rest dropped), then the previous handler is restored.
class CapturedLog final : public ompl::msg::OutputHandler {
 public:
  void log(const std::string& text, ompl::msg::LogLevel level, const char*, int) override {
    if (level < ompl::msg::LOG_WARN) return;
    if (text.find("Random number generation already started") != std::string::npos) return;  // our reseeding
    messages.push_back(text);
  }
  std::string last() const { return messages.empty() ? std::string() : messages.back(); }
  std::vector<std::string> messages;
};

class OmplSession {
 public:
  OmplSession() : lock_(ompl_mutex()), previous_level_(ompl::msg::getLogLevel()) {
    ompl::msg::useOutputHandler(&log_);
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  }
  ~OmplSession() {
    ompl::msg::restorePreviousOutputHandler();
    ompl::msg::setLogLevel(previous_level_);
  }
  OmplSession(const OmplSession&) = delete;
  OmplSession& operator=(const OmplSession&) = delete;
  const CapturedLog& log() const { return log_; }

 private:
  std::lock_guard<std::mutex> lock_;
  ompl::msg::LogLevel previous_level_;
  CapturedLog log_;
};

Vec3 to_vec(const ob::State* s) {
  const auto* r = s->as<ob::RealVectorStateSpace::StateType>();
  return Vec3(r->values[0], r->values[1], r->values[2]);
}
void set_state(ob::State* s, const Vec3& p) {
  auto* r = s->as<ob::RealVectorStateSpace::StateType>();
  for (int a = 0; a < 3; ++a) r->values[a] = p[a];
}

// The free space of a reference centre: inside the arena, at least `clearance`
// from every static shape of the world.
class FreeSpace {
 public:
  FreeSpace(const World& world, double clearance, const Vec3& lo, const Vec3& hi)
      : world_(world), clearance_(clearance), lo_(lo), hi_(hi) {
    objects_.reserve(world.shapes().size());
    std::vector<fcl::CollisionObjectd*> raw;
    for (const auto& s : world.shapes()) {
      const CollisionShape c = s->collision_shape();
      objects_.push_back(std::make_unique<fcl::CollisionObjectd>(fcl_geometry(c), fcl_transform(c)));
      objects_.back()->computeAABB();
      raw.push_back(objects_.back().get());
    }
    if (!raw.empty()) {
      manager_.registerObjects(raw);
      manager_.setup();
    }
    query_ = std::make_unique<fcl::CollisionObjectd>(
        std::make_shared<fcl::Sphered>(std::max(clearance - kTolerance, 1e-9)));
  }

  double clearance() const { return clearance_; }
  bool inside(const Vec3& p) const { return (p.array() >= lo_.array()).all() && (p.array() <= hi_.array()).all(); }

  // State validity, through FCL: the inflated sphere at p touches no static shape.
  bool state_free(const Vec3& p) const {
    if (!p.allFinite() || !inside(p)) return false;
    if (objects_.empty()) return true;
    query_->setTranslation(p);
    query_->computeAABB();
    bool hit = false;
    manager_.collide(query_.get(), &hit, &FreeSpace::on_contact);
    return !hit;
  }

  // Distance of p to the inflated obstacles (exact: the shapes' analytic distances).
  double slack(const Vec3& p) const { return world_.clearance(p) - clearance_; }

  // Walks a -> b by conservative advancement. Returns 1 if every point of the
  // segment keeps the clearance (to within kTolerance), else the fraction of
  // the last point that passed. The end points' FCL check is the caller's.
  double free_fraction(const Vec3& a, const Vec3& b) const {
    const double length = (b - a).norm();
    if (!(length > 0.0)) return slack(a) >= -kTolerance ? 1.0 : 0.0;
    double s = 0.0, last_ok = 0.0;
    while (true) {
      const Vec3 p = a + (s / length) * (b - a);
      const double sl = slack(p);
      if (!(sl >= -kTolerance)) return last_ok / length;
      last_ok = s;
      if (s >= length) return 1.0;
      s = std::min(length, s + std::max(sl, kMinStep));
    }
  }

  bool segment_free(const Vec3& a, const Vec3& b) const {
    return state_free(a) && state_free(b) && free_fraction(a, b) >= 1.0;
  }

  bool path_free(const std::vector<Vec3>& pts) const {
    if (pts.empty()) return false;
    if (!state_free(pts[0])) return false;
    for (size_t k = 1; k < pts.size(); ++k)
      if (!state_free(pts[k]) || free_fraction(pts[k - 1], pts[k]) < 1.0) return false;
    return true;
  }

 private:
  static bool on_contact(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
    bool* hit = static_cast<bool*>(data);
    if (*hit) return true;
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    fcl::collide(o1, o2, request, result);
    *hit = result.isCollision();
    return *hit;  // stop at the first contact
  }

  const World& world_;
  double clearance_;
  Vec3 lo_, hi_;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects_;
  mutable fcl::DynamicAABBTreeCollisionManagerd manager_;
  std::unique_ptr<fcl::CollisionObjectd> query_;  // used only under the OMPL lock, in configure()
};

class SweptSphereValidator final : public ob::MotionValidator {
 public:
  SweptSphereValidator(ob::SpaceInformation* si, const FreeSpace& free) : ob::MotionValidator(si), free_(free) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = free_.state_free(to_vec(s2)) && free_.free_fraction(to_vec(s1), to_vec(s2)) >= 1.0;
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    const Vec3 a = to_vec(s1), b = to_vec(s2);
    double f = free_.free_fraction(a, b);
    bool ok = f >= 1.0 && free_.state_free(b);
    if (!ok) {
      if (f >= 1.0) f = std::max(0.0, 1.0 - kMinStep / std::max((b - a).norm(), kMinStep));  // only b failed
      last_valid.second = f;
      if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, f, last_valid.first);
    }
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

 private:
  const FreeSpace& free_;
};

// PRM* without PRM's solution-checking thread: the roadmap (with the start and
// the goal in it) grows in the calling thread until the termination condition,
// then the shortest roadmap path is extracted. OMPL's PRM::solve polls for a
// solution from a second thread and alternates growing and expanding on the
// clock, which no seed makes reproducible.
class SingleThreadPRMstar final : public og::PRMstar {
 public:
  using og::PRMstar::PRMstar;

  bool connected() {
    for (Vertex s : startM_)
      for (Vertex g : goalM_)
        if (sameComponent(s, g)) return true;
    return false;
  }

  ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override {
    checkValidity();
    auto* goal = dynamic_cast<ob::GoalSampleableRegion*>(pdef_->getGoal().get());
    if (goal == nullptr) return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
    while (const ob::State* st = pis_.nextStart()) startM_.push_back(addMilestone(si_->cloneState(st)));
    if (startM_.empty()) return ob::PlannerStatus::INVALID_START;
    if (goalM_.empty()) {
      if (const ob::State* st = pis_.nextGoal(ptc)) goalM_.push_back(addMilestone(si_->cloneState(st)));
    }
    if (goalM_.empty()) return ob::PlannerStatus::INVALID_GOAL;
    growRoadmap(ptc);
    ob::PathPtr solution;
    maybeConstructSolution(startM_, goalM_, solution);  // sets the best path when start and goal are connected
    if (!solution) return ob::PlannerStatus::TIMEOUT;
    ob::PlannerSolution psol(solution);
    psol.setPlannerName(getName());
    pdef_->addSolutionPath(psol);
    return ob::PlannerStatus::EXACT_SOLUTION;
  }
};

// One configured planner with the progress it reports for the termination condition.
struct LegPlanner {
  ob::PlannerPtr planner;
  std::function<int64_t()> iterations;
  std::function<bool()> solved;
};

LegPlanner make_planner(const std::string& name, const ob::SpaceInformationPtr& si) {
  LegPlanner lp;
  auto rrt_like = [&lp](std::shared_ptr<og::RRTstar> p) {
    og::RRTstar* raw = p.get();
    lp.iterations = [raw] { return static_cast<int64_t>(raw->numIterations()); };
    lp.solved = [raw] { return std::isfinite(raw->bestCost().value()); };
    lp.planner = std::move(p);
  };
  if (name == "RRTstar") {
    rrt_like(std::make_shared<og::RRTstar>(si));
  } else if (name == "InformedRRTstar") {
    rrt_like(std::make_shared<og::InformedRRTstar>(si));
  } else if (name == "BITstar") {
    auto p = std::make_shared<og::BITstar>(si);
    og::BITstar* raw = p.get();
    lp.iterations = [raw] { return static_cast<int64_t>(raw->numIterations()); };
    lp.solved = [raw] { return std::isfinite(raw->bestCost().value()); };
    lp.planner = std::move(p);
  } else {  // PRMstar (the declaration admits nothing else)
    auto p = std::make_shared<SingleThreadPRMstar>(si);
    SingleThreadPRMstar* raw = p.get();
    lp.iterations = [raw] { return static_cast<int64_t>(raw->milestoneCount()); };
    lp.solved = [raw] { return raw->connected(); };
    lp.planner = std::move(p);
  }
  return lp;
}

bool shortcut(og::PathSimplifier& ps, og::PathGeometric& path) {
#if OMPL_VERSION_VALUE >= 1007000
  return ps.partialShortcutPath(path);
#else
  return ps.shortcutPath(path);
#endif
}

std::vector<Vec3> to_points(const og::PathGeometric& path) {
  std::vector<Vec3> out;
  out.reserve(path.getStateCount());
  for (size_t k = 0; k < path.getStateCount(); ++k) out.push_back(to_vec(path.getState(static_cast<unsigned>(k))));
  return out;
}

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

class OmplReference final : public Reference {
 public:
  static std::vector<ParamSpec> parameters() {
    const double inf = std::numeric_limits<double>::infinity();
    return {
        ParamSpec::positive("speed", 0.25, "m/s", "constant speed along the planned path (at most robot.v_max)"),
        ParamSpec::string_list("via", {},
                               "tags of the openings to pass, e.g. [purple] (every opening with one of these tags); "
                               "empty: plan start -> goal directly"),
        ParamSpec::choice("order", "along", {"along", "listed"},
                          "along: openings in the order they lie along start -> goal; listed: in the order of the "
                          "tags in `via`"),
        ParamSpec::choice("planner", "RRTstar", {"RRTstar", "InformedRRTstar", "BITstar", "PRMstar"},
                          "OMPL planner of each free-space leg (objective: path length)"),
        ParamSpec::positive("time_limit", 1.0, "s",
                            "cap on the group's planning in CPU seconds, shared by its legs (a leg that reaches it "
                            "gives a path that depends on the machine's speed)")
            .not_tunable(),
        ParamSpec::integer("iterations", 0, 0, 100000000,
                           "deterministic budget per leg: RRT*/InformedRRT* samples, BIT* iterations, PRM* roadmap "
                           "states (0: 1000, 1000, 4000, 600); past it, planning goes on until a path exists or time_limit")
            .not_tunable(),
        ParamSpec::real("clearance", 0.0, "m", 0.0, inf,
                        "least distance from the path to every static obstacle, at least robot.radius (0: "
                        "robot.radius + 0.1 m, capped at half the smallest side of the openings in `via`)"),
        ParamSpec::positive("approach", 1.0, "m",
                            "waypoints this far before and after each opening's centre, along its normal"),
        ParamSpec::boolean("simplify", true, "shorten each leg (reduceVertices, collapseCloseVertices, shortcutPath)"),
        ParamSpec::boolean("smooth", true,
                           "B-spline smoothing of the whole path, kept only if the path stays collision-free"),
    };
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    const SceneInfo& scene = ctx.scene();
    speed_ = p.get_double("speed");
    if (speed_ > scene.limits.v_max)
      p.fail("speed", "the reference speed " + json_number(speed_) + " m/s exceeds robot.v_max = " +
                          json_number(scene.limits.v_max) + " m/s: the robots could not follow it");
    if (scene.world == nullptr) p.fail("via", "the ompl reference needs the scene's static world (none was given)");
    const World& world = *scene.world;
    planner_name_ = p.get_string("planner");
    const double approach = p.get_double("approach");
    iterations_ = p.get_int("iterations");
    if (iterations_ == 0) iterations_ = default_iterations(planner_name_);
    const double time_limit = p.get_double("time_limit");
    const Vec3 start = scene.start, goal = scene.goal;

    const std::vector<Opening> openings = select_openings(p, world, start, goal);

    // Clearance: explicit (at least the robot radius, at most what every opening admits) or automatic.
    const double radius = scene.limits.radius;
    clearance_ = p.get_double("clearance");
    const bool automatic = !(clearance_ > 0.0);
    const Opening* tightest = nullptr;
    double cap = std::numeric_limits<double>::infinity();
    for (const Opening& o : openings) {
      const double admits = 0.5 * std::min(o.width, o.height);
      if (admits < cap) cap = admits, tightest = &o;
    }
    if (automatic) {
      clearance_ = std::min(radius + kAutoMargin, cap);
      if (clearance_ < radius)
        p.fail("via", opening_name(*tightest) + " (" + json_number(tightest->width) + " m x " +
                          json_number(tightest->height) + " m) is too small for a robot of radius " +
                          json_number(radius) + " m: it admits a clearance of at most " + json_number(cap) + " m");
    } else {
      if (clearance_ < radius)
        p.fail("clearance", "clearance " + json_number(clearance_) + " m is below robot.radius = " +
                                json_number(radius) + " m: the robots would touch the obstacles along the path");
      for (const Opening& o : openings) {
        const double admits = 0.5 * std::min(o.width, o.height);
        if (clearance_ > admits)
          p.fail("clearance", "clearance " + json_number(clearance_) + " m closes " + opening_name(o) + ": a " +
                                  json_number(o.width) + " m x " + json_number(o.height) +
                                  " m opening admits at most " + json_number(admits) + " m");
      }
    }

    FreeSpace free(world, clearance_, scene.arena_min, scene.arena_max);
    const std::string why = " with clearance " + json_number(clearance_) + " m";
    if (!free.state_free(start))
      p.fail("clearance", "the group's start " + fmt_point(start) + " is outside the arena or closer than " +
                              json_number(clearance_) + " m to an obstacle");
    if (!free.state_free(goal))
      p.fail("clearance", "the group's goal " + fmt_point(goal) + " is outside the arena or closer than " +
                              json_number(clearance_) + " m to an obstacle");

    // Waypoints before and after each opening; the passages are straight and checked here.
    struct Passage {
      Vec3 before, center, after;
    };
    std::vector<Passage> passages;
    Vec3 prev = start;
    for (const Opening& o : openings) {
      const Vec3 n = o.normal.normalized();
      double side = n.dot(o.center - prev);
      if (std::abs(side) < 1e-9) side = n.dot(goal - start);
      const double s = side < 0.0 ? -1.0 : 1.0;
      Passage ps{o.center - s * approach * n, o.center, o.center + s * approach * n};
      for (const auto& [pt, word] : {std::pair{ps.before, "before"}, std::pair{ps.after, "after"}})
        if (!free.state_free(pt))
          p.fail("via", "the waypoint " + fmt_point(pt) + " " + json_number(approach) + " m " + word + " " +
                            opening_name(o) + " is outside the arena or blocked" + why +
                            " (change `approach` or the clearance)");
      if (!free.segment_free(ps.before, ps.center) || !free.segment_free(ps.center, ps.after))
        p.fail("via", "no straight passage through " + opening_name(o) + why + ": something blocks it within " +
                          json_number(approach) + " m of the opening");
      passages.push_back(ps);
      prev = ps.after;
    }

    // The legs OMPL solves, with names for the messages.
    struct Leg {
      Vec3 a, b;
      std::string from, to;
    };
    std::vector<Leg> legs;
    {
      Vec3 a = start;
      std::string from = "the start " + fmt_point(start);
      for (size_t k = 0; k < passages.size(); ++k) {
        legs.push_back({a, passages[k].before, from, "the waypoint before " + opening_name(openings[k])});
        a = passages[k].after;
        from = "the waypoint after " + opening_name(openings[k]);
      }
      legs.push_back({a, goal, from, "the goal " + fmt_point(goal)});
    }

    std::vector<Vec3> path;
    {
      OmplSession session;
      const auto t0 = Clock::now();  // after the lock: waiting for another group's planning is not counted
      const double cpu_start = thread_cpu_seconds();
      int remaining = 0;
      for (const Leg& l : legs) remaining += (l.b - l.a).norm() > 0.0;
      for (size_t k = 0; k < legs.size(); ++k) {
        const Leg& l = legs[k];
        LegInfo info;
        info.from = l.from;
        info.to = l.to;
        std::vector<Vec3> pts{l.a};
        if ((l.b - l.a).norm() > 0.0) {
          const double used = thread_cpu_seconds() - cpu_start;
          const double budget = std::max(0.0, time_limit - used) / std::max(1, remaining--);
          info.seed = leg_seed(scene.seed, scene.group, static_cast<int>(k));
          pts = plan_leg(p, free, scene, l.a, l.b, budget, p.get_bool("simplify"), info, session.log());
          if (info.hit_time_limit)
            std::cerr << "warning: ompl reference of group '" << scene.group << "': planning " << l.from << " -> "
                      << l.to << " reached its share of time_limit (" << fmt_seconds(budget) << " s of CPU time) after "
                      << info.iterations << " of " << iterations_
                      << " iterations; the path depends on this machine's speed (raise time_limit or lower "
                         "iterations for a reproducible plan)\n";
        }
        info.length = Polyline(pts).length();
        legs_.push_back(info);
        // Concatenate: leg k, then the passage through opening k (its centre and the point after).
        for (size_t j = path.empty() ? 0 : 1; j < pts.size(); ++j) path.push_back(pts[j]);
        if (k < passages.size()) {
          path.push_back(passages[k].center);
          path.push_back(passages[k].after);
        }
      }
      if (!free.path_free(path))  // each piece was checked; this guards the concatenation
        p.fail("via", "internal error: the concatenated path is not collision-free" + why);
      smoothed_ = false;
      if (p.get_bool("smooth") && path.size() >= 3) {
        std::vector<Vec3> smooth = smooth_path(free, scene, path, std::min(0.25, 0.25 * approach));
        if (free.path_free(smooth) && (smooth.front() - path.front()).norm() == 0.0 &&
            (smooth.back() - path.back()).norm() == 0.0) {
          path = std::move(smooth);
          smoothed_ = true;
        }
      }
      planning_seconds_ = std::chrono::duration<double>(Clock::now() - t0).count();
      planning_cpu_seconds_ = thread_cpu_seconds() - cpu_start;
    }
    openings_ = openings;
    path_ = Polyline(path, false);
    points_ = std::move(path);
    end_time_ = path_.length() / speed_;
  }

  ReferenceSample sample(double t) const override {
    ReferenceSample r;
    if (!(t >= 0.0)) {  // before the start (or NaN): at the first point, at rest
      r.p = path_.at(0.0).p;
      return r;
    }
    if (t >= end_time_) {
      r.p = path_.points().back();
      return r;
    }
    const PolylinePoint at = path_.at(speed_ * t);
    r.p = at.p;
    r.v = speed_ * at.tangent;
    return r;
  }

  double end_time() const override { return end_time_; }

  // Not part of the Reference interface (yet): wall and CPU time of the planning
  // (legs, post-processing and checks; not the wait for another group's planning).
  double planning_seconds() const { return planning_seconds_; }
  double planning_cpu_seconds() const { return planning_cpu_seconds_; }
  const std::vector<Vec3>& path_points() const { return points_; }

  // A JSON object describing the plan (for a host that asks; same signature a
  // future `virtual std::string describe() const` in Reference would have).
  std::string describe() const {
    std::string j = "{\"type\":\"ompl\",\"planner\":\"" + planner_name_ + "\",\"clearance\":" +
                    json_number(clearance_) + ",\"iterations_per_leg\":" + std::to_string(iterations_) +
                    ",\"planning_seconds\":" + json_number(planning_seconds_) +
                    ",\"planning_cpu_seconds\":" + json_number(planning_cpu_seconds_) +
                    ",\"length\":" + json_number(path_.length()) + ",\"end_time\":" + json_number(end_time_) +
                    ",\"smoothed\":" + (smoothed_ ? "true" : "false") + ",\"openings\":[";
    for (size_t k = 0; k < openings_.size(); ++k)
      j += std::string(k ? "," : "") + "{\"tag\":\"" + openings_[k].tag + "\",\"center\":" +
           json_vector(openings_[k].center) + "}";
    j += "],\"legs\":[";
    for (size_t k = 0; k < legs_.size(); ++k) {
      const LegInfo& l = legs_[k];
      j += std::string(k ? "," : "") + "{\"seed\":" + std::to_string(l.seed) +
           ",\"iterations\":" + std::to_string(l.iterations) + ",\"seconds\":" + json_number(l.seconds) +
           ",\"length\":" + json_number(l.length) + ",\"planned\":" + (l.planned ? "true" : "false") +
           ",\"simplified\":" + (l.simplified ? "true" : "false") +
           ",\"hit_time_limit\":" + (l.hit_time_limit ? "true" : "false") + "}";
    }
    return j + "]}";
  }

 private:
  // The openings named in `via`, in the order the path passes them.
  static std::vector<Opening> select_openings(const Params& p, const World& world, const Vec3& start,
                                              const Vec3& goal) {
    std::vector<std::string> tags;
    for (const std::string& tag : p.get_strings("via")) {
      if (tag.empty()) p.fail("via", "an empty tag");
      if (std::find(tags.begin(), tags.end(), tag) != tags.end()) p.fail("via", "the tag '" + tag + "' is listed twice");
      tags.push_back(tag);
    }
    const Vec3 dir = (goal - start).norm() > 0.0 ? Vec3((goal - start).normalized()) : Vec3::UnitX();
    struct Item {
      Opening o;
      size_t tag_rank;
      double along;
      size_t index;
    };
    std::vector<Item> items;
    for (size_t t = 0; t < tags.size(); ++t) {
      bool found = false;
      for (size_t k = 0; k < world.openings().size(); ++k) {
        const Opening& o = world.openings()[k];
        if (o.tag != tags[t]) continue;
        found = true;
        items.push_back({o, t, dir.dot(o.center - start), k});
      }
      if (!found) {
        std::vector<std::string> known;
        for (const Opening& o : world.openings())
          if (std::find(known.begin(), known.end(), o.tag) == known.end()) known.push_back(o.tag);
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "'" : ", '") + k + "'";
        p.fail("via", "no opening is tagged '" + tags[t] + "'" +
                          (known.empty() ? std::string("; the scene has no openings")
                                         : "; the scene's openings are tagged " + list));
      }
    }
    const bool listed = p.get_string("order") == "listed";
    std::stable_sort(items.begin(), items.end(), [listed](const Item& a, const Item& b) {
      if (listed && a.tag_rank != b.tag_rank) return a.tag_rank < b.tag_rank;
      if (a.along != b.along) return a.along < b.along;
      return a.index < b.index;
    });
    std::vector<Opening> out;
    for (const Item& it : items) out.push_back(it.o);
    return out;
  }

  static ob::SpaceInformationPtr make_space(const FreeSpace& free, const SceneInfo& scene) {
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    ob::RealVectorBounds bounds(3);
    for (int a = 0; a < 3; ++a) {
      bounds.setLow(a, scene.arena_min[a]);
      bounds.setHigh(a, scene.arena_max[a]);
    }
    space->setBounds(bounds);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([&free](const ob::State* s) { return free.state_free(to_vec(s)); });
    si->setMotionValidator(std::make_shared<SweptSphereValidator>(si.get(), free));
    // Not used by our motion validator, but by anything that interpolates by resolution: 2 cm steps.
    si->setStateValidityCheckingResolution(std::min(1.0, 0.02 / space->getMaximumExtent()));
    si->setup();
    return si;
  }

  // Plans one free-space leg a -> b; throws a ConfigError naming the leg's end points when no path is found.
  std::vector<Vec3> plan_leg(const Params& p, const FreeSpace& free, const SceneInfo& scene, const Vec3& a,
                             const Vec3& b, double budget, bool simplify, LegInfo& info, const CapturedLog& log) {
    const auto t0 = Clock::now();
    ompl::RNG::setSeed(info.seed);  // before any OMPL object of this leg exists (see the file comment)
    ob::SpaceInformationPtr si = make_space(free, scene);
    ob::ScopedState<> sa(si->getStateSpace()), sb(si->getStateSpace());
    set_state(sa.get(), a);
    set_state(sb.get(), b);
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    pdef->setStartAndGoalStates(sa, sb, kGoalThreshold);
    pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
    LegPlanner lp = make_planner(planner_name_, si);
    lp.planner->setProblemDefinition(pdef);
    lp.planner->setup();

    // Stop at the iteration budget once a path exists; else at the CPU-time budget
    // (or, on a machine so loaded that the thread hardly runs, at kWallFactor times it).
    const double cpu_deadline = thread_cpu_seconds() + budget;
    const auto wall_deadline =
        t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kWallFactor * budget));
    const int64_t target = iterations_;
    bool hit = false;
    ob::PlannerTerminationCondition ptc([&] {
      if (lp.iterations() >= target && lp.solved()) return true;
      if (thread_cpu_seconds() >= cpu_deadline || Clock::now() >= wall_deadline) return hit = true;
      return false;
    });
    lp.planner->solve(ptc);
    info.planned = true;
    info.iterations = lp.iterations();
    info.hit_time_limit = hit;
    info.seconds = std::chrono::duration<double>(Clock::now() - t0).count();

    if (!pdef->hasExactSolution()) {
      const std::string ompl_said = log.last();
      p.fail("via", "no collision-free path from " + info.from + " to " + info.to + " with clearance " +
                        json_number(clearance_) + " m (" + planner_name_ + ", " + std::to_string(info.iterations) +
                        " iterations in " + fmt_seconds(info.seconds) +
                        " s): every way between them is closed at this clearance (an opening narrower than twice "
                        "the clearance, or blocked), or time_limit is too short to find it" +
                        (ompl_said.empty() ? std::string() : " [OMPL: " + ompl_said + "]"));
    }
    og::PathGeometric raw(*pdef->getSolutionPath()->as<og::PathGeometric>());
    // The leg ends exactly at a and b (the goal threshold allows 1e-9 m).
    set_state(raw.getState(0), a);
    set_state(raw.getState(static_cast<unsigned>(raw.getStateCount() - 1)), b);
    std::vector<Vec3> pts = to_points(raw);
    if (!free.path_free(pts))
      p.fail("via", "internal error: OMPL's path from " + info.from + " to " + info.to + " is not collision-free");
    if (simplify) {
      og::PathGeometric path(raw);
      og::PathSimplifier ps(si);
      bool more = ps.reduceVertices(path);
      ps.collapseCloseVertices(path);
      for (int times = 0; more && times < 5; ++times) more = ps.reduceVertices(path);
      more = true;
      for (int times = 0; more && times < 5; ++times) more = shortcut(ps, path);
      std::vector<Vec3> shorter = to_points(path);
      if (shorter.size() >= 2 && shorter.front() == a && shorter.back() == b && free.path_free(shorter)) {
        pts = std::move(shorter);
        info.simplified = true;
      }
    }
    return pts;
  }

  // OMPL's B-spline smoothing of the whole path (not checked here). The path is
  // first cut into pieces of at most `piece` m: the B-spline rounds a corner over
  // about one piece on each side, so the passages through the openings (straight
  // for `approach` m on both sides of the centre) stay straight near the walls.
  static std::vector<Vec3> smooth_path(const FreeSpace& free, const SceneInfo& scene, const std::vector<Vec3>& pts,
                                       double piece) {
    ompl::RNG::setSeed(leg_seed(scene.seed, scene.group, 1000));
    ob::SpaceInformationPtr si = make_space(free, scene);
    og::PathGeometric path(si);
    ob::ScopedState<> st(si->getStateSpace());
    for (size_t k = 0; k < pts.size(); ++k) {
      const int n = k == 0 ? 1 : std::max(1, static_cast<int>(std::ceil((pts[k] - pts[k - 1]).norm() / piece)));
      for (int j = 1; j <= n; ++j) {
        set_state(st.get(), k == 0 ? pts[0] : (j == n ? pts[k] : pts[k - 1] + (pts[k] - pts[k - 1]) * (double(j) / n)));
        path.append(st.get());
      }
    }
    og::PathSimplifier ps(si);
    ps.smoothBSpline(path, 5);
    return to_points(path);
  }

  double speed_ = 0.25;
  double end_time_ = 0.0;
  double clearance_ = 0.0;
  double planning_seconds_ = 0.0;
  double planning_cpu_seconds_ = 0.0;
  int64_t iterations_ = 0;
  bool smoothed_ = false;
  std::string planner_name_;
  std::vector<Opening> openings_;
  std::vector<LegInfo> legs_;
  std::vector<Vec3> points_;
  Polyline path_;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::OmplReference, "ompl",
                  "OMPL-planned path through the tagged openings, followed at constant speed, holding at the goal")
