// The checks behind gibbsflock/bind.hpp that need a declaration's run-time
// values (sizes, integer bounds, section fields, names). A failure is a
// programming error in a plugin's bindings, met the first time it loads.
#include "gibbsflock/bind.hpp"

#include <stdexcept>

namespace gibbsflock::bind_detail {

namespace {
[[noreturn]] void wrong(const ParamSpec& spec, const std::string& why) {
  throw std::logic_error("binding of parameter '" + spec.name + "': " + why);
}
}  // namespace

void check_size(const ParamSpec& spec, int size) {
  if (spec.size != size)
    wrong(spec, "the member holds " + std::to_string(size) + " numbers, the declaration's size is " +
                    std::to_string(spec.size));
}

void check_range(const ParamSpec& spec, double lowest, double highest) {
  if (!(spec.lower >= lowest && spec.upper <= highest)) wrong(spec, "the declared bounds " + spec.bounds_str() +
                                                                      " do not fit the member's integer type");
}

void check_fields(const ParamSpec& spec, const std::vector<ParamSpec>& bound) {
  bool same = spec.fields.size() == bound.size();
  for (size_t k = 0; same && k < bound.size(); ++k) same = spec.fields[k].name == bound[k].name;
  if (!same) wrong(spec, "the declared fields are not the bound struct's (declare them as S::bindings().specs())");
}

void check_unique(const std::vector<ParamSpec>& specs) {
  for (size_t a = 0; a < specs.size(); ++a)
    for (size_t b = a + 1; b < specs.size(); ++b)
      if (specs[a].name == specs[b].name) wrong(specs[b], "the name is declared twice");
}

void missing_context(const std::string& name) {
  throw std::logic_error("binding of parameter '" + name +
                         "': its setter takes the BuildContext; call apply(params, object, ctx)");
}

}  // namespace gibbsflock::bind_detail
