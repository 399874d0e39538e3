#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>

#include "gibbsflock/config.hpp"

namespace gibbsflock {

const ConfigNode* ConfigNode::get(const std::string& key) const {
  for (const auto& [k, v] : entries)
    if (k == key) return &v;
  return nullptr;
}
ConfigNode* ConfigNode::get(const std::string& key) {
  for (auto& [k, v] : entries)
    if (k == key) return &v;
  return nullptr;
}
void ConfigNode::set(const std::string& key, ConfigNode value, const SourceLoc& key_loc) {
  for (size_t k = 0; k < entries.size(); ++k)
    if (entries[k].first == key) {
      entries[k].second = std::move(value);
      key_locs[k] = key_loc;
      return;
    }
  entries.push_back(ConfigEntry{key, std::move(value)});
  key_locs.push_back(key_loc);
}
void ConfigNode::erase(const std::string& key) {
  for (size_t k = 0; k < entries.size(); ++k)
    if (entries[k].first == key) {
      entries.erase(entries.begin() + static_cast<long>(k));
      key_locs.erase(key_locs.begin() + static_cast<long>(k));
      return;
    }
}

namespace {

SourceLoc loc_of(const YAML::Mark& m, const std::string& file) {
  SourceLoc l;
  l.file = file;
  if (m.line >= 0) {
    l.line = m.line + 1;
    l.column = m.column + 1;
  }
  return l;
}

// A scene has thousands of nodes at most; aliases can multiply a few lines
// into billions (a "YAML bomb"), so the expansion is counted and capped, in
// nodes and in the bytes copied: scalars, keys and each node's YAML path (a
// long scalar or key repeated through a few levels of aliases is gigabytes,
// or quadratic work, in few nodes).
constexpr size_t kMaxNodes = 250'000;  // about 50 000 cylinders written out
constexpr size_t kMaxBytes = size_t{64} << 20;
// Scenes nest a few levels; an alias inside its own anchor (`a: &a [*a]`)
// makes yaml-cpp's node graph cyclic, which would recurse until the stack
// overflows. The cap also bounds the recursion of deep but finite documents.
constexpr int kMaxDepth = 64;

struct Budget {
  size_t nodes = kMaxNodes;
  size_t bytes = kMaxBytes;
  void charge(const SourceLoc& loc, const std::string& path, size_t text) {
    if (text > bytes)
      throw ConfigError(loc, path, "the document expands to more than " + std::to_string(kMaxBytes >> 20) +
                                       " MiB of text (scalars, keys and their YAML paths; aliases repeated too "
                                       "often?)");
    bytes -= text;
  }
};

ConfigNode convert(const YAML::Node& n, const std::string& file, const std::string& path, Budget& budget,
                   int depth = 0) {
  ConfigNode out;
  out.loc = loc_of(n.Mark(), file);
  if (budget.nodes == 0)
    throw ConfigError(out.loc, path, "the document expands to more than " + std::to_string(kMaxNodes) +
                                         " nodes (aliases repeated too often?)");
  if (depth > kMaxDepth)
    throw ConfigError(out.loc, path, "the document nests deeper than " + std::to_string(kMaxDepth) +
                                         " levels (an alias used inside its own anchor?)");
  --budget.nodes;
  budget.charge(out.loc, path, path.size());
  switch (n.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      out.kind = ConfigNode::Kind::Null;
      break;
    case YAML::NodeType::Scalar:
      out.kind = ConfigNode::Kind::Scalar;
      budget.charge(out.loc, path, n.Scalar().size());
      out.scalar = n.Scalar();
      out.quoted = n.Tag() == "!";
      break;
    case YAML::NodeType::Sequence: {
      out.kind = ConfigNode::Kind::Sequence;
      size_t k = 0;
      for (const auto& item : n) out.items.push_back(convert(item, file, path + "[" + std::to_string(k++) + "]", budget, depth + 1));
      break;
    }
    case YAML::NodeType::Map:
      out.kind = ConfigNode::Kind::Map;
      for (const auto& kv : n) {
        const SourceLoc kl = loc_of(kv.first.Mark(), file);
        if (!kv.first.IsScalar()) throw ConfigError(kl, path, "a mapping key must be a plain name");
        budget.charge(kl, path, kv.first.Scalar().size());
        const std::string key = kv.first.Scalar();
        if (out.get(key)) throw ConfigError(kl, path.empty() ? key : path + "." + key, "duplicate key '" + key + "'");
        out.entries.push_back(ConfigEntry{key, convert(kv.second, file, path.empty() ? key : path + "." + key, budget, depth + 1)});
        out.key_locs.push_back(kl);
      }
      break;
  }
  return out;
}

ConfigNode parse(const std::string& text, const std::string& origin) {
  try {
    YAML::Node root = YAML::Load(text);
    Budget budget;
    return convert(root, origin, "", budget);
  } catch (const YAML::ParserException& e) {
    SourceLoc l = loc_of(e.mark, origin);
    throw ConfigError(l, "", "YAML syntax error: " + e.msg);
  }
}

}  // namespace

ConfigNode load_yaml_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(SourceLoc{path, 0, 0}, "", "cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

ConfigNode parse_yaml_string(const std::string& text, const std::string& origin) { return parse(text, origin); }

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(SourceLoc{"--set " + text, 0, 0}, "", "expected PATH=VALUE, e.g. groups.*.count=6");
  return Override{text.substr(0, eq), text.substr(eq + 1)};
}

std::vector<std::string> split_path(const std::string& p) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : p) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

