// Parameters bound to the members (or setters) that take their values, so that
// a plugin writes each parameter name once: the declaration and where its value
// goes are one entry, in the spirit of OMPL's declareParam.
//
//   static const ParamBindings<GoalPosition>& bindings() {
//     static const ParamBindings<GoalPosition> b{
//         {ParamSpec::positive("k_rp", 5.0, "", "position tracking gain k_rp"), &GoalPosition::k_rp_},
//     };
//     return b;
//   }
//   void configure(const Params& p, const BuildContext&) override { bindings().apply(p, *this); }
//
// GIBBSFLOCK_ENTRY declares bindings().specs() when the class has no parameters().
//
// A member's type must fit the declaration's ParamType (BindableTo, checked at
// compile time; the builders of ParamSpec return a ParamSpecOf<type>):
//   Bool: bool               Int: an integer type (its range must hold the bounds)
//   Double: double           String, Choice: std::string
//   Vector: std::vector<double>, or Eigen::Matrix<double, N, 1> (e.g. Vec3) of the declared size N
//   Strings: std::vector<std::string>
//   Points: std::vector<std::vector<double>>, or a std::vector of fixed-size vectors of the declared size
//   Section: Params, or a struct S with its own `static const ParamBindings<S>& bindings()`
//   Records: std::vector of either     Plugin: PluginEntry     PluginList: std::vector<PluginEntry>
// Sizes and integer ranges are runtime values of the declaration: they are
// checked when the bindings are made (the plugin's first load), as std::logic_error.
//
// A setter (a lambda, function or member function; not generic) converts instead:
//   (T&, V)                        V one of the member types above: the decoded value
//   (T&, const Value&)             the validated value itself (also for an untyped ParamSpec)
//   (T&, const S&, const Params&)  Section / Records: each decoded into S (S::bindings()) with
//                                  its Params, for fail()
// each optionally followed by `const BuildContext&` (to build nested plugins; apply
// must then be given the context). Members and setters are set in declaration
// order. Also: {spec, &T::settings, &Settings::field} binds a member's member, and
// fields_of(&T::member) declares a bound struct's fields at this level (not as
// a section), e.g. the grid every sampler shares.
#pragma once
#include <concepts>
#include <cstddef>
#include <functional>
#include <initializer_list>
#include <limits>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "gibbsflock/params.hpp"

