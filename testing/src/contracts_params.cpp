// Every plugin's contract (contracts.hpp): its declared parameters survive the
// effective configuration (validate -> config.yaml -> validate).
#include <algorithm>
#include <bit>

#include "contract_support.hpp"
#include "gibbsflock/config.hpp"
#include "gibbsflock/registry.hpp"

namespace gibbsflock::testing {

using namespace internal;

namespace {

bool same_value(const Value& a, const Value& b, const std::string& name, std::string* why);

bool same_entry(const PluginEntry& a, const PluginEntry& b, const std::string& where, std::string* why) {
  if (a.kind != b.kind || a.type != b.type || a.name != b.name || a.library != b.library) {
    if (why)
      *why = where + ": entry {type: " + a.type + ", name: " + a.name + "} came back as {type: " + b.type +
             ", name: " + b.name + "}";
    return false;
  }
  std::string inner;
  if (!same_params(a.params, b.params, &inner)) {
    if (why) *why = where + "." + inner;
    return false;
  }
  return true;
}

bool same_value(const Value& a, const Value& b, const std::string& name, std::string* why) {
  auto differ = [&](const std::string& what) {
    if (why) *why = name + ": " + what;
    return false;
  };
  if (a.type != b.type) return differ(std::string("type ") + to_string(a.type) + " came back as " + to_string(b.type));
  switch (a.type) {
    case ParamType::Bool:
      if (a.b != b.b) return differ(std::string(a.b ? "true" : "false") + " came back as " + (b.b ? "true" : "false"));
      break;
    case ParamType::Int:
      if (a.i != b.i) return differ(std::to_string(a.i) + " came back as " + std::to_string(b.i));
      break;
    case ParamType::Double:
      if (std::bit_cast<uint64_t>(a.d) != std::bit_cast<uint64_t>(b.d))
        return differ(num(a.d) + " came back as " + num(b.d));
      break;
    case ParamType::String:
    case ParamType::Choice:
      if (a.s != b.s) return differ("\"" + a.s + "\" came back as \"" + b.s + "\"");
      break;
    case ParamType::Vector:
      if (a.vec.size() != b.vec.size() || !same_bits(a.vec.data(), b.vec.data(), a.vec.size()))
        return differ("a vector of " + std::to_string(a.vec.size()) + " came back different");
      break;
    case ParamType::Strings:
      if (a.strings != b.strings) return differ("a list of strings came back different");
      break;
    case ParamType::Points:
      if (a.points.size() != b.points.size()) return differ("a point list changed its length");
      for (size_t k = 0; k < a.points.size(); ++k)
        if (a.points[k].size() != b.points[k].size() ||
            !same_bits(a.points[k].data(), b.points[k].data(), a.points[k].size()))
          return differ("point " + std::to_string(k) + " came back different");
      break;
    case ParamType::Section:
    case ParamType::Records:
      if (a.records.size() != b.records.size()) return differ("a list of records changed its length");
      for (size_t k = 0; k < a.records.size(); ++k) {
        std::string inner;
        if (same_params(a.records[k], b.records[k], &inner)) continue;
        const std::string index = std::to_string(k);  // named: as in same_params
        return differ((a.type == ParamType::Records ? "[" + index + "]." : std::string()) + inner);
      }
      break;
    case ParamType::Plugin:
    case ParamType::PluginList:
      if (a.plugins.size() != b.plugins.size()) return differ("a list of plugin entries changed its length");
      for (size_t k = 0; k < a.plugins.size(); ++k)
        if (!same_entry(a.plugins[k], b.plugins[k], name + "[" + std::to_string(k) + "]", why)) return false;
      break;
  }
  return true;
}

// Within the declared bounds (open or closed)?
bool in_bounds(double x, const ParamSpec& s) {
  if (!std::isfinite(x)) return false;
  if (s.lower_open ? !(x > s.lower) : !(x >= s.lower)) return false;
  if (s.upper_open ? !(x < s.upper) : !(x <= s.upper)) return false;
  return true;
}

// Moves every number of `params` (declared by `specs`) to a neighbouring
// value within bounds: doubles to the next representable one, integers by 1.
bool nudge(Params& params, const std::vector<ParamSpec>& specs) {
  bool any = false;
  for (auto& item : params.items) {
    const std::string& name = item.first;  // not a structured binding: clang 14 cannot capture one
    Value& value = item.second;
    const auto spec = std::find_if(specs.begin(), specs.end(), [&](const ParamSpec& s) { return s.name == name; });
    if (spec == specs.end()) continue;
    if (value.type == ParamType::Double) {
      for (const double to : {kInf, -kInf}) {
        const double x = std::nextafter(value.d, to);
        if (std::isnormal(x) && in_bounds(x, *spec)) {
          value.d = x;
          any = true;
          break;
        }
      }
    } else if (value.type == ParamType::Int) {
      for (const int64_t step : {int64_t{1}, int64_t{-1}}) {
        const int64_t x = value.i + step;
        if (in_bounds(static_cast<double>(x), *spec)) {
          value.i = x;
          any = true;
          break;
        }
      }
    } else if (value.type == ParamType::Section || value.type == ParamType::Records) {
      for (Params& r : value.records) any = nudge(r, spec->fields) || any;
    }
  }
  return any;
}

}  // namespace

bool same_params(const Params& a, const Params& b, std::string* why) {
  if (a.items.size() != b.items.size()) {
    // Named strings: GCC 12 warns falsely (-Wrestrict) on "(" + a temporary.
    const std::string had = std::to_string(a.items.size()), got = std::to_string(b.items.size());
    if (why) *why = "(" + had + " keys came back as " + got + ")";
    return false;
  }
  for (size_t k = 0; k < a.items.size(); ++k) {
    if (a.items[k].first != b.items[k].first) {
      if (why) *why = a.items[k].first + " came back as " + b.items[k].first;
      return false;
    }
    if (!same_value(a.items[k].second, b.items[k].second, a.items[k].first, why)) return false;
  }
  return true;
}

Findings params_round_trip(const Registry& registry, const PluginEntry& entry) {
  Findings f("params.round_trip");
  auto emit = [&](const PluginEntry& e) {
    Params wrapper;
    Value v;
    v.type = ParamType::Plugin;
    v.plugins.push_back(e);
    wrapper.items.emplace_back("plugin", std::move(v));
    return emit_params_yaml(wrapper);
  };
  auto trip = [&](const PluginEntry& e1, const std::string& label) {
    const std::string y1 = emit(e1);
    try {
      const ConfigNode root = parse_yaml_string(y1, "<effective config.yaml>");
      const Params back =
          validate_section(root, {ParamSpec::plugin("plugin", e1.kind, "the entry under test")}, registry, "");
      const PluginEntry& e2 = back.get_plugin("plugin");
      std::string why;
      const bool same = same_entry(e1, e2, e1.type, &why);
      f.expect(same, [&] { return label + ": " + why + ", through\n" + y1; });
      const std::string y2 = emit(e2);
      f.expect(y1 == y2, [&] { return label + ": the effective configuration changed on a second trip:\n" + y1 + "then\n" + y2; });
    } catch (const std::exception& ex) {
      const std::string what = ex.what();
      f.expect(false, [&] { return label + ": the effective configuration does not validate again: " + what + "\n" + y1; });
    }
  };
  trip(entry, "as written");
  if (const PluginInfo* info = registry.find(entry.kind, entry.type)) {
    PluginEntry moved = entry;
    if (nudge(moved.params, info->parameters)) trip(moved, "every number moved to its next value");
  }
  return f;
}

}  // namespace gibbsflock::testing