namespace {

std::string element_label(const ConfigNode& item) {
  if (!item.is_map()) return "";
  if (const ConfigNode* n = item.get("name"); n && n->is_scalar()) return n->scalar;
  if (const ConfigNode* t = item.get("type"); t && t->is_scalar()) return t->scalar;
  return "";
}

void apply_at(ConfigNode& node, const std::vector<std::string>& parts, size_t k, const ConfigNode& value,
              const Override& o, const std::string& done) {
  const SourceLoc where{o.origin(), 0, 0};
  const std::string& seg = parts[k];
  const bool last = k + 1 == parts.size();
  const std::string here = done.empty() ? seg : done + "." + seg;
  if (seg.empty()) throw ConfigError(where, o.path, "empty path segment");
  if (node.is_seq()) {
    std::vector<ConfigNode*> targets;
    if (seg == "*") {
      for (auto& item : node.items) targets.push_back(&item);
    } else if (std::all_of(seg.begin(), seg.end(), ::isdigit)) {
      size_t idx = 0;
      const auto [end, ec] = std::from_chars(seg.data(), seg.data() + seg.size(), idx);
      if (ec != std::errc() || end != seg.data() + seg.size() || idx >= node.items.size())
        throw ConfigError(where, o.path, "index " + seg + " is past the end of '" + done + "' (" +
                                             std::to_string(node.items.size()) + " elements)");
      targets.push_back(&node.items[idx]);
    } else {
      std::vector<std::string> labels;
      for (auto& item : node.items) {
        const std::string label = element_label(item);
        labels.push_back(label);
        if (label == seg) targets.push_back(&item);
        else if (item.is_map()) {
          const ConfigNode* t = item.get("type");
          if (t && t->is_scalar() && t->scalar == seg) targets.push_back(&item);
        }
      }
      if (targets.empty()) {
        std::string have;
        for (const auto& l : labels) have += (have.empty() ? "" : ", ") + l;
        throw ConfigError(where, o.path, "no element named '" + seg + "' in '" + done + "' (have: " + have + ")");
      }
    }
    for (ConfigNode* t : targets) {
      if (last) *t = value;
      else apply_at(*t, parts, k + 1, value, o, here);
    }
    return;
  }
  if (node.kind == ConfigNode::Kind::Null && !last) {
    node.kind = ConfigNode::Kind::Map;
  }
  if (!node.is_map())
    throw ConfigError(where, o.path, "'" + (done.empty() ? std::string("<root>") : done) +
                                         "' is a single value, it has no key '" + seg + "'");
  ConfigNode* child = node.get(seg);
  if (last) {
    node.set(seg, value, where);
    return;
  }
  if (!child) {
    std::vector<std::string> keys;
    for (const auto& e : node.entries) keys.push_back(e.first);
    const std::string hint = nearest_name(seg, keys);
    // A section written nowhere yet (e.g. safety_filter) may be created by --set;
    // validation then checks every key it receives.
    ConfigNode fresh;
    fresh.kind = ConfigNode::Kind::Map;
    fresh.loc = where;
    if (!hint.empty() && hint != seg)
      throw ConfigError(where, o.path, "no key '" + seg + "' under '" + (done.empty() ? "<root>" : done) +
                                           "'; did you mean '" + hint + "'?");
    node.set(seg, fresh, where);
    child = node.get(seg);
  }
  apply_at(*child, parts, k + 1, value, o, here);
}

void relocate(ConfigNode& n, const SourceLoc& where) {
  n.loc = where;
  for (auto& l : n.key_locs) l = where;
  for (auto& i : n.items) relocate(i, where);
  for (auto& e : n.entries) relocate(e.second, where);
}

}  // namespace

void apply_override(ConfigNode& root, const Override& o) {
  ConfigNode value = parse_yaml_string(o.value, o.origin());
  relocate(value, SourceLoc{o.origin(), 0, 0});
  apply_at(root, split_path(o.path), 0, value, o, "");
}

std::string nearest_name(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  size_t best_d = std::string::npos;
  for (const auto& n : names) {
    const size_t a = word.size(), b = n.size();
    std::vector<size_t> prev(b + 1), cur(b + 1);
    for (size_t j = 0; j <= b; ++j) prev[j] = j;
    for (size_t i = 1; i <= a; ++i) {
      cur[0] = i;
      for (size_t j = 1; j <= b; ++j) {
        const size_t sub = prev[j - 1] + (std::tolower(word[i - 1]) == std::tolower(n[j - 1]) ? 0 : 1);
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
      }
      std::swap(prev, cur);
    }
    if (prev[b] < best_d) {
      best_d = prev[b];
      best = n;
    }
  }
  const size_t limit = std::max<size_t>(2, word.size() / 3);
  return best_d <= limit ? best : "";
}

}  // namespace gibbsflock
