// Parameters bound to members and setters (gibbsflock/bind.hpp): every member
// type and setter form takes the validated value, the declarations are the
// bound ones in order, a member of the wrong type does not compile, and what
// only the declaration knows at run time is checked when the bindings are made.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/config.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;

namespace {

struct Inner {
  double gain = 0.0;
  int count = 0;
  static const ParamBindings<Inner>& bindings() {
    static const ParamBindings<Inner> b{
        {ParamSpec::positive("gain", 1.5, "", "a gain"), &Inner::gain},
        {ParamSpec::integer("count", 2, 0, 10, "a count"), &Inner::count},
    };
    return b;
  }
};

struct Grid {
  int n = 0;
  bool zero = false;
  static const ParamBindings<Grid>& bindings() {
    static const ParamBindings<Grid> b{
        {ParamSpec::integer("n", 4, 1, 100, "divisions"), &Grid::n},
        {ParamSpec::boolean("zero", false, "with zero"), &Grid::zero},
    };
    return b;
  }
};

enum class Mode { kFast, kExact };

struct Everything {
  double d = 0.0;
  int i = 0;
  int64_t l = 0;
  bool b = false;
  std::string s, c;
  Vec3 v3 = Vec3::Zero();
  Eigen::Vector2d v2 = Eigen::Vector2d::Zero();
  std::vector<double> vec;
  std::vector<std::string> strings;
  std::vector<std::vector<double>> points;
  std::vector<Vec3> points3;
  Inner inner;
  Params raw_section;
  std::vector<Inner> records;
  std::vector<Params> raw_records;
  PluginEntry plugin;
  std::vector<PluginEntry> plugins;
  Grid grid;
  struct Settings {
    double limit = 0.0;
  } settings;
  // Set by setters.
  Mode mode = Mode::kFast;
  double doubled = 0.0;
  int value_line = 0;
  std::vector<int> record_counts;
  std::vector<std::string> record_paths;
  std::string section_path;
  bool saw_context = false;

  void set_doubled(double x) { doubled = 2.0 * x; }

  static const ParamBindings<Everything>& bindings() {
    static const ParamBindings<Everything> b{
        {ParamSpec::real("d", 0.5, "m", 0.0, 1.0, "a double"), &Everything::d},
        {ParamSpec::integer("i", 3, -5, 5, "an int"), &Everything::i},
        {ParamSpec::integer("l", 7, 0, int64_t{1} << 40, "an int64"), &Everything::l},
        {ParamSpec::boolean("b", false, "a bool"), &Everything::b},
        {ParamSpec::string("s", "x", "a string"), &Everything::s},
        {ParamSpec::choice("c", "one", {"one", "two"}, "a choice"), &Everything::c},
        {ParamSpec::vector("v3", {1, 2, 3}, 3, "m", "a 3-vector"), &Everything::v3},
        {ParamSpec::vector("v2", {4, 5}, 2, "m", "a 2-vector"), &Everything::v2},
        {ParamSpec::vector("vec", {}, -1, "", "any numbers"), &Everything::vec},
        {ParamSpec::string_list("strings", {}, "strings"), &Everything::strings},
        {ParamSpec::point_list("points", 2, "m", "2-d points"), &Everything::points},
        {ParamSpec::point_list("points3", 3, "m", "3-d points"), &Everything::points3},
        {ParamSpec::section("inner", Inner::bindings().specs(), "a bound section"), &Everything::inner},
        {ParamSpec::section("raw_section", Inner::bindings().specs(), "a section as Params"), &Everything::raw_section},
        {ParamSpec::records("records", Inner::bindings().specs(), "bound records"), &Everything::records},
        {ParamSpec::records("raw_records", Inner::bindings().specs(), "records as Params"), &Everything::raw_records},
        {ParamSpec::plugin("plugin", "energy", "a plugin entry"), &Everything::plugin},
        {ParamSpec::plugin_list("plugins", "energy", "plugin entries"), &Everything::plugins},
        fields_of(&Everything::grid),
        {ParamSpec::positive("limit", 9.0, "s", "a member's member"), &Everything::settings, &Settings::limit},
        // Setters: a conversion, a member function, the raw value, records with their Params, the context.
        {ParamSpec::choice("mode", "fast", {"fast", "exact"}, "a choice mapped to an enum"),
         [](Everything& e, const std::string& m) { e.mode = m == "exact" ? Mode::kExact : Mode::kFast; }},
        {ParamSpec::positive("half", 1.0, "", "doubled by a member function"), &Everything::set_doubled},
        {ParamSpec::positive("raw", 1.0, "", "seen as a Value"),
         [](Everything& e, const Value& v) { e.value_line = v.loc.line; }},
        {ParamSpec::records("each", Inner::bindings().specs(), "record by record"),
         [](Everything& e, const Inner& r, const Params& where) {
           e.record_counts.push_back(r.count);
           e.record_paths.push_back(where.path);
         }},
        {ParamSpec::section("located", Inner::bindings().specs(), "a section with its Params"),
         [](Everything& e, const Params& section, const BuildContext& ctx) {
           e.section_path = section.path;
           e.saw_context = ctx.scene().dt > 0.0;
         }},
    };
    return b;
  }
};

Params validate(const std::string& yaml, const std::vector<ParamSpec>& specs) {
  return validate_section(parse_yaml_string(yaml, "bind.yaml"), specs, gibbsflock::testing::registry(), "e");
}

class Context : public BuildContext {
 public:
  const SceneInfo& scene() const override { return scene_; }
  Owned<Plugin> create_plugin(const PluginEntry&) const override { return nullptr; }
  std::shared_ptr<void> group_shared(const std::string&, const std::function<std::shared_ptr<void>()>& make) const override {
    return make();
  }

