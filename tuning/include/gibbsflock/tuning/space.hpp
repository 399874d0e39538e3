// A search space: the tuned parameters, each a `--set` path into the scene with
// bounds and a scale. Bounds default to the ones the plugin declares; the
// optimisers see the unit cube [0,1]^d (log-scaled where asked).
#pragma once
#include <string>
#include <vector>

#include "gibbsflock/config.hpp"
#include "gibbsflock/params.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/scene.hpp"

namespace gibbsflock::tuning {

struct Dimension {
  std::string path;     // e.g. groups.*.controller.energies.inter_robot.k_a
  double lower = 0.0;
  double upper = 1.0;
  bool log = false;     // scale: log (lower > 0)
  bool integer = false; // the declared type is Int: values are rounded
  double start = 0.0;   // the scene's value (first match), clamped into the bounds
  bool start_clamped = false;
  bool start_uniform = true;  // every match of the path had the same value
  double start_u = 0.0;  // start in the unit cube; from_unit(start_u) returns start exactly
  std::string unit;
  std::string declared;  // declared bounds, e.g. "(0, inf)"
  SourceLoc loc;         // the space entry

  double to_unit(double x) const;
  double from_unit(double u) const;  // clamps u into [0,1], rounds integers
  std::string format(double x) const;  // the override's value text
};

struct SearchSpace {
  std::string file;
  std::string preset;  // optional `preset:`: the controller preset the space is written for
  std::vector<Dimension> dims;

  size_t size() const { return dims.size(); }
  std::vector<double> start_unit() const;
  std::vector<double> to_physical(const std::vector<double>& u) const;
  // The `--set` overrides that put point u (unit cube) into a scene.
  std::vector<Override> overrides(const std::vector<double>& u) const;
  // True when the start point reproduces the scene exactly (no clamping, every match agreed).
  bool start_is_scene() const;
};

// Parses a space file (no scene yet): a mapping {preset: NAME, parameters: [...]}
// or a bare list of {path, lower, upper, scale}. Throws ConfigError with the line.
struct SpaceEntry {
  std::string path;
  bool has_lower = false, has_upper = false;
  double lower = 0, upper = 0;
  bool log = false;
  SourceLoc loc, lower_loc, upper_loc;
};
struct SpaceFile {
  std::string file;
  std::string preset;
  std::vector<SpaceEntry> entries;
};
SpaceFile parse_space_file(const std::string& file);
SpaceFile parse_space_text(const std::string& text, const std::string& origin);

// Resolves every entry against the validated scene: the path must name a
// declared, tunable number of a plugin (or the scene); bounds default to the
// declared ones and must lie inside them. Throws ConfigError at the entry's line.
SearchSpace resolve_space(const SpaceFile& file, const LoadedScene& scene, const Registry& registry);

}  // namespace gibbsflock::tuning
