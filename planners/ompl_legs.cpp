// The `ompl` reference's legs: one OMPL problem per free-space leg, planned to
// an iteration budget (or a CPU-time cap), simplified and checked, and the
// B-spline smoothing of the whole path; the seeds and the OMPL session they
// run in (ompl_reference.cpp says why).
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/config.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <utility>

#include "gibbsflock/geometry.hpp"
#include "gibbsflock/splitmix.hpp"
#include "ompl_planning.hpp"

namespace gibbsflock::ompl_planner {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using Clock = std::chrono::steady_clock;

constexpr double kGoalThreshold = 1e-9;  // [m] a leg ends exactly at its end point
constexpr double kWallFactor = 10.0;     // wall-clock cap of a leg, in multiples of its CPU-time budget

constexpr uint64_t mix(uint64_t x) { return splitmix64(x); }
uint64_t fnv1a(const std::string& s) {
  uint64_t h = 0xCBF29CE484222325ULL;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001B3ULL;
  return h;
}

std::mutex& ompl_mutex() {
  static std::mutex m;
  return m;
}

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

// Runs the planner of `pdef` until the iteration budget once a path exists,
// else the CPU-time budget (or, on a machine so loaded that the thread hardly
// runs, kWallFactor times it).
void solve_leg(const PlanSettings& settings, const ob::SpaceInformationPtr& si,
               const std::shared_ptr<ob::ProblemDefinition>& pdef, double budget, Clock::time_point t0, LegInfo& info) {
  LegPlanner lp = make_planner(settings.planner, si);
  lp.planner->setProblemDefinition(pdef);
  lp.planner->setup();
  const double cpu_deadline = thread_cpu_seconds() + budget;
  const auto wall_deadline =
      t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kWallFactor * budget));
  const int64_t target = settings.iterations;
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
}

// The simplified leg (reduceVertices, collapseCloseVertices, shortcuts), kept
// in `pts` only if it still runs from a to b and is collision-free.
void simplify_leg(const ob::SpaceInformationPtr& si, const og::PathGeometric& raw, const FreeSpace& free,
                  const Vec3& a, const Vec3& b, LegInfo& info, std::vector<Vec3>& pts) {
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

}  // namespace

int64_t default_iterations(const std::string& planner) {
  if (planner == "BITstar") return 4000;
  if (planner == "PRMstar") return 600;
  return 1000;  // RRTstar, InformedRRTstar
}

std::uint_fast32_t leg_seed(uint64_t scene_seed, const std::string& group, int leg) {
  const uint64_t h = mix(mix(scene_seed) ^ fnv1a(group) ^ mix(static_cast<uint64_t>(leg) + 0x51ED));
  return static_cast<std::uint_fast32_t>(h % 2147483646ULL + 1ULL);
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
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

std::string opening_name(const Opening& o) { return "opening '" + o.tag + "' at " + fmt_point(o.center); }

void CapturedLog::log(const std::string& text, ompl::msg::LogLevel level, const char*, int) {
  if (level < ompl::msg::LOG_WARN) return;
  if (text.find("Random number generation already started") != std::string::npos) return;  // our reseeding
  messages.push_back(text);
}

OmplSession::OmplSession() : lock_(ompl_mutex()), previous_level_(ompl::msg::getLogLevel()) {
  ompl::msg::useOutputHandler(&log_);
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
}

OmplSession::~OmplSession() {
  ompl::msg::restorePreviousOutputHandler();
  ompl::msg::setLogLevel(previous_level_);
}

std::vector<Vec3> plan_leg(const Params& p, const PlanSettings& settings, const FreeSpace& free,
                           const SceneInfo& scene, const Vec3& a, const Vec3& b, double budget, LegInfo& info,
                           const CapturedLog& log) {
  const auto t0 = Clock::now();
  ompl::RNG::setSeed(info.seed);  // before any OMPL object of this leg exists (see ompl_reference.cpp)
  ob::SpaceInformationPtr si = make_space(free, scene);
  ob::ScopedState<> sa(si->getStateSpace()), sb(si->getStateSpace());
  set_state(sa.get(), a);
  set_state(sb.get(), b);
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(sa, sb, kGoalThreshold);
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
  solve_leg(settings, si, pdef, budget, t0, info);
  if (!pdef->hasExactSolution()) {
    const std::string ompl_said = log.last();
    p.fail("via", "no collision-free path from " + info.from + " to " + info.to + " with clearance " +
                      json_number(settings.clearance) + " m (" + settings.planner + ", " +
                      std::to_string(info.iterations) + " iterations in " + fmt_seconds(info.seconds) +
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
  if (settings.simplify) simplify_leg(si, raw, free, a, b, info, pts);
  return pts;
}

std::vector<Vec3> smooth_path(const FreeSpace& free, const SceneInfo& scene, const std::vector<Vec3>& pts,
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

}  // namespace gibbsflock::ompl_planner
