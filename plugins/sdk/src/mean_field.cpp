// Mean-field coordinate ascent on a pairwise discrete MRF (see mean_field.hpp).
#include "gibbsflock/mean_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace gibbsflock {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Grows a vector's size without ever shrinking its capacity.
template <class T>
void grow(std::vector<T>& v, size_t n) {
  if (v.size() < n) v.resize(n);
}

// Capacity for n, at least doubling when it must grow: a run's problems grow
// a little at a time, and each new maximum would otherwise allocate.
template <class T>
void room(std::vector<T>& v, size_t n) {
  if (v.capacity() < n) v.reserve(std::max(n, 2 * v.capacity()));
}

}  // namespace

void MeanField::reset(std::span<const int> label_counts) {
  const size_t c = label_counts.size();
  room(labels_, c);
  room(offset_, c + 1);
  room(pair_of_, c * c);
  room(infeasible_, c);
  room(pairs_, c * (c - 1) / 2);
  labels_.assign(label_counts.begin(), label_counts.end());
  offset_.resize(c + 1);
  size_t total = 0;
  int max_m = 0;
  for (size_t h = 0; h < c; ++h) {
    if (label_counts[h] < 1)
      throw std::invalid_argument("MeanField::reset: member " + std::to_string(h) + " has " +
                                  std::to_string(label_counts[h]) + " labels (need >= 1)");
    offset_[h] = total;
    total += static_cast<size_t>(label_counts[h]);
    max_m = std::max(max_m, label_counts[h]);
  }
  offset_[c] = total;
  room(unary_data_, total);
  room(q_data_, total);
  unary_data_.assign(total, 0.0);
  q_data_.resize(total);
  pairs_.clear();
  pair_data_.clear();
  pair_of_.assign(c * c, -1);
  infeasible_.assign(c, 0);
  room(field_, static_cast<size_t>(max_m));
  room(prod_, static_cast<size_t>(max_m));
  room(qnew_, static_cast<size_t>(max_m));
  grow(field_, static_cast<size_t>(max_m));
  grow(prod_, static_cast<size_t>(max_m));
  grow(qnew_, static_cast<size_t>(max_m));
  set_uniform();
}

void MeanField::reserve(int members, int max_labels) {
  const size_t c = static_cast<size_t>(std::max(members, 0)), m = static_cast<size_t>(std::max(max_labels, 0));
  room(labels_, c);
  room(offset_, c + 1);
  room(pair_of_, c * c);
  room(infeasible_, c);
  room(pairs_, c * (c > 0 ? c - 1 : 0) / 2);
  room(unary_data_, c * m);
  room(q_data_, c * m);
  room(field_, m);
  room(prod_, m);
  room(qnew_, m);
}

Eigen::Map<Eigen::VectorXd> MeanField::unary(int h) {
  return {unary_data_.data() + offset_[static_cast<size_t>(h)], labels(h)};
}
Eigen::Map<const Eigen::VectorXd> MeanField::unary(int h) const {
  return {unary_data_.data() + offset_[static_cast<size_t>(h)], labels(h)};
}
Eigen::Map<Eigen::VectorXd> MeanField::belief(int h) {
  return {q_data_.data() + offset_[static_cast<size_t>(h)], labels(h)};
}
Eigen::Map<const Eigen::VectorXd> MeanField::belief(int h) const {
  return {q_data_.data() + offset_[static_cast<size_t>(h)], labels(h)};
}

int MeanField::pair_index(int h, int j) const {
  const size_t c = labels_.size();
  if (h < 0 || j < 0 || static_cast<size_t>(h) >= c || static_cast<size_t>(j) >= c) return -1;
  return pair_of_[static_cast<size_t>(h) * c + static_cast<size_t>(j)];
}

int MeanField::couple(int a, int b) {
  const int k = add_pair(a, b);
  Pair& p = pairs_[static_cast<size_t>(k)];
  p.offset = pair_data_.size();
  pair_data_.resize(p.offset + static_cast<size_t>(labels(a)) * static_cast<size_t>(labels(b)), 0.0);
  return k;
}