namespace gibbsflock {

class BuildContext;

namespace bind_detail {

template <class M>
struct FixedVector : std::false_type {};
template <int N>
struct FixedVector<Eigen::Matrix<double, N, 1>> : std::bool_constant<(N > 0)> {
  static constexpr int size = N;
};
template <class M>
struct Element {
  using type = void;
};
template <class E, class A>
struct Element<std::vector<E, A>> {
  using type = E;
};
template <class M>
using element_t = typename Element<M>::type;

template <class M>
concept Integer = std::integral<M> && !std::same_as<M, bool>;
// A struct that declares its own fields (a section's or a record's).
template <class M>
concept Bound = requires(const Params& p, M& m) { M::bindings().apply(p, m); };
template <class M>
concept FixedList = FixedVector<element_t<M>>::value && std::same_as<M, std::vector<element_t<M>>>;
template <class M>
concept BoundList = !std::is_void_v<element_t<M>> && Bound<element_t<M>>;

// The declared size a member of type M needs (-1: any).
template <class M>
constexpr int fixed_size() {
  if constexpr (FixedVector<M>::value) return FixedVector<M>::size;
  else if constexpr (FixedList<M>) return FixedVector<element_t<M>>::size;
  else return -1;
}

}  // namespace bind_detail

// Whether a member (or a setter's value) of type M can take a value declared as PT.
template <class M, ParamType PT>
concept BindableTo =
    (PT == ParamType::Bool && std::same_as<M, bool>) || (PT == ParamType::Int && bind_detail::Integer<M>) ||
    (PT == ParamType::Double && std::same_as<M, double>) ||
    ((PT == ParamType::String || PT == ParamType::Choice) && std::same_as<M, std::string>) ||
    (PT == ParamType::Vector && (std::same_as<M, std::vector<double>> || bind_detail::FixedVector<M>::value)) ||
    (PT == ParamType::Strings && std::same_as<M, std::vector<std::string>>) ||
    (PT == ParamType::Points && (std::same_as<M, std::vector<std::vector<double>>> || bind_detail::FixedList<M>)) ||
    (PT == ParamType::Section && (std::same_as<M, Params> || bind_detail::Bound<M>)) ||
    (PT == ParamType::Records && (std::same_as<M, std::vector<Params>> || bind_detail::BoundList<M>)) ||
    (PT == ParamType::Plugin && std::same_as<M, PluginEntry>) ||
    (PT == ParamType::PluginList && std::same_as<M, std::vector<PluginEntry>>);

namespace bind_detail {

// Checks of what only the declaration knows at run time (bind.cpp); each throws std::logic_error.
void check_size(const ParamSpec& spec, int size);
void check_range(const ParamSpec& spec, double lowest, double highest);
void check_fields(const ParamSpec& spec, const std::vector<ParamSpec>& bound);
void check_unique(const std::vector<ParamSpec>& specs);
[[noreturn]] void missing_context(const std::string& name);

template <class M>
void check_member(const ParamSpec& spec) {
  if constexpr (fixed_size<M>() > 0) check_size(spec, fixed_size<M>());
  if constexpr (Integer<M>)
    check_range(spec, static_cast<double>(std::numeric_limits<M>::lowest()),
                static_cast<double>(std::numeric_limits<M>::max()));
  if constexpr (Bound<M>) check_fields(spec, M::bindings().specs());
  if constexpr (BoundList<M>) check_fields(spec, element_t<M>::bindings().specs());
}

// A fixed-size vector from a validated list of its size.
template <class V>
V fixed(const std::vector<double>& x) {
  V out;
  for (int k = 0; k < V::RowsAtCompileTime; ++k) out(k) = x[static_cast<size_t>(k)];
  return out;
}

// The value v (declared PT) as an M: the stored value itself where it is one
// (no copy), else converted.
template <ParamType PT, class M>
decltype(auto) view(const Value& v) {
  if constexpr (PT == ParamType::Bool) return v.b;
  else if constexpr (PT == ParamType::Int) return static_cast<M>(v.i);
  else if constexpr (PT == ParamType::Double) return (v.d);
  else if constexpr (PT == ParamType::String || PT == ParamType::Choice) return (v.s);
  else if constexpr (PT == ParamType::Vector && FixedVector<M>::value) return fixed<M>(v.vec);
  else if constexpr (PT == ParamType::Vector) return (v.vec);
  else if constexpr (PT == ParamType::Strings) return (v.strings);
  else if constexpr (PT == ParamType::Points && FixedList<M>) {
    M out;
    out.reserve(v.points.size());
    for (const auto& pt : v.points) out.push_back(fixed<element_t<M>>(pt));
    return out;
  } else if constexpr (PT == ParamType::Points) return (v.points);
  else if constexpr (PT == ParamType::Section && Bound<M>) return M::bindings().read(v.records.at(0));
  else if constexpr (PT == ParamType::Section) return (v.records.at(0));
  else if constexpr (PT == ParamType::Records && BoundList<M>) {
    M out;
    out.reserve(v.records.size());
    for (const Params& r : v.records) out.push_back(element_t<M>::bindings().read(r));
    return out;
  } else if constexpr (PT == ParamType::Records) return (v.records);
  else if constexpr (PT == ParamType::Plugin) return (v.plugins.at(0));
  else return (v.plugins);
}

// The parameter types of a callable: a member function's object first.
template <class F>
struct Call;
template <class R, class C, class... A>
struct Call<R (C::*)(A...) const> {
  using args = std::tuple<A...>;
};
template <class R, class C, class... A>
struct Call<R (C::*)(A...)> {
  using args = std::tuple<A...>;
};
template <class F>
struct Signature {  // a lambda or function object (its one operator())
  using args = typename Call<decltype(&F::operator())>::args;
};
template <class R, class... A>
struct Signature<R (*)(A...)> {
  using args = std::tuple<A...>;
};
template <class R, class C, class... A>
struct Signature<R (C::*)(A...)> {
  using args = std::tuple<C&, A...>;
};
template <class R, class C, class... A>
struct Signature<R (C::*)(A...) const> {
  using args = std::tuple<const C&, A...>;
};
template <class F, size_t K>
using arg_t = std::remove_cvref_t<std::tuple_element_t<K, typename Signature<F>::args>>;
template <class F>
constexpr size_t arity = std::tuple_size_v<typename Signature<F>::args>;

template <class T>
using Apply = std::function<void(const Params&, T&, const BuildContext*)>;

// The apply function of a setter f of the declaration `name` (of type PT, or
// untyped when Typed is false).
template <class T, ParamType PT, bool Typed, class F>
Apply<T> setter(std::string name, F f) {
  constexpr size_t n = arity<F>;
  static_assert(n >= 2 && std::same_as<arg_t<F, 0>, T>, "a setter takes the object (T&) first, then the value");
  constexpr bool with_ctx = std::same_as<arg_t<F, n - 1>, BuildContext>;
  constexpr size_t values = n - 1 - (with_ctx ? 1 : 0);
  static_assert(values == 1 || values == 2, "a setter takes one value, or a decoded section or record and its Params");
  return [name = std::move(name), f = std::move(f)](const Params& p, T& obj, const BuildContext* ctx) {
    const Value& v = p.at(name);
    auto call = [&](auto&&... x) {
      if constexpr (with_ctx) {
        if (ctx == nullptr) missing_context(name);
        std::invoke(f, obj, x..., *ctx);
      } else {
        std::invoke(f, obj, x...);
      }
    };
    if constexpr (values == 1) {
      using V = arg_t<F, 1>;
      if constexpr (std::same_as<V, Value>) {
        call(v);
      } else {
        static_assert(Typed, "an untyped ParamSpec binds only a setter taking (T&, const Value&)");
        static_assert(BindableTo<V, PT>, "the setter's value type does not fit the declared ParamType (bind.hpp)");
        call(view<PT, V>(v));
      }
    } else {
      using S = arg_t<F, 1>;
      static_assert(Typed && (PT == ParamType::Section || PT == ParamType::Records) && Bound<S> &&
                        std::same_as<arg_t<F, 2>, Params>,
                    "(T&, const S&, const Params&) is for a Section or Records of a bound struct S");
      if constexpr (PT == ParamType::Section) {
        call(S::bindings().read(v.records.at(0), ctx), v.records.at(0));
      } else {
        for (const Params& r : v.records) call(S::bindings().read(r, ctx), r);
      }
    }
  };
}

}  // namespace bind_detail

// One declaration and where its value goes (a member or a setter), or a bound
// struct's fields (fields_of). An element of ParamBindings<T>.
template <class T>
class Binding {
 public:
  // A member of a type that fits the declaration.
  template <ParamType PT, class M>
    requires BindableTo<M, PT>
  Binding(ParamSpecOf<PT> spec, M T::*member) {
    bind_detail::check_member<M>(spec);
    apply_ = [name = spec.name, member](const Params& p, T& obj, const BuildContext*) {
      if constexpr (bind_detail::Bound<M>) {
        M::bindings().apply(p.at(name).records.at(0), obj.*member);
      } else {
        obj.*member = bind_detail::view<PT, M>(p.at(name));
      }
    };
    specs_.push_back(std::move(spec));
  }
  // A member of a member, e.g. one field of a settings struct.
  template <ParamType PT, class S, class M>
    requires BindableTo<M, PT> && (!bind_detail::Bound<M>)
  Binding(ParamSpecOf<PT> spec, S T::*outer, M S::*inner) {
    bind_detail::check_member<M>(spec);
    apply_ = [name = spec.name, outer, inner](const Params& p, T& obj, const BuildContext*) {
      (obj.*outer).*inner = bind_detail::view<PT, M>(p.at(name));
    };
    specs_.push_back(std::move(spec));
  }
  // A setter (see the header's comment).
  template <ParamType PT, class F>
    requires(!std::is_member_object_pointer_v<F>)
  Binding(ParamSpecOf<PT> spec, F setter) : apply_(bind_detail::setter<T, PT, true>(spec.name, std::move(setter))) {
    specs_.push_back(std::move(spec));
  }
  template <class F>
    requires(!std::is_member_object_pointer_v<F>)
  Binding(ParamSpec spec, F setter)
      : apply_(bind_detail::setter<T, ParamType::Double, false>(spec.name, std::move(setter))) {
    specs_.push_back(std::move(spec));
  }