 private:
  SceneInfo scene_ = gibbsflock::testing::default_scene();
};

// The compile-time check: a member binds only where its type fits the declaration.
static_assert(BindableTo<double, ParamType::Double> && !BindableTo<int, ParamType::Double>);
static_assert(BindableTo<int, ParamType::Int> && BindableTo<int64_t, ParamType::Int> && !BindableTo<bool, ParamType::Int>);
static_assert(BindableTo<std::string, ParamType::Choice> && !BindableTo<Mode, ParamType::Choice>);
static_assert(BindableTo<Vec3, ParamType::Vector> && !BindableTo<Vec3, ParamType::Points>);
static_assert(BindableTo<std::vector<Vec3>, ParamType::Points> && !BindableTo<std::vector<Vec3>, ParamType::Vector>);
static_assert(BindableTo<Inner, ParamType::Section> && !BindableTo<Inner, ParamType::Records>);
static_assert(BindableTo<std::vector<Inner>, ParamType::Records> && !BindableTo<Grid, ParamType::Plugin>);
// So `{ParamSpec::positive(...), &S::an_int}` does not compile (no constructor takes it) ...
static_assert(!std::is_constructible_v<Binding<Everything>, ParamSpecOf<ParamType::Double>, int Everything::*>);
static_assert(!std::is_constructible_v<Binding<Everything>, ParamSpecOf<ParamType::Bool>, std::string Everything::*>);
// ... nor does a member bound to an untyped ParamSpec, whose type is known only at run time.
static_assert(!std::is_constructible_v<Binding<Everything>, ParamSpec, double Everything::*>);
static_assert(std::is_constructible_v<Binding<Everything>, ParamSpecOf<ParamType::Double>, double Everything::*>);

TEST(Bind, DeclaresTheBoundSpecsInOrder) {
  const std::vector<ParamSpec>& specs = Everything::bindings().specs();
  std::vector<std::string> names;
  for (const ParamSpec& s : specs) names.push_back(s.name);
  const std::vector<std::string> expected = {"d",      "i",       "l",     "b",      "s",         "c",       "v3",
                                             "v2",     "vec",     "strings", "points", "points3", "inner",   "raw_section",
                                             "records", "raw_records", "plugin", "plugins", "n",    "zero",    "limit",
                                             "mode",   "half",    "raw",   "each",   "located"};
  EXPECT_EQ(names, expected);
  EXPECT_EQ(specs[12].type, ParamType::Section);
  EXPECT_EQ(specs[12].fields.size(), 2u);
  EXPECT_EQ(declared_parameters<Everything>().size(), specs.size());  // what GIBBSFLOCK_ENTRY declares
}

TEST(Bind, EveryMemberTypeAndSetterTakesItsValue) {
  const Params p = validate(R"(
d: 0.25
i: -4
l: 1099511627776
b: true
s: hello
c: two
v3: [0.5, 1.5, 2.5]
v2: [7, 8]
vec: [1, 2, 3, 4]
strings: [a, b]
points: [[1, 2], [3, 4]]
points3: [[1, 2, 3]]
inner: {gain: 3, count: 4}
raw_section: {count: 5}
records: [{count: 1}, {gain: 2, count: 9}]
raw_records: [{count: 6}]
plugin: {type: goal_velocity, k_rv: 3}
plugins: [{type: goal_position}, {type: inter_robot, name: ir}]
n: 12
zero: true
limit: 2.5
mode: exact
half: 1.25
raw: 2
each: [{count: 3}, {count: 8}]
located: {}
)",
                            Everything::bindings().specs());
  Everything e;
  Everything::bindings().apply(p, e, Context());
  EXPECT_EQ(e.d, 0.25);
  EXPECT_EQ(e.i, -4);
  EXPECT_EQ(e.l, int64_t{1} << 40);
  EXPECT_TRUE(e.b);
  EXPECT_EQ(e.s, "hello");
  EXPECT_EQ(e.c, "two");
  EXPECT_EQ(e.v3, Vec3(0.5, 1.5, 2.5));
  EXPECT_EQ(e.v2, Eigen::Vector2d(7, 8));
  EXPECT_EQ(e.vec, (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(e.strings, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(e.points, (std::vector<std::vector<double>>{{1, 2}, {3, 4}}));
  ASSERT_EQ(e.points3.size(), 1u);
  EXPECT_EQ(e.points3[0], Vec3(1, 2, 3));
  EXPECT_EQ(e.inner.gain, 3.0);
  EXPECT_EQ(e.inner.count, 4);
  EXPECT_EQ(e.raw_section.get_int("count"), 5);
  EXPECT_EQ(e.raw_section.get_double("gain"), 1.5);  // defaulted
  ASSERT_EQ(e.records.size(), 2u);
  EXPECT_EQ(e.records[0].gain, 1.5);
  EXPECT_EQ(e.records[1].count, 9);
  ASSERT_EQ(e.raw_records.size(), 1u);
  EXPECT_EQ(e.raw_records[0].get_int("count"), 6);
  EXPECT_EQ(e.plugin.type, "goal_velocity");
  EXPECT_EQ(e.plugin.params.get_double("k_rv"), 3.0);
  ASSERT_EQ(e.plugins.size(), 2u);
  EXPECT_EQ(e.plugins[1].name, "ir");
  EXPECT_EQ(e.grid.n, 12);
  EXPECT_TRUE(e.grid.zero);
  EXPECT_EQ(e.settings.limit, 2.5);
  EXPECT_EQ(e.mode, Mode::kExact);
  EXPECT_EQ(e.doubled, 2.5);
  EXPECT_EQ(e.value_line, 25);
  EXPECT_EQ(e.record_counts, (std::vector<int>{3, 8}));
  EXPECT_EQ(e.record_paths, (std::vector<std::string>{"e.each[0]", "e.each[1]"}));
  EXPECT_EQ(e.section_path, "e.located");
  EXPECT_TRUE(e.saw_context);
}

TEST(Bind, DefaultsComeFromTheDeclarations) {
  const Params p = validate("{plugin: {type: goal_velocity}}", Everything::bindings().specs());  // the one required
  Everything e;
  Everything::bindings().apply(p, e, Context());
  EXPECT_EQ(e.d, 0.5);
  EXPECT_EQ(e.i, 3);
  EXPECT_EQ(e.c, "one");
  EXPECT_EQ(e.v3, Vec3(1, 2, 3));
  EXPECT_EQ(e.inner.gain, 1.5);
  EXPECT_EQ(e.grid.n, 4);
  EXPECT_EQ(e.settings.limit, 9.0);
  EXPECT_EQ(e.mode, Mode::kFast);
  EXPECT_EQ(e.doubled, 2.0);
  EXPECT_TRUE(e.records.empty());
}

// What the declaration knows only at run time fails when the bindings are made
// (the plugin's first load), naming the parameter.
template <class F>
std::string logic_error_of(F make) {
  try {
    make();
  } catch (const std::logic_error& e) {
    return e.what();
  }
  return "";
}

struct Wrong {
  Vec3 v = Vec3::Zero();
  int small = 0;
  double x = 0.0;
  void needs_context(double, const BuildContext&) {}
};

TEST(Bind, RunTimeMismatchesFailWhenMade) {
  EXPECT_NE(logic_error_of([] { ParamBindings<Wrong>{{ParamSpec::vector("v", {0, 0}, 2, "m", ""), &Wrong::v}}; })
                .find("binding of parameter 'v': the member holds 3 numbers"),
            std::string::npos);
  EXPECT_NE(logic_error_of([] {
              ParamBindings<Wrong>{{ParamSpec::integer("small", 0, 0, int64_t{1} << 40, ""), &Wrong::small}};
            }).find("do not fit the member's integer type"),
            std::string::npos);
  EXPECT_NE(logic_error_of([] {
              ParamBindings<Wrong>{{ParamSpec::real("x", 0, "", 0, 1, ""), &Wrong::x},
                                   {ParamSpec::real("x", 0, "", 0, 1, ""), &Wrong::x}};
            }).find("declared twice"),
            std::string::npos);
  EXPECT_NE(logic_error_of([] {
              ParamBindings<Everything>{{ParamSpec::section("inner", Grid::bindings().specs(), ""), &Everything::inner}};
            }).find("not the bound struct's"),
            std::string::npos);
  // A setter that builds with the context, applied without one.
  const ParamBindings<Wrong> b{{ParamSpec::real("x", 0, "", 0, 1, ""), &Wrong::needs_context}};
  Wrong w;
  EXPECT_NE(logic_error_of([&] { b.apply(validate("{}", b.specs()), w); }).find("call apply(params, object, ctx)"),
            std::string::npos);
}

// A class with parameters() declares those (the form out-of-tree plugins use);
// one with neither declares none.
struct Old {
  static std::vector<ParamSpec> parameters() { return {ParamSpec::boolean("flag", true, "")}; }
};
struct Nothing {};

TEST(Bind, TheManifestTakesParametersOrBindingsOrNothing) {
  EXPECT_EQ(declared_parameters<Old>().size(), 1u);
  EXPECT_TRUE(declared_parameters<Nothing>().empty());
}

}  // namespace
