// The `python` energy: a term written in Python, for prototyping (docs/python.md,
// "Energy terms in Python"). `{type: python, module: M, class: C, k: 2, ...}`
// builds M.C(k=2, ...) once per controller; the controller then calls its
// unary(p, v, member) with the candidate block as numpy arrays (and, when the
// class has them, heuristic(state) and pairwise(pa, va, pb, vb)). It runs inside
// a Python process only (the gibbsflock module): every call takes the GIL, so
// robots on several threads take turns in it. A Python exception stops the run
// as a fault of the controller, naming the term, the robot and the step.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <stdexcept>

#include "gibbsflock/energy.hpp"

namespace gibbsflock {
namespace {

namespace py = pybind11;

// A read-only (columns, 3) copy of a 3 x n block: Python owns it, so a term may keep it past the
// call (a view into the controller's scratch would then read freed or reused memory).
py::array_t<double> candidates(const Eigen::Ref<const Eigen::Matrix3Xd>& m) {
  const py::ssize_t n = m.cols();
  py::array_t<double> a({n, py::ssize_t{3}});
  auto out = a.mutable_unchecked<2>();
  for (py::ssize_t j = 0; j < n; ++j)
    for (py::ssize_t k = 0; k < 3; ++k) out(j, k) = m(k, j);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

py::array_t<double> vec(const Vec3& v) {
  py::array_t<double> a(py::ssize_t{3});
  for (int k = 0; k < 3; ++k) a.mutable_at(k) = v[k];
  return a;
}

py::dict beta_points(std::span<const BetaPoint> points) {
  py::array_t<double> p({static_cast<py::ssize_t>(points.size()), py::ssize_t{3}});
  py::array_t<double> radius(static_cast<py::ssize_t>(points.size()));
  for (size_t i = 0; i < points.size(); ++i) {
    for (int k = 0; k < 3; ++k) p.mutable_at(static_cast<py::ssize_t>(i), k) = points[i].p[k];
    radius.mutable_at(static_cast<py::ssize_t>(i)) = points[i].radius;
  }
  py::dict d;
  d["p"] = p;
  d["radius"] = radius;
  return d;
}

// "ValueError: the message (my_terms.py:12)": the exception and where it was raised, on one line
// like every other error (pybind11's what() appends the whole traceback).
std::string one_line(const py::error_already_set& e) {
  std::string s = py::str(e.type().attr("__name__"));
  const std::string message = py::str(e.value());
  if (!message.empty()) s += ": " + message;
  py::object tb = e.trace();
  if (!tb || tb.is_none()) return s;  // raised by C code called from C++: no traceback
  while (!tb.attr("tb_next").is_none()) tb = tb.attr("tb_next");
  const std::string file = py::str(tb.attr("tb_frame").attr("f_code").attr("co_filename"));
  const int line = tb.attr("tb_lineno").cast<int>();
  return s + " (" + file.substr(file.find_last_of('/') + 1) + ":" + std::to_string(line) + ")";
}

class PythonEnergy final : public Energy {
 public:
  static std::vector<ParamSpec> parameters() {
    return {ParamSpec::string("module", "", "the Python module defining the term (imported from sys.path)")
                .make_required(),
            ParamSpec::string("class", "", "the term's class, built with the entry's other keys as keyword arguments")
                .make_required(),
            ParamSpec::real(ParamSpec::kAnyKey, 0.0, "", -1e300, 1e300,
                            "any other key: a number, passed to the class as a keyword argument")
                .not_tunable()};
  }

  ~PythonEnergy() override {
    if (!term_) return;
    py::gil_scoped_acquire gil;
    term_ = py::object();
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    (void)ctx;
    name_ = p.get_string("module") + "." + p.get_string("class");
    if (!Py_IsInitialized())
      p.fail("module", "a python energy term runs inside Python only: run the scene with the gibbsflock module");
    py::gil_scoped_acquire gil;
    py::dict kwargs;
    for (const auto& [key, value] : p.items)
      if (key != "module" && key != "class" && key != kEnabled) kwargs[py::str(key)] = value.d;
    try {
      term_ = py::module_::import(p.get_string("module").c_str()).attr(p.get_string("class").c_str())(**kwargs);
    } catch (py::error_already_set& e) {
      p.fail("class", "cannot build " + name_ + ": " + one_line(e));
    }
    if (!py::hasattr(term_, "unary")) p.fail("class", name_ + " has no method unary(p, v, member)");
    heuristic_ = py::hasattr(term_, "heuristic");
    pairwise_ = py::hasattr(term_, "pairwise");
  }

  bool is_pairwise() const override { return pairwise_; }

  void add_heuristic(const HeuristicInput& in, HeuristicSum& sum) const override {
    if (!heuristic_) return;
    py::gil_scoped_acquire gil;
    guarded("heuristic", [&] {
      py::dict state = agent(in.self);
      state["reference_p"] = vec(in.reference.p);
      state["reference_v"] = vec(in.reference.v);
      py::array_t<double> np({static_cast<py::ssize_t>(in.neighbours.size()), py::ssize_t{3}});
      for (size_t i = 0; i < in.neighbours.size(); ++i)
        for (int k = 0; k < 3; ++k) np.mutable_at(static_cast<py::ssize_t>(i), k) = in.neighbours[i].p[k];
      state["neighbours_p"] = np;
      const auto u = checked(term_.attr("heuristic")(state), 1, 3, 1, "heuristic");
      sum.total += Vec3(u.at(0), u.at(1), u.at(2));
    });
  }

  void add_unary(const UnaryInput& in, const Eigen::Ref<const Eigen::Matrix3Xd>& p,
                 const Eigen::Ref<const Eigen::Matrix3Xd>& v, Eigen::Ref<Eigen::VectorXd> out) const override {
    py::gil_scoped_acquire gil;
    guarded("unary", [&] {
      py::dict member = agent(in.member);
      member["reference_p"] = vec(in.reference.p);
      member["reference_v"] = vec(in.reference.v);
      member["horizon"] = in.horizon;
      member["u_g"] = vec(in.u_g);
      member["u_avoid"] = vec(in.u_avoid);
      member["obstacles"] = beta_points(in.obstacles);
      const auto e = checked(term_.attr("unary")(candidates(p), candidates(v), member), 1, p.cols(), 1, "unary");
      for (Eigen::Index m = 0; m < p.cols(); ++m) out(m) += e.at(m);
    });
  }

  void add_pairwise(const Eigen::Ref<const Eigen::Matrix3Xd>& pa, const Eigen::Ref<const Eigen::Matrix3Xd>& va,
                    const Eigen::Ref<const Eigen::Matrix3Xd>& pb, const Eigen::Ref<const Eigen::Matrix3Xd>& vb,
                    Eigen::Ref<Eigen::MatrixXd> out) const override {
    py::gil_scoped_acquire gil;
    guarded("pairwise", [&] {
      const auto e = checked(term_.attr("pairwise")(candidates(pa), candidates(va), candidates(pb), candidates(vb)), 2,
                             pa.cols(), pb.cols(), "pairwise");
      for (Eigen::Index n = 0; n < pb.cols(); ++n)
        for (Eigen::Index m = 0; m < pa.cols(); ++m) out(m, n) += e.at(m, n);
    });
  }

 private:
  using Result = py::array_t<double, py::array::c_style | py::array::forcecast>;

  static py::dict agent(const Agent& a) {
    py::dict d;
    d["p"] = vec(a.state.p);
    d["v"] = vec(a.state.v);
    d["u_prev"] = vec(a.u_prev);
    return d;
  }

  // The method's answer as doubles of the expected shape, every one finite.
  Result checked(const py::object& answer, int ndim, Eigen::Index rows, Eigen::Index cols, const char* method) const {
    const Result r = Result::ensure(answer);
    const bool shape_ok = r && r.ndim() == ndim && r.shape(0) == rows && (ndim == 1 || r.shape(1) == cols);
    if (!shape_ok) {
      const std::string wanted = ndim == 1 ? "an array of " + std::to_string(rows) + " numbers"
                                           : "a (" + std::to_string(rows) + ", " + std::to_string(cols) + ") array";
      const std::string got = std::string(py::str(py::repr(answer))).substr(0, 80);
      throw std::runtime_error(std::string(method) + "() returned " + got + ", not " + wanted);
    }
    const double* d = r.data();
    for (py::ssize_t k = 0; k < r.size(); ++k)
      if (!std::isfinite(d[k])) throw std::runtime_error(std::string(method) + "() returned a non-finite energy");
    return r;
  }

  // A Python exception, or a wrong answer, becomes the term's fault (with the GIL still held).
  template <class F>
  void guarded(const char* method, F&& f) const {
    try {
      f();
    } catch (py::error_already_set& e) {
      throw std::runtime_error("python energy '" + name_ + "' raised in " + method + "(): " + one_line(e));
    } catch (const std::runtime_error& e) {
      throw std::runtime_error("python energy '" + name_ + "': " + e.what());
    }
  }

  std::string name_;
  py::object term_;
  bool heuristic_ = false, pairwise_ = false;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::PythonEnergy, "python",
                  "an energy term written in Python (module, class; any other key is passed to the class)")