int MeanField::couple_external(int a, int b, const double* psi) {
  if (psi == nullptr) throw std::invalid_argument("MeanField::couple_external: no matrix");
  const int k = add_pair(a, b);
  pairs_[static_cast<size_t>(k)].external = psi;
  return k;
}

int MeanField::add_pair(int a, int b) {
  const int c = members();
  if (a < 0 || b < 0 || a >= c || b >= c || a == b)
    throw std::invalid_argument("MeanField::couple: bad pair (" + std::to_string(a) + ", " +
                                std::to_string(b) + ") for " + std::to_string(c) + " members");
  if (pair_index(a, b) >= 0)
    throw std::invalid_argument("MeanField::couple: pair (" + std::to_string(a) + ", " + std::to_string(b) +
                                ") is already coupled");
  Pair p;
  p.a = a;
  p.b = b;
  const int k = static_cast<int>(pairs_.size());
  pairs_.push_back(p);
  pair_of_[static_cast<size_t>(a) * static_cast<size_t>(c) + static_cast<size_t>(b)] = k;
  pair_of_[static_cast<size_t>(b) * static_cast<size_t>(c) + static_cast<size_t>(a)] = k;
  return k;
}

Eigen::Map<Eigen::MatrixXd> MeanField::pairwise(int pair) {
  const Pair& p = pairs_[static_cast<size_t>(pair)];
  if (p.external != nullptr)
    throw std::logic_error("MeanField::pairwise: pair " + std::to_string(pair) + " uses an external matrix (read-only)");
  return {pair_data_.data() + p.offset, labels(p.a), labels(p.b)};
}
Eigen::Map<const Eigen::MatrixXd> MeanField::pairwise(int pair) const {
  const Pair& p = pairs_[static_cast<size_t>(pair)];
  if (p.external != nullptr) return {p.external, labels(p.a), labels(p.b)};
  return {pair_data_.data() + p.offset, labels(p.a), labels(p.b)};
}

void MeanField::set_uniform() {
  for (int h = 0; h < members(); ++h) belief(h).setConstant(1.0 / labels(h));
  std::fill(infeasible_.begin(), infeasible_.end(), 0);
}

void MeanField::product(const Eigen::Map<const Eigen::MatrixXd>& psi, bool transpose,
                        const Eigen::Map<const Eigen::VectorXd>& x, Eigen::Map<Eigen::VectorXd> out) {
  // The fast path is a dense matrix-vector product; it can only produce NaN
  // from an infinite (or NaN) energy met by a zero probability, or from
  // +inf - inf. Then the product is redone entry by entry with 0 * inf = 0.
  if (transpose)
    out.noalias() = psi.transpose() * x;
  else
    out.noalias() = psi * x;
  if (!out.hasNaN()) return;
  const Eigen::Index rows = out.size();
  const Eigen::Index inner = x.size();
  for (Eigen::Index m = 0; m < rows; ++m) {
    double s = 0.0;
    for (Eigen::Index n = 0; n < inner; ++n) {
      const double w = x[n];
      if (w == 0.0) continue;
      double e = transpose ? psi(n, m) : psi(m, n);
      if (std::isnan(e)) e = kInf;
      s += w * e;
      if (std::isnan(s)) s = kInf;  // +inf + -inf: treat the label as infeasible
    }
    out[m] = s;
  }
}

