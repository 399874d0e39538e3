#include "gibbsflock/scene.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <iostream>
#include <filesystem>
#include <set>

#include "gibbsflock/registry.hpp"
#include "gibbsflock/sensing_model.hpp"

namespace fs = std::filesystem;

namespace gibbsflock {

const std::vector<ParamSpec>& scene_schema() {
  static const std::vector<ParamSpec> specs = [] {
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<ParamSpec> s;
    s.push_back(ParamSpec::string("name", "", "scene name, used in result folders").make_required());
    s.push_back(ParamSpec::integer("seed", 1, 0, std::numeric_limits<int64_t>::max(), "seed of every random draw (start jitter, sensing noise)"));
    s.push_back(ParamSpec::section("time", {ParamSpec::positive("dt", 0.05, "s", "control and integration step"),
                                            ParamSpec::positive("duration", 80.0, "s", "simulated time"),
                                            ParamSpec::real("control_budget", 0.0, "s", 0.0, inf,
                                                            "wall-time budget of one robot's control per step (0: none)")
                                                .not_tunable(),
                                            ParamSpec::choice("over_budget", "warn", {"warn", "fail"},
                                                              "a control over the budget: warn (count it) or fail the run")},
                                   "time stepping"));
    s.push_back(ParamSpec::section(
        "robot",
        {ParamSpec::positive("radius", 0.12, "m", "r_c: robots are balls of this radius"),
         ParamSpec::positive("v_max", 0.3, "m/s", "speed limit (the velocity is scaled, not clipped per axis)"),
         ParamSpec::positive("u_max", 0.4, "m/s^2", "acceleration limit"),
         ParamSpec::positive("sensing_radius", 0.4631, "m", "r_s: neighbours and static obstacles are seen within it")},
        "robot model shared by every group"));
    s.push_back(ParamSpec::section("arena",
                                   {ParamSpec::vector("min", {}, 3, "m", "lower corner").make_required(),
                                    ParamSpec::vector("max", {}, 3, "m", "upper corner").make_required()},
                                   "the box robots must stay in").make_required());
    s.push_back(ParamSpec::plugin_list("obstacles", "obstacle", "obstacle-source plugins"));
    ParamSpec groups = ParamSpec::records(
        "groups",
        {ParamSpec::string("name", "", "group name (unique)").make_required(),
         ParamSpec::integer("count", 4, 1, 100000, "robots in the group").make_required(),
         ParamSpec::vector("start", {}, 3, "m", "centre of the start lattice").make_required(),
         ParamSpec::positive("spacing", 0.421, "m", "lattice spacing of the start positions"),
         ParamSpec::real("jitter", 0.05, "m", 0.0, inf, "seeded uniform jitter of start positions, per axis"),
         ParamSpec::vector("goal", {}, 3, "m", "goal position (success is measured against it)").make_required(),
         ParamSpec::plugin("reference", "reference", "the group's reference x_r(t)"),
         ParamSpec::plugin("controller", "controller", "a preset name or an inline controller entry")},
        "robot groups; groups do not communicate, each is a dynamic obstacle to the others");
    groups.required = true;
    s.push_back(groups);
    s.push_back(ParamSpec::plugin("sensing", "sensing",
                                  "how each robot perceives the others: a sensing plugin (exact, noisy, ...); a "
                                  "section without `type:` is the noisy model with its options, no section is exact"));
    s.push_back(ParamSpec::section(
        "success",
        {ParamSpec::positive("centroid_tolerance", 0.3, "m", "each group's centroid within this of its goal at the end"),
         ParamSpec::positive("robot_tolerance", 0.75, "m",
                             "every robot within this of its group's goal at the end, or within R_g + "
                             "lattice_margin if that is larger"),
         ParamSpec::real("lattice_margin", 0.3, "m", 0.0, 100.0,
                         "a group's robots may end within R_g + this of its goal, R_g the radius of its start "
                         "lattice (largest nominal distance from the start centre), so a large flock can succeed")},
        "the success rule (and no collision)"));
    s.push_back(ParamSpec::section(
        "output",
        {ParamSpec::integer("record_every", 1, 1, 1000000, "write one trajectory row per robot every N steps")},
        "what a run writes"));
    s.push_back(ParamSpec::section(
        "metrics",
        {ParamSpec::positive("steady_velocity_tolerance", 0.02, "m/s",
                             "a robot is in steady state when |v - v_r| is below this and it sees no obstacle")},
        "metric settings"));
    return s;
  }();
  return specs;
}

namespace {

std::vector<std::string> preset_dirs(const std::string& scene_dir) {
  std::vector<std::string> dirs;
  if (!scene_dir.empty()) dirs.push_back((fs::path(scene_dir) / "controllers").string());
  if (const char* env = std::getenv("GIBBSFLOCK_PRESET_PATH")) {
    std::string s = env;
    size_t start = 0;
    while (true) {
      const size_t c = s.find(':', start);
      const std::string part = s.substr(start, c == std::string::npos ? std::string::npos : c - start);
      if (!part.empty()) dirs.push_back(part);
      if (c == std::string::npos) break;
      start = c + 1;
    }
  }
  // Beside the running executable (an install under any root, e.g. a .deb unpacked elsewhere),
  // then the configured install prefix, then the source tree.
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path rel = exe.parent_path().parent_path() / GIBBSFLOCK_DATADIR_NAME / "gibbsflock/scenarios/controllers";
    if (fs::is_directory(rel, ec)) dirs.push_back(rel.lexically_normal().string());
  }
  dirs.emplace_back(GIBBSFLOCK_INSTALL_PRESET_DIR);
  dirs.emplace_back(GIBBSFLOCK_SOURCE_PRESET_DIR);
  return dirs;
}

void substitute_presets(ConfigNode& root, const std::string& scene_dir, const std::map<std::string, std::string>& files,
                        std::vector<std::string>& used) {
  ConfigNode* groups = root.get("groups");
  if (!groups || !groups->is_seq()) return;
  for (auto& g : groups->items) {
    if (!g.is_map()) continue;
    ConfigNode* c = g.get("controller");
    if (!c || !c->is_scalar()) continue;
    const std::string name = c->scalar;
    const auto given = files.find(name);
    const std::string file = given != files.end() ? given->second : find_preset(name, scene_dir);
    if (file.empty()) {
      const auto known = known_presets(scene_dir);
      std::string msg = "unknown controller preset '" + name + "'";
      const std::string hint = nearest_name(name, known);
      if (!hint.empty()) msg += "; did you mean '" + hint + "'?";
      msg += ". Known presets: ";
      for (size_t j = 0; j < known.size(); ++j) msg += (j ? ", " : "") + known[j];
      std::string gname = "?";
      if (const ConfigNode* n = g.get("name"); n && n->is_scalar()) gname = n->scalar;
      throw ConfigError(c->loc, "groups." + gname + ".controller", msg);
    }
    ConfigNode preset = load_yaml_file(file);
    if (!preset.is_map()) throw ConfigError(preset.loc, "", "a controller preset must be a mapping with `type:`");
    *c = std::move(preset);
    used.push_back(file);
  }
}

void load_declared_libraries(const ConfigNode& n, const std::string& dir, Registry& reg, bool allowed) {
  if (n.is_map()) {
    const ConfigNode* lib = n.get("library");
    if (lib && lib->is_scalar() && n.get("type")) {
      if (!allowed) throw ConfigError(lib->loc, "library", "`library:` is not allowed here");
      fs::path p(lib->scalar);
      // Only files named like plugins are ever opened: dlopen runs a library's
      // initialisers, so a scene must not be able to load arbitrary code.
      const std::string fname = p.filename().string();
      if (fname.rfind("libgibbsflock_", 0) != 0 || p.extension() != ".so")
        throw PluginLoadError(lib->loc.str() + ": library: '" + lib->scalar +
                              "' is not a plugin file name (expected libgibbsflock_<name>.so); refusing to load it");
      if (p.is_relative()) {
        // Relative to the YAML file that wrote it, never the current directory.
        const fs::path base = lib->loc.file.rfind("--set", 0) == 0 ? fs::path(dir) : fs::path(lib->loc.file).parent_path();
        p = base / p;
      }
      try {
        const std::string resolved = fs::absolute(p).lexically_normal().string();
        std::cerr << "loading plugin library " << resolved << " (" << lib->loc.str() << ")\n";
        reg.load_library(resolved);
      } catch (const PluginLoadError& e) {
        // Still a plugin-loading failure (exit 3), located at the YAML key that asked for it.
        throw PluginLoadError(lib->loc.str() + ": library: " + e.what());
      }
    }
    for (const auto& [k, v] : n.entries) load_declared_libraries(v, dir, reg, allowed);
  } else if (n.is_seq()) {
    for (const auto& i : n.items) load_declared_libraries(i, dir, reg, allowed);
  }
}

bool inside(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
}

// Names become parts of file and folder names and CSV fields: keep them plain.
bool plain_name(const std::string& n) {
  if (n.empty() || n.size() > 100 || n[0] == '.' || n[0] == '-') return false;
  return std::all_of(n.begin(), n.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'; });
}

// Robots in one scene, all groups together: beyond this a run would not fit a machine.
constexpr int64_t kMaxRobots = 100000;

// The sensing model is configured once here, so that its own checks (e.g. the
// noisy model's delay on the step grid) are errors of loading the scene.
void check_sensing(const Params& s, int64_t robots, const std::string& dir, const Registry& registry) {
  SceneInfo info;
  info.scene_name = s.get_string("name");
  info.scene_dir = dir;
  info.seed = static_cast<uint64_t>(s.get_int("seed"));
  const Params& time = s.get_section("time");
  info.dt = time.get_double("dt");
  info.duration = time.get_double("duration");
  const Params& robot = s.get_section("robot");
  info.limits = Limits{robot.get_double("radius"), robot.get_double("v_max"), robot.get_double("u_max"),
                       robot.get_double("sensing_radius")};
  info.plant = Plant(info.limits.u_max, info.limits.v_max);
  info.arena_min = s.get_section("arena").get_vec3("min");
  info.arena_max = s.get_section("arena").get_vec3("max");
  info.robot_count = static_cast<int>(robots);
  HostBuildContext ctx(registry, info);
  (void)ctx.create<SensingModel>(s.get_plugin("sensing"));
}

void check_scene(const Params& s, const std::string& dir, const Registry& registry) {
  if (!plain_name(s.get_string("name")))
    s.fail("name", "a scene name may use letters, digits, '_', '-' and '.' (not first), at most 100 characters: it "
                   "names the result folder");
  const Params& arena = s.get_section("arena");
  const Vec3 lo = arena.get_vec3("min"), hi = arena.get_vec3("max");
  if (!((hi.array() > lo.array()).all())) arena.fail("max", "arena max must exceed min on every axis");
  const Params& time = s.get_section("time");
  if (time.get_double("dt") > time.get_double("duration")) time.fail("dt", "dt is longer than the duration");
  // Before anything is allocated: the robot count over all groups (the sensing model may bound its memory by it).
  int64_t robots = 0;
  for (const Params& g : s.get_records("groups")) {
    robots += g.get_int("count");
    if (robots > kMaxRobots)
      g.fail("count", "more than " + std::to_string(kMaxRobots) + " robots in the scene, all groups together");
  }
  check_sensing(s, robots, dir, registry);
  const Params& robot = s.get_section("robot");
  if (robot.get_double("sensing_radius") <= 2 * robot.get_double("radius"))
    robot.fail("sensing_radius", "sensing radius must exceed the robot diameter 2*radius, or collisions go unseen");
  std::set<std::string> names;
  if (s.get_records("groups").empty()) s.fail("groups", "a scene needs at least one group");
  for (const Params& g : s.get_records("groups")) {
    const std::string& name = g.get_string("name");
    if (name.empty()) g.fail("name", "a group name may not be empty");
    if (!plain_name(name))
      g.fail("name", "a group name may use letters, digits, '_', '-' and '.' (not first), at most 100 characters: it "
                     "names files (reference_<group>.csv) and CSV fields");
    if (!names.insert(name).second) g.fail("name", "duplicate group name '" + name + "'");
    if (!inside(g.get_vec3("start"), lo, hi)) g.fail("start", "start is outside the arena");
    if (!inside(g.get_vec3("goal"), lo, hi)) g.fail("goal", "goal is outside the arena");
    if (g.get_double("spacing") <= 2 * robot.get_double("radius") + 2 * std::sqrt(3.0) * g.get_double("jitter"))
      g.fail("spacing", "start spacing minus jitter leaves robots overlapping (need spacing > 2*radius + 2*sqrt(3)*jitter)");
  }
}

// `sensing:` names a sensing plugin. Written as before, without `type:`, it is
// the noisy model with the options given (all zero: exact); no section at all
// is the exact model. A `type:` the user wrote is kept as written.
void default_sensing(ConfigNode& tree) {
  ConfigNode* s = tree.get("sensing");
  ConfigNode type;
  type.kind = ConfigNode::Kind::Scalar;
  if (!s) {
    ConfigNode exact;
    exact.kind = ConfigNode::Kind::Map;
    exact.loc = tree.loc;
    type.scalar = "exact";
    type.loc = tree.loc;
    exact.set("type", type, tree.loc);
    tree.set("sensing", std::move(exact), tree.loc);
    return;
  }
  if (s->kind == ConfigNode::Kind::Null) s->kind = ConfigNode::Kind::Map;  // `sensing:` alone: every option at its default
  if (!s->is_map() || s->get("type")) return;
  type.scalar = "noisy";
  type.loc = s->loc;
  s->set("type", type, s->loc);
}

LoadedScene finish(ConfigNode tree, const std::string& file, const std::string& dir, const SceneOptions& options,
                   Registry& registry) {
  LoadedScene out;
  out.file = file;
  out.dir = dir;
  if (!tree.is_map()) throw ConfigError(tree.loc, "", "a scene must be a YAML mapping");
  if (!options.controller.empty() || !options.group_controllers.empty()) {
    ConfigNode* groups = tree.get("groups");
    std::set<std::string> seen;
    if (groups && groups->is_seq())
      for (auto& g : groups->items) {
        if (!g.is_map()) continue;
        std::string preset = options.controller;
        if (const ConfigNode* n = g.get("name"); n && n->is_scalar()) {
          if (const auto it = options.group_controllers.find(n->scalar); it != options.group_controllers.end()) {
            preset = it->second;
            seen.insert(n->scalar);
          }
        }
        if (preset.empty()) continue;
        ConfigNode name;
        name.kind = ConfigNode::Kind::Scalar;
        name.scalar = preset;
        name.loc = SourceLoc{"--controller " + preset, 0, 0};
        g.set("controller", name, name.loc);
      }
    for (const auto& [group, preset] : options.group_controllers)
      if (!seen.count(group))
        throw ConfigError(SourceLoc{"--controller " + preset, 0, 0}, "groups",
                          "the scene has no group named '" + group + "' (preset " + preset + " is for it)");
  }
  substitute_presets(tree, dir, options.preset_files, out.presets_used);
  for (const auto& o : options.overrides) apply_override(tree, o);
  substitute_presets(tree, dir, options.preset_files, out.presets_used);
  if (options.seed) {
    ConfigNode seed;
    seed.kind = ConfigNode::Kind::Scalar;
    seed.scalar = std::to_string(*options.seed);
    seed.loc = SourceLoc{"--seed", 0, 0};
    tree.set("seed", seed, seed.loc);
  }
  default_sensing(tree);
  load_declared_libraries(tree, dir, registry, options.allow_libraries);
  out.params = validate_section(tree, scene_schema(), registry, "");
  check_scene(out.params, dir, registry);
  out.plugins = plugin_provenance(out.params, registry);
  out.tree = std::move(tree);
  return out;
}

}  // namespace

std::string find_preset(const std::string& name, const std::string& scene_dir) {
  if (name.empty() || name.find('/') != std::string::npos || name.find("..") != std::string::npos) return "";
  for (const auto& d : preset_dirs(scene_dir)) {
    const fs::path p = fs::path(d) / (name + ".yaml");
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  return "";
}

std::vector<std::string> known_presets(const std::string& scene_dir) {
  std::set<std::string> names;
  for (const auto& d : preset_dirs(scene_dir)) {
    std::error_code ec;
    if (!fs::is_directory(d, ec)) continue;
    for (const auto& e : fs::directory_iterator(d, ec))
      if (e.path().extension() == ".yaml") names.insert(e.path().stem().string());
  }
  return {names.begin(), names.end()};
}

LoadedScene load_scene(const std::string& file, const SceneOptions& options, Registry& registry) {
  ConfigNode tree = load_yaml_file(file);
  const std::string dir = fs::path(file).parent_path().string();
  return finish(std::move(tree), file, dir.empty() ? "." : dir, options, registry);
}

LoadedScene load_scene_text(const std::string& text, const std::string& origin, const std::string& dir,
                            const SceneOptions& options, Registry& registry) {
  return finish(parse_yaml_string(text, origin), origin, dir, options, registry);
}

std::string effective_config_yaml(const LoadedScene& scene) {
  std::string header = "# effective configuration of " + scene.file + " (every default written out)\n";
  std::vector<std::string> seen;
  for (const auto& p : scene.presets_used)
    if (std::find(seen.begin(), seen.end(), p) == seen.end()) {
      seen.push_back(p);
      header += "# preset: " + p + "\n";
    }
  return header + provenance_comments(scene.plugins) + emit_params_yaml(scene.params);
}

}  // namespace gibbsflock
