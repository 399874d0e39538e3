// The paper's metrics (Section IV) and the collision counts, as JSON.
#include <nlohmann/json.hpp>

#include <cmath>

#include "gibbsflock/simulator.hpp"

namespace gibbsflock {

namespace {
// JSON has no infinity: a distance never observed is written as null.
nlohmann::json dist(double d) { return std::isfinite(d) ? nlohmann::json(d) : nlohmann::json(nullptr); }
}  // namespace

std::string Simulation::metrics_json(double wall_seconds) const {
  using nlohmann::json;
  json j;
  j["scene"] = scene_name_;
  j["seed"] = seed_;
  j["dt"] = dt_;
  j["steps"] = step_;
  j["simulated_time"] = time();
  j["robots"] = json::array();
  const double samples = std::max<int64_t>(1, control_steps_);
  bool any_collision = false;
  for (const auto& r : rules_) any_collision = any_collision || r.robot_steps > 0;

  json groups = json::object();
  double sum_rdev = 0, sum_u = 0, sum_ua = 0, sum_L = 0;
  double st_min = INFINITY, dy_min = INFINITY, in_min = INFINITY;
  bool all_success = !any_collision;
  for (size_t gi = 0; gi < groups_.size(); ++gi) {
    const GroupRuntime& g = groups_[gi];
    const GroupMetrics& gm = group_metrics_[gi];
    Vec3 centroid = Vec3::Zero();
    double worst = 0.0, L = 0, u = 0, ua = 0, gs = INFINITY, gd = INFINITY, gin = INFINITY;
    for (int k = 0; k < g.count; ++k) {
      const size_t i = static_cast<size_t>(g.first + k);
      const RobotMetrics& m = robot_metrics_[i];
      centroid += states_[i].p;
      worst = std::max(worst, (states_[i].p - g.goal).norm());
      L += m.L;
      u += m.sum_u_cmd / samples;
      ua += m.sum_u_applied / samples;
      gs = std::min(gs, m.r_static_min);
      gd = std::min(gd, m.r_dynamic_min);
      gin = std::min(gin, m.r_inter_min);
      json r;
      r["id"] = g.first + k;
      r["group"] = g.name;
      r["L"] = m.L;
      r["u_avg"] = m.sum_u_cmd / samples;
      r["u_avg_applied"] = m.sum_u_applied / samples;
      r["r_min"] = dist(std::min({m.r_inter_min, m.r_static_min, m.r_dynamic_min}));
      r["r_inter_min"] = dist(m.r_inter_min);
      r["r_static_min"] = dist(m.r_static_min);
      r["r_dynamic_min"] = dist(m.r_dynamic_min);
      r["final_goal_distance"] = (states_[i].p - g.goal).norm();
      j["robots"].push_back(r);
    }
    centroid /= g.count;
    const double cerr = (centroid - g.goal).norm();
    const bool pos_ok = cerr <= centroid_tol_ && worst <= robot_tol_;
    json gj;
    gj["count"] = g.count;
    gj["controller"] = g.controller_type;
    gj["r_dev"] = gm.sum_r_dev / std::max<int64_t>(1, metric_samples_);
    gj["r_dev_centroid"] = gm.sum_centroid_dev / std::max<int64_t>(1, metric_samples_);
    gj["u_avg"] = u / g.count;
    gj["u_avg_applied"] = ua / g.count;
    gj["L_avg"] = L / g.count;
    gj["r_static_min"] = dist(gs);
    gj["r_dynamic_min"] = dist(gd);
    gj["r_inter_min"] = dist(gin);
    gj["steady_nn_distance"] = gm.steady_samples > 0 ? json(gm.sum_steady_nn / gm.steady_samples) : json(nullptr);
    gj["steady_samples"] = gm.steady_samples;
    gj["final_centroid_goal_distance"] = cerr;
    gj["final_max_robot_goal_distance"] = worst;
    gj["time_to_goal"] = gm.time_to_goal >= 0 ? json(gm.time_to_goal) : json(nullptr);
    gj["at_goal"] = pos_ok;
    gj["reference_type"] = g.reference->type_name();
    gj["reference_build_seconds"] = g.reference_build_seconds;
    groups[g.name] = gj;
    all_success = all_success && pos_ok;
    sum_rdev += gj["r_dev"].get<double>();
    sum_u += u;
    sum_ua += ua;
    sum_L += L;
    st_min = std::min(st_min, gs);
    dy_min = std::min(dy_min, gd);
    in_min = std::min(in_min, gin);
  }
  const double n = std::max(1, robot_count());
  j["groups"] = groups;
  json overall;
  overall["r_dev"] = sum_rdev / std::max<size_t>(1, groups_.size());
  overall["u_avg"] = sum_u / n;
  overall["u_avg_applied"] = sum_ua / n;
  overall["L_avg"] = sum_L / n;
  overall["r_static_min"] = dist(st_min);
  overall["r_dynamic_min"] = dist(dy_min);
  overall["r_inter_min"] = dist(in_min);
  overall["r_min"] = dist(std::min({st_min, dy_min, in_min}));
  j["overall"] = overall;
  const char* names[4] = {"inter_robot", "static", "dynamic", "arena"};
  const double thresholds[4] = {2 * limits_.radius, limits_.radius, 2 * limits_.radius, 0.0};
  json col;
  int64_t total = 0;
  for (int r = 0; r < 4; ++r) {
    json c;
    c["robot_steps"] = rules_[r].robot_steps;
    c["events"] = rules_[r].events;
    if (r < 3) {
      c["threshold"] = thresholds[r];
      c["min_distance"] = dist(rules_[r].min_distance);
    }
    total += rules_[r].events;
    col[names[r]] = c;
  }
  col["dynamic"]["threshold_note"] = "r_c + r_beta of each obstacle (other-group robots: 2 r_c)";
  j["collisions"] = col;
  j["collision_events"] = total;
  j["success"] = all_success;
  const double rs = std::max<double>(1, static_cast<double>(control_steps_) * n);
  json cs;
  cs["candidates_per_robot_step"] = static_cast<double>(sum_candidates_) / rs;
  cs["iterations_per_robot_step"] = static_cast<double>(sum_iterations_) / rs;
  cs["energy_evaluations_per_robot_step"] = static_cast<double>(sum_energy_) / rs;
  // Share of those evaluations taken from another robot's work in the same step (shared clique work).
  cs["reused_evaluation_share"] = sum_energy_ > 0 ? static_cast<double>(sum_reused_) / static_cast<double>(sum_energy_) : 0.0;
  cs["max_iterations"] = max_iterations_;
  j["controller_stats"] = cs;
  if (!exact_sensing_) {
    const SensingStats st = sensing_stats();
    const int64_t used = st.heard + st.held;
    json se;
    se["position_noise"] = sensing_.position_noise;
    se["velocity_noise"] = sensing_.velocity_noise;
    se["delay"] = sensing_.delay_steps * dt_;
    se["packet_loss"] = sensing_.packet_loss;
    se["states_heard"] = st.heard;
    se["states_lost"] = st.lost;
    se["states_held"] = st.held;
    se["states_dropped"] = st.dropped;
    se["loss_rate"] = st.heard + st.lost > 0 ? static_cast<double>(st.lost) / static_cast<double>(st.heard + st.lost) : 0.0;
    se["mean_age"] = used > 0 ? st.sum_age / static_cast<double>(used) : 0.0;
    se["max_age"] = sensing_.max_age;
    se["extrapolate"] = sensing_.extrapolate;
    se["obstacle_noise"] = sensing_.obstacle_noise;
    se["max_age_seen"] = st.max_age;
    j["sensing"] = se;
  }
  json tm;
  tm["note"] = "wall-clock figures vary between runs; everything else is deterministic";
  tm["t_cal_avg"] = sum_compute_ / samples;  // all robots' control computation per step (the paper's t_cal^avg)
  tm["t_cal_per_robot_avg"] = sum_compute_ / rs;
  tm["control_wall_per_step"] = sum_control_wall_ / samples;
  tm["wall_time"] = wall_seconds;
  tm["real_time_factor"] = wall_seconds > 0 ? time() / wall_seconds : 0.0;
  tm["threads"] = threads_;
  if (control_budget_ > 0.0) {
    tm["control_budget"] = control_budget_;
    tm["over_budget_robot_steps"] = over_budget_steps_;
  }
  j["timing"] = tm;
  if (transport_) {
    const std::string t = transport_->stats_json();
    j["transport"] = t.empty() ? json{{"name", transport_->name()}} : json::parse(t);
  }
  return j.dump(2) + "\n";
}

std::string Simulation::scene_geometry_json() const {
  using nlohmann::json;
  json j;
  j["arena"] = {{"min", {arena_min_.x(), arena_min_.y(), arena_min_.z()}}, {"max", {arena_max_.x(), arena_max_.y(), arena_max_.z()}}};
  json shapes = json::array();
  for (const auto& s : world_->shapes()) shapes.push_back(json::parse(s->describe()));
  j["static"] = shapes;
  json sources = json::array();
  for (const auto& s : sources_) {
    json e;
    e["type"] = s->type_name();
    e["name"] = s->instance_name();
    e["shapes"] = json::parse(s->describe());
    sources.push_back(e);
  }
  j["sources"] = sources;
  json openings = json::array();
  for (const auto& o : world_->openings())
    openings.push_back({{"tag", o.tag},
                        {"center", {o.center.x(), o.center.y(), o.center.z()}},
                        {"normal", {o.normal.x(), o.normal.y(), o.normal.z()}},
                        {"width_axis", {o.width_axis.x(), o.width_axis.y(), o.width_axis.z()}},
                        {"width", o.width},
                        {"height", o.height}});
  j["openings"] = openings;
  json groups = json::array();
  for (const auto& g : groups_)
    groups.push_back({{"name", g.name}, {"count", g.count}, {"start", {g.start.x(), g.start.y(), g.start.z()}},
                      {"goal", {g.goal.x(), g.goal.y(), g.goal.z()}}, {"controller", g.controller_type}});
  j["groups"] = groups;
  j["robot_radius"] = limits_.radius;
  return j.dump(2) + "\n";
}

}  // namespace gibbsflock