double MeanField::update(int h) {
  const int m_h = labels(h);
  const int c = members();
  Eigen::Map<Eigen::VectorXd> field(field_.data(), m_h);
  Eigen::Map<Eigen::VectorXd> prod(prod_.data(), m_h);
  field = unary(h);
  for (int j = 0; j < c; ++j) {
    if (j == h) continue;
    const int k = pair_index(h, j);
    if (k < 0) continue;
    const Eigen::Map<const Eigen::MatrixXd> psi = std::as_const(*this).pairwise(k);
    product(psi, pairs_[static_cast<size_t>(k)].a != h, std::as_const(*this).belief(j), prod);
    field += prod;
  }
  // log q = -field, normalised by log-sum-exp.
  double top = -kInf;
  for (int m = 0; m < m_h; ++m) {
    double l = -field[m];
    if (std::isnan(l)) l = -kInf;  // NaN energy (or inf - inf) counts as +inf
    field[m] = l;
    top = std::max(top, l);
  }
  Eigen::Map<Eigen::VectorXd> qnew(qnew_.data(), m_h);
  bool infeasible = false;
  if (top == -kInf) {  // every label has +inf energy
    qnew.setConstant(1.0 / m_h);
    infeasible = true;
  } else if (top == kInf) {  // -inf energies: share the mass among them
    int count = 0;
    for (int m = 0; m < m_h; ++m) count += field[m] == kInf ? 1 : 0;
    for (int m = 0; m < m_h; ++m) qnew[m] = field[m] == kInf ? 1.0 / count : 0.0;
  } else {
    double sum = 0.0;
    for (int m = 0; m < m_h; ++m) {
      const double e = std::exp(field[m] - top);
      qnew[m] = e;
      sum += e;
    }
    qnew /= sum;  // sum >= 1 (the maximum contributes exp(0))
  }
  infeasible_[static_cast<size_t>(h)] = infeasible ? 1 : 0;
  Eigen::Map<Eigen::VectorXd> q = belief(h);
  const double change = (qnew - q).cwiseAbs().maxCoeff();
  q = qnew;
  return change;
}

MeanFieldResult MeanField::solve(const MeanFieldOptions& options) {
  MeanFieldResult r;
  set_uniform();
  const int c = members();
  if (c == 0) {
    r.converged = true;
    return r;
  }
  const int max_sweeps = std::max(1, options.max_iterations);
  for (int s = 0; s < max_sweeps; ++s) {
    double change = 0.0;
    for (int h = 0; h < c; ++h) change = std::max(change, update(h));
    r.sweeps = s + 1;
    r.last_change = change;
    if (change < options.tolerance) {
      r.converged = true;
      break;
    }
  }
  for (int h = 0; h < c; ++h) r.infeasible = r.infeasible || member_infeasible(h);
  return r;
}

double MeanField::free_energy() const {
  // E_q[-psi]: terms of zero probability contribute nothing.
  double expected = 0.0;  // E_q[psi]
  for (int h = 0; h < members(); ++h) {
    const auto q = belief(h);
    const auto phi = unary(h);
    for (int m = 0; m < labels(h); ++m)
      if (q[m] != 0.0) expected += q[m] * (std::isnan(phi[m]) ? kInf : phi[m]);
  }
  for (int k = 0; k < pair_count(); ++k) {
    const Pair& p = pairs_[static_cast<size_t>(k)];
    const auto psi = pairwise(k);
    const auto qa = belief(p.a);
    const auto qb = belief(p.b);
    for (int n = 0; n < labels(p.b); ++n) {
      if (qb[n] == 0.0) continue;
      for (int m = 0; m < labels(p.a); ++m) {
        if (qa[m] == 0.0) continue;
        const double e = psi(m, n);
        expected += qa[m] * qb[n] * (std::isnan(e) ? kInf : e);
      }
    }
  }
  if (std::isnan(expected)) expected = kInf;
  double entropy = 0.0;
  for (int h = 0; h < members(); ++h) {
    const auto q = belief(h);
    for (int m = 0; m < labels(h); ++m)
      if (q[m] > 0.0) entropy -= q[m] * std::log(q[m]);
  }
  return -expected + entropy;
}

int MeanField::argmax(int h) const { return argmax(belief(h)); }

int MeanField::argmax(const Eigen::Ref<const Eigen::VectorXd>& values) {
  int best = 0;
  for (Eigen::Index m = 1; m < values.size(); ++m)
    if (values[m] > values[best]) best = static_cast<int>(m);
  return values.size() > 0 ? best : -1;
}

}  // namespace gibbsflock
