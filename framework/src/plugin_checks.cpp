// Samplers and energies called twice per call and compared (plugin_checks.hpp).
#include "gibbsflock/plugin_checks.hpp"

#include <algorithm>
#include <cstring>
#include <mutex>
#include <string>

#include "gibbsflock/energy.hpp"
#include "gibbsflock/sampler.hpp"

namespace gibbsflock {

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

// The first element of two equally shaped blocks whose bits differ, as "(row, column)"; empty if none.
template <class A, class B>
std::string first_difference(const A& a, const B& b) {
  for (Eigen::Index c = 0; c < a.cols(); ++c)
    for (Eigen::Index r = 0; r < a.rows(); ++r)
      if (!same_bits(a(r, c), b(r, c)))
        return std::string("(").append(std::to_string(r)).append(", ").append(std::to_string(c)).append(")");
  return {};
}

// Messages are appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on `"..." + string`.
[[noreturn]] void impure(const char* kind, const Plugin& p, const std::string& call, const std::string& what) {
  std::string msg = kind;
  msg.append(" '").append(p.instance_name()).append("' (type ").append(p.type_name());
  msg.append(") is not a pure function of its inputs: ").append(call);
  msg.append(" called twice with the same inputs gave ").append(what);
  msg.append(
      " (--check-plugins; docs/plugins.md, \"Contracts\": no state that changes between calls, e.g. a "
      "mutable random generator; draw from the scene's seed and the inputs)");
  throw PluginContractFault(msg);
}

void destroy_wrapper(Plugin* p) { delete p; }

class CheckedSampler final : public Sampler {
 public:
  explicit CheckedSampler(Owned<Sampler> inner)
      : inner_(std::move(inner)), first_(3, std::max(1, inner_->capacity())) {}
  void configure(const Params&, const BuildContext&) override {}  // the plugin is configured already
  int capacity() const override { return inner_->capacity(); }
  int sample(const Vec3& u_g, double u_max, Eigen::Ref<Eigen::Matrix3Xd> out) const override {
    std::lock_guard<std::mutex> lock(mu_);
    const int n = inner_->sample(u_g, u_max, out);
    if (n < 0 || n > first_.cols() || n > out.cols()) return n;  // the caller reports a bad count
    first_.leftCols(n) = out.leftCols(n);
    const int again = inner_->sample(u_g, u_max, out);
    if (again != n)
      impure(kKind, *this, "sample()",
             std::to_string(n).append(" and then ").append(std::to_string(again)).append(" candidates"));
    if (const std::string at = first_difference(first_.leftCols(n), out.leftCols(n)); !at.empty())
      impure(kKind, *this, "sample()", std::string("different candidates (first at row, column ") + at + ")");
    return n;
  }

 private:
  Owned<Sampler> inner_;
  mutable std::mutex mu_;
  mutable Eigen::Matrix3Xd first_;
};

class CheckedEnergy final : public Energy {
 public:
  explicit CheckedEnergy(Owned<Energy> inner) : inner_(std::move(inner)) {}
  void configure(const Params&, const BuildContext&) override {}
  bool heuristic_is_gradient() const override { return inner_->heuristic_is_gradient(); }
  bool is_pairwise() const override { return inner_->is_pairwise(); }

  void add_heuristic(const HeuristicInput& in, HeuristicSum& sum) const override {
    const HeuristicSum before = sum;
    inner_->add_heuristic(in, sum);
    const HeuristicSum first = sum;
    sum = before;
    inner_->add_heuristic(in, sum);
    if (!first_difference(first.total, sum.total).empty() || !first_difference(first.avoidance, sum.avoidance).empty())
      impure(kKind, *this, "add_heuristic()", "different sums");
  }
  void add_unary(const UnaryInput& in, const Eigen::Ref<const Eigen::Matrix3Xd>& p,
                 const Eigen::Ref<const Eigen::Matrix3Xd>& v, Eigen::Ref<Eigen::VectorXd> out) const override {
    std::lock_guard<std::mutex> lock(mu_);
    before_ = out;  // resizes only when a larger block comes
    inner_->add_unary(in, p, v, out);
    first_ = out;
    out = before_;
    inner_->add_unary(in, p, v, out);
    if (const std::string at = first_difference(first_, out); !at.empty())
      impure(kKind, *this, "add_unary()", std::string("different values (first at ") + at + ")");
  }
  void add_pairwise(const Eigen::Ref<const Eigen::Matrix3Xd>& pa, const Eigen::Ref<const Eigen::Matrix3Xd>& va,
                    const Eigen::Ref<const Eigen::Matrix3Xd>& pb, const Eigen::Ref<const Eigen::Matrix3Xd>& vb,
                    Eigen::Ref<Eigen::MatrixXd> out) const override {
    std::lock_guard<std::mutex> lock(mu_);
    pair_before_ = out;
    inner_->add_pairwise(pa, va, pb, vb, out);
    pair_first_ = out;
    out = pair_before_;
    inner_->add_pairwise(pa, va, pb, vb, out);
    if (const std::string at = first_difference(pair_first_, out); !at.empty())
      impure(kKind, *this, "add_pairwise()", std::string("different values (first at ") + at + ")");
  }

 private:
  Owned<Energy> inner_;
  mutable std::mutex mu_;
  mutable Eigen::VectorXd before_, first_;
  mutable Eigen::MatrixXd pair_before_, pair_first_;
};

template <class I, class Checked>
Owned<Plugin> wrap(Owned<Plugin> plugin) {
  PluginDeleter inner_deleter = plugin.get_deleter();
  Owned<I> inner(static_cast<I*>(plugin.release()), std::move(inner_deleter));
  const std::string type = inner->type_name(), name = inner->instance_name();
  Plugin* checked = new Checked(std::move(inner));
  checked->set_identity(type, name);
  PluginDeleter d;
  d.destroy = &destroy_wrapper;  // the wrapper is the host's; it owns the plugin and its library
  return Owned<Plugin>(checked, std::move(d));
}

}  // namespace

Owned<Plugin> checked_plugin(const std::string& kind, Owned<Plugin> plugin) {
  if (!plugin) return plugin;
  if (kind == Sampler::kKind) return wrap<Sampler, CheckedSampler>(std::move(plugin));
  if (kind == Energy::kKind) return wrap<Energy, CheckedEnergy>(std::move(plugin));
  return plugin;
}

}  // namespace gibbsflock
