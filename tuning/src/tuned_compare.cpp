// `compare --tuned DIR...`: the tuned presets of finished tunes, labelled and placed beside their defaults.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "gibbsflock/config.hpp"
#include "gibbsflock/run.hpp"
#include "tune_internal.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace gibbsflock::tuning {

namespace {

// A folder name made fit for a label (labels name result folders and table columns).
std::string plain_label(const std::string& s) {
  std::string r;
  for (char c : s) r += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.') ? c : '_';
  while (!r.empty() && (r[0] == '.' || r[0] == '-')) r.erase(0, 1);
  return r.empty() ? std::string("tune") : r;
}

struct Tuned {
  std::string dir, base, name, label;
  std::vector<std::pair<std::string, std::string>> groups;  // (group, preset) where it is not `name`
};

// Reads one tune's folder: its tuning.json's "preset" and that the preset files are there.
Tuned read_tuned(const std::string& d) {
  const SourceLoc where{"--tuned " + d, 0, 0};
  const fs::path j = fs::path(d) / "tuning.json";
  std::error_code ec;
  if (!fs::is_regular_file(j, ec))
    throw ConfigError(where, "", "no tuning.json in " + d + " (a folder written by `gibbsflock tune`)");
  json doc;
  try {
    doc = json::parse(read_file_text(j.string()));
  } catch (const std::exception& e) {
    throw ConfigError(SourceLoc{j.string(), 0, 0}, "", std::string("cannot read: ") + e.what());
  }
  Tuned t;
  t.dir = fs::absolute(fs::path(d) / "controllers").lexically_normal().string();
  try {
    const json& p = doc.at("preset");
    t.base = p.at("base").get<std::string>();
    t.name = p.at("name").get<std::string>();
    if (!p.value("default_uniform", true))
      throw ConfigError(where, "", "the tune's groups did not all start from one controller (the scene's own "
                                   "controllers differ between groups, or a --set replaced a group's controller), so there "
                                   "is no single default to compare the tuned presets with; tune with --controller PRESET "
                                   "(or a space with `preset:`), or run the presets by hand with --set "
                                   "groups.NAME.controller=PRESET");
    if (p.contains("groups")) {
      for (const auto& g : p.at("groups")) {
        const std::string preset = g.at("preset").get<std::string>();
        if (preset != t.name) t.groups.emplace_back(g.at("group").get<std::string>(), preset);
      }
    } else if (p.value("per_group", false)) {
      throw ConfigError(where, "", "the tune wrote one preset per group, but its tuning.json (from an older gibbsflock) "
                                   "does not say which group runs which; re-run the tune");
    }
  } catch (const json::exception& e) {
    throw ConfigError(SourceLoc{j.string(), 0, 0}, "preset", std::string("not a tuning.json of `gibbsflock tune`: ") + e.what());
  }
  for (const std::string& preset : [&] {
         std::vector<std::string> all{t.name};
         for (const auto& g : t.groups) all.push_back(g.second);
         return all;
       }())
    if (!fs::is_regular_file(fs::path(t.dir) / (preset + ".yaml"), ec))
      throw ConfigError(where, "", "the tuned preset " + (fs::path(t.dir) / (preset + ".yaml")).string() +
                                       " is missing (did the tune finish?)");
  return t;
}

}  // namespace

TunedComparison add_tuned_controllers(const std::vector<std::string>& dirs, std::vector<std::string>& controllers) {
  std::vector<Tuned> tuned;
  for (const auto& d : dirs) tuned.push_back(read_tuned(d));
  // Labels: the tuned preset's name, unless two folders tune the same controller (or the name is
  // already listed); then the name plus the folder's name, plus a number if that still clashes.
  std::set<std::string> taken(controllers.begin(), controllers.end());
  for (const auto& t : tuned) taken.insert(t.base);
  for (auto& t : tuned) {
    const size_t same = std::count_if(tuned.begin(), tuned.end(), [&](const Tuned& o) { return o.name == t.name; });
    std::string label = t.name;
    if (same > 1 || taken.count(label)) label = t.name + "_" + plain_label(fs::path(t.dir).parent_path().filename().string());
    const std::string stem = label;
    for (int k = 2; taken.count(label); ++k) label = stem + "_" + std::to_string(k);
    taken.insert(label);
    t.label = label;
  }
  TunedComparison out;
  for (const auto& t : tuned) {
    out.preset_files[t.label] = (fs::path(t.dir) / (t.name + ".yaml")).string();
    for (const auto& [group, preset] : t.groups) {
      const std::string key = t.label + "@" + group;  // not a name a preset file or a label can have
      out.preset_files[key] = (fs::path(t.dir) / (preset + ".yaml")).string();
      out.group_controllers[t.label][group] = key;
    }
    out.sources[t.label] = out.preset_files[t.label];
    // Side by side: the tuned preset right after its default (added when missing) and its other tunes.
    auto it = std::find(controllers.begin(), controllers.end(), t.base);
    if (it == controllers.end()) {
      controllers.push_back(t.base);
      it = controllers.end() - 1;
    }
    ++it;
    while (it != controllers.end() && it->rfind(t.base + "_tuned", 0) == 0) ++it;
    controllers.insert(it, t.label);
  }
  return out;
}

}  // namespace gibbsflock::tuning
