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
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/geometry.hpp"
#include "gibbsflock/path_reference.hpp"
#include "gibbsflock/reference.hpp"
#include "ompl_planning.hpp"

namespace gibbsflock {
namespace {

using namespace ompl_planner;
using Clock = std::chrono::steady_clock;

// The straight passage through an opening: `approach` m before its centre, the centre, as far after it.
struct Passage {
  Vec3 before, center, after;
};

// A free-space leg OMPL solves, with names for the messages.
struct Leg {
  Vec3 a, b;
  std::string from, to;
};

class OmplReference final : public Reference {
 public:
  static const ParamBindings<OmplReference>& bindings() {
    const double inf = std::numeric_limits<double>::infinity();
    static const ParamBindings<OmplReference> b{
        {ParamSpec::positive("speed", 0.25, "m/s", "constant speed along the planned path (at most robot.v_max)"),
         &OmplReference::speed_},
        {ParamSpec::string_list("via", {},
                                "tags of the openings to pass, e.g. [purple] (every opening with one of these tags); "
                                "empty: plan start -> goal directly"),
         &OmplReference::via_},
        {ParamSpec::choice("order", "along", {"along", "listed"},
                           "along: openings in the order they lie along start -> goal; listed: in the order of the "
                           "tags in `via`"),
         [](OmplReference& r, const std::string& order) { r.order_listed_ = order == "listed"; }},
        {ParamSpec::choice("planner", "RRTstar", {"RRTstar", "InformedRRTstar", "BITstar", "PRMstar"},
                           "OMPL planner of each free-space leg (objective: path length)"),
         &OmplReference::settings_, &PlanSettings::planner},
        {ParamSpec::positive("time_limit", 1.0, "s",
                             "cap on the group's planning in CPU seconds, shared by its legs (a leg that reaches it "
                             "gives a path that depends on the machine's speed)")
             .not_tunable(),
         &OmplReference::time_limit_},
        {ParamSpec::integer("iterations", 0, 0, 100000000,
                            "deterministic budget per leg: RRT*/InformedRRT* samples, BIT* iterations, PRM* roadmap "
                            "states (0: 1000, 1000, 4000, 600); past it, planning goes on until a path exists or "
                            "time_limit")
             .not_tunable(),
         &OmplReference::settings_, &PlanSettings::iterations},
        {ParamSpec::real("clearance", 0.0, "m", 0.0, inf,
                         "least distance from the path to every static obstacle, at least robot.radius (0: "
                         "robot.radius + 0.1 m, capped at half the smallest side of the openings in `via`)"),
         &OmplReference::clearance_},
        {ParamSpec::positive("approach", 1.0, "m",
                             "waypoints this far before and after each opening's centre, along its normal"),
         &OmplReference::approach_},
        {ParamSpec::boolean("simplify", true, "shorten each leg (reduceVertices, collapseCloseVertices, shortcutPath)"),
         &OmplReference::settings_, &PlanSettings::simplify},
        {ParamSpec::boolean("smooth", true,
                            "B-spline smoothing of the whole path, kept only if the path stays collision-free"),
         &OmplReference::smooth_},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    bindings().apply(p, *this);
    const SceneInfo& scene = ctx.scene();
    ConstantSpeedPath::check_speed(p, speed_, scene.limits.v_max);
    if (scene.world == nullptr) p.fail("via", "the ompl reference needs the scene's static world (none was given)");
    const World& world = *scene.world;
    if (settings_.iterations == 0) settings_.iterations = default_iterations(settings_.planner);
    const Vec3 start = scene.start, goal = scene.goal;

    const std::vector<Opening> openings = select_openings(p, world, start, goal);
    settings_.clearance = choose_clearance(p, openings, scene.limits.radius);
    FreeSpace free(world, settings_.clearance, scene.arena_min, scene.arena_max);
    if (!free.state_free(start))
      p.fail("clearance", "the group's start " + fmt_point(start) + " is outside the arena or closer than " +
                              json_number(settings_.clearance) + " m to an obstacle");
    if (!free.state_free(goal))
      p.fail("clearance", "the group's goal " + fmt_point(goal) + " is outside the arena or closer than " +
                              json_number(settings_.clearance) + " m to an obstacle");
    const std::vector<Passage> passages = make_passages(p, free, openings, start, goal);
    std::vector<Vec3> path = plan_path(p, free, scene, make_legs(openings, passages, start, goal), passages);
    openings_ = openings;
    points_ = path;
    path_ = ConstantSpeedPath(std::move(path), speed_);
  }

  ReferenceSample sample(double t) const override { return path_.sample(t); }
  double end_time() const override { return path_.end_time(); }

  // Not part of the Reference interface (yet): wall and CPU time of the planning
  // (legs, post-processing and checks; not the wait for another group's planning).
  double planning_seconds() const { return planning_seconds_; }
  double planning_cpu_seconds() const { return planning_cpu_seconds_; }
  const std::vector<Vec3>& path_points() const { return points_; }

  // A JSON object describing the plan (for a host that asks; same signature a
  // future `virtual std::string describe() const` in Reference would have).
  std::string describe() const {
    std::string j = "{\"type\":\"ompl\",\"planner\":\"" + settings_.planner + "\",\"clearance\":" +
                    json_number(settings_.clearance) + ",\"iterations_per_leg\":" + std::to_string(settings_.iterations) +
                    ",\"planning_seconds\":" + json_number(planning_seconds_) +
                    ",\"planning_cpu_seconds\":" + json_number(planning_cpu_seconds_) +
                    ",\"length\":" + json_number(path_.length()) + ",\"end_time\":" + json_number(path_.end_time()) +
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
  std::vector<Opening> select_openings(const Params& p, const World& world, const Vec3& start,
                                       const Vec3& goal) const {
    std::vector<std::string> tags;
    for (const std::string& tag : via_) {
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
    const bool listed = order_listed_;
    std::stable_sort(items.begin(), items.end(), [listed](const Item& a, const Item& b) {
      if (listed && a.tag_rank != b.tag_rank) return a.tag_rank < b.tag_rank;
      if (a.along != b.along) return a.along < b.along;
      return a.index < b.index;
    });
    std::vector<Opening> out;
    for (const Item& it : items) out.push_back(it.o);
    return out;
  }

  // Clearance: explicit (at least the robot radius, at most what every opening admits) or automatic.
  double choose_clearance(const Params& p, const std::vector<Opening>& openings, double radius) const {
    double clearance = clearance_;
    const bool automatic = !(clearance > 0.0);
    const Opening* tightest = nullptr;
    double cap = std::numeric_limits<double>::infinity();
    for (const Opening& o : openings) {
      const double admits = 0.5 * std::min(o.width, o.height);
      if (admits < cap) cap = admits, tightest = &o;
    }
    if (automatic) {
      clearance = std::min(radius + kAutoMargin, cap);
      if (clearance < radius)
        p.fail("via", opening_name(*tightest) + " (" + json_number(tightest->width) + " m x " +
                          json_number(tightest->height) + " m) is too small for a robot of radius " +
                          json_number(radius) + " m: it admits a clearance of at most " + json_number(cap) + " m");
      return clearance;
    }
    if (clearance < radius)
      p.fail("clearance", "clearance " + json_number(clearance) + " m is below robot.radius = " + json_number(radius) +
                              " m: the robots would touch the obstacles along the path");
    for (const Opening& o : openings) {
      const double admits = 0.5 * std::min(o.width, o.height);
      if (clearance > admits)
        p.fail("clearance", "clearance " + json_number(clearance) + " m closes " + opening_name(o) + ": a " +
                                json_number(o.width) + " m x " + json_number(o.height) + " m opening admits at most " +
                                json_number(admits) + " m");
    }
    return clearance;
  }

  std::string with_clearance() const { return " with clearance " + json_number(settings_.clearance) + " m"; }

  // Waypoints before and after each opening; the passages are straight and checked here.
  std::vector<Passage> make_passages(const Params& p, const FreeSpace& free, const std::vector<Opening>& openings,
                                     const Vec3& start, const Vec3& goal) const {
    const double approach = approach_;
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
                            opening_name(o) + " is outside the arena or blocked" + with_clearance() +
                            " (change `approach` or the clearance)");
      if (!free.segment_free(ps.before, ps.center) || !free.segment_free(ps.center, ps.after))
        p.fail("via", "no straight passage through " + opening_name(o) + with_clearance() +
                          ": something blocks it within " + json_number(approach) + " m of the opening");
      passages.push_back(ps);
      prev = ps.after;
    }
    return passages;
  }

  // start -> before_1, after_1 -> before_2, ..., after_K -> goal.
  static std::vector<Leg> make_legs(const std::vector<Opening>& openings, const std::vector<Passage>& passages,
                                    const Vec3& start, const Vec3& goal) {
    std::vector<Leg> legs;
    Vec3 a = start;
    std::string from = "the start " + fmt_point(start);
    for (size_t k = 0; k < passages.size(); ++k) {
      legs.push_back({a, passages[k].before, from, "the waypoint before " + opening_name(openings[k])});
      a = passages[k].after;
      from = "the waypoint after " + opening_name(openings[k]);
    }
    legs.push_back({a, goal, from, "the goal " + fmt_point(goal)});
    return legs;
  }

  // Every leg planned in one OMPL session, sharing time_limit, each followed by
  // the passage through its opening; then the whole path smoothed.
  std::vector<Vec3> plan_path(const Params& p, const FreeSpace& free, const SceneInfo& scene,
                              const std::vector<Leg>& legs, const std::vector<Passage>& passages) {
    std::vector<Vec3> path;
    OmplSession session;
    const auto t0 = Clock::now();  // after the lock: waiting for another group's planning is not counted
    const double cpu_start = thread_cpu_seconds();
    const double time_limit = time_limit_;
    int remaining = 0;
    for (const Leg& l : legs) remaining += (l.b - l.a).norm() > 0.0;
    for (size_t k = 0; k < legs.size(); ++k) {
      const double left = time_limit - (thread_cpu_seconds() - cpu_start);
      const std::vector<Vec3> pts = plan_one(p, free, scene, legs[k], static_cast<int>(k), left, remaining, session);
      // Concatenate: leg k, then the passage through opening k (its centre and the point after).
      for (size_t j = path.empty() ? 0 : 1; j < pts.size(); ++j) path.push_back(pts[j]);
      if (k < passages.size()) {
        path.push_back(passages[k].center);
        path.push_back(passages[k].after);
      }
    }
    if (!free.path_free(path))  // each piece was checked; this guards the concatenation
      p.fail("via", "internal error: the concatenated path is not collision-free" + with_clearance());
    smoothed_ = false;
    if (smooth_ && path.size() >= 3) {
      std::vector<Vec3> smooth = smooth_path(free, scene, path, std::min(0.25, 0.25 * approach_));
      if (free.path_free(smooth) && (smooth.front() - path.front()).norm() == 0.0 &&
          (smooth.back() - path.back()).norm() == 0.0) {
        path = std::move(smooth);
        smoothed_ = true;
      }
    }
    planning_seconds_ = std::chrono::duration<double>(Clock::now() - t0).count();
    planning_cpu_seconds_ = thread_cpu_seconds() - cpu_start;
    return path;
  }

  // Leg k's points (just its start when it has zero length), recorded in legs_.
  // It gets its share of the CPU seconds `left` among the `remaining` legs to plan.
  std::vector<Vec3> plan_one(const Params& p, const FreeSpace& free, const SceneInfo& scene, const Leg& l, int k,
                             double left, int& remaining, const OmplSession& session) {
    LegInfo info;
    info.from = l.from;
    info.to = l.to;
    std::vector<Vec3> pts{l.a};
    if ((l.b - l.a).norm() > 0.0) {
      const double budget = std::max(0.0, left) / std::max(1, remaining--);
      info.seed = leg_seed(scene.seed, scene.group, k);
      pts = plan_leg(p, settings_, free, scene, l.a, l.b, budget, info, session.log());
      if (info.hit_time_limit)
        std::cerr << "warning: ompl reference of group '" << scene.group << "': planning " << l.from << " -> " << l.to
                  << " reached its share of time_limit (" << fmt_seconds(budget) << " s of CPU time) after "
                  << info.iterations << " of " << settings_.iterations
                  << " iterations; the path depends on this machine's speed (raise time_limit or lower "
                     "iterations for a reproducible plan)\n";
    }
    info.length = Polyline(pts).length();
    legs_.push_back(info);
    return pts;
  }

  double speed_ = 0.25;
  std::vector<std::string> via_;
  bool order_listed_ = false;
  double time_limit_ = 1.0;
  double clearance_ = 0.0;  // as declared (0: automatic); settings_.clearance is the one used
  double approach_ = 1.0;
  bool smooth_ = true;
  double planning_seconds_ = 0.0;
  double planning_cpu_seconds_ = 0.0;
  bool smoothed_ = false;
  PlanSettings settings_;
  std::vector<Opening> openings_;
  std::vector<LegInfo> legs_;
  std::vector<Vec3> points_;
  ConstantSpeedPath path_;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::OmplReference, "ompl",
                  "OMPL-planned path through the tagged openings, followed at constant speed, holding at the goal")