  // Any declarations and what sets them (what fields_of makes).
  Binding(std::vector<ParamSpec> specs, bind_detail::Apply<T> apply)
      : specs_(std::move(specs)), apply_(std::move(apply)) {}

  const std::vector<ParamSpec>& specs() const { return specs_; }
  void apply(const Params& p, T& obj, const BuildContext* ctx) const { apply_(p, obj, ctx); }

 private:
  std::vector<ParamSpec> specs_;
  bind_detail::Apply<T> apply_;
};

// The fields of a bound struct member declared at this level, not as a section.
template <class T, class S>
Binding<T> fields_of(S T::*member) {
  static_assert(bind_detail::Bound<S>, "fields_of needs a member whose type has its own bindings()");
  return Binding<T>(S::bindings().specs(), [member](const Params& p, T& obj, const BuildContext* ctx) {
    S::bindings().apply(p, obj.*member, ctx);
  });
}

// A plugin's (or a section's, a record's) declarations bound to T.
template <class T>
class ParamBindings {
 public:
  ParamBindings(std::initializer_list<Binding<T>> bindings) : bindings_(bindings) {
    for (const Binding<T>& b : bindings_) specs_.insert(specs_.end(), b.specs().begin(), b.specs().end());
    bind_detail::check_unique(specs_);
  }

  // The declarations, in order: what parameters() returns.
  const std::vector<ParamSpec>& specs() const { return specs_; }

  // Sets every bound member and calls every setter from the validated values,
  // in declaration order. Setters that build nested plugins need the context.
  void apply(const Params& p, T& obj) const { apply(p, obj, nullptr); }
  void apply(const Params& p, T& obj, const BuildContext& ctx) const { apply(p, obj, &ctx); }
  void apply(const Params& p, T& obj, const BuildContext* ctx) const {
    for (const Binding<T>& b : bindings_) b.apply(p, obj, ctx);
  }

  // A T read from p (a section's or a record's Params).
  T read(const Params& p, const BuildContext* ctx = nullptr) const {
    T out{};
    apply(p, out, ctx);
    return out;
  }

 private:
  std::vector<Binding<T>> bindings_;
  std::vector<ParamSpec> specs_;
};

}  // namespace gibbsflock
