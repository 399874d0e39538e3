// Mean-field inference on a pairwise discrete Markov random field.
//
// Generic: it knows nothing of robots. Members h = 0..C-1 have M_h labels, a
// unary energy vector phi_h (length M_h) and, for coupled pairs only, a
// pairwise energy matrix Psi_hj (M_h x M_j, stored once per unordered pair;
// the other direction uses its transpose). The joint energy is
//   psi(x) = sum_h phi_h(x_h) + sum_{pairs {h,j}} Psi_hj(x_h, x_j),
// and q(x) = prod_h q_h(x_h) is fitted by sequential coordinate ascent
// (Algorithm 1 of the paper, Theorem 1):
//   log q_h = -(phi_h + sum_j Psi_hj q_j) + const,
// normalised with log-sum-exp. Each member update maximises the mean-field
// free energy F(q) = E_q[-psi] + H(q) over q_h with the others fixed, so F
// never decreases from one member update to the next.
//
// Energies may be +inf (or huge, e.g. 1e300): a label of probability zero never
// turns 0 * inf into NaN, and a member whose every label has +inf energy gets a
// uniform q and is flagged infeasible. NaN energies are treated as +inf.
//
// The object is its own workspace: reset() with label counts no larger than
// before (and no more pairs, no larger matrices) does not allocate.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

namespace gibbsflock {

struct MeanFieldOptions {
  double tolerance = 1e-6;  // stop when max |q - q_old| over a full sweep is below this
  int max_iterations = 50;  // most sweeps
};

struct MeanFieldResult {
  int sweeps = 0;            // full sweeps done (each updates every member once)
  bool converged = false;    // the last sweep changed no q by tolerance or more
  bool infeasible = false;   // some member's last update had +inf energy on every label
  double last_change = 0.0;  // max |q - q_old| of the last sweep
};

class MeanField {
 public:
  // Starts a new problem: C = label_counts.size() members, each with
  // label_counts[h] >= 1 labels. Unary energies are zeroed, pairs removed and
  // q set uniform. Throws std::invalid_argument for a count < 1.
  void reset(std::span<const int> label_counts);
  // Makes room for problems of up to `members` members with `max_labels`
  // labels each, so that reset() of any of them does not allocate.
  void reserve(int members, int max_labels);

  int members() const { return static_cast<int>(labels_.size()); }
  int labels(int h) const { return labels_[static_cast<size_t>(h)]; }
  int pair_count() const { return static_cast<int>(pairs_.size()); }

  // Unary energies of member h (length M_h), zero after reset().
  Eigen::Map<Eigen::VectorXd> unary(int h);
  Eigen::Map<const Eigen::VectorXd> unary(int h) const;

  // Couples members a != b and returns the pair's index. Its matrix, oriented
  // M_a x M_b (Psi[m, n] = energy of a at label m with b at label n), starts at
  // zero. Coupling the same unordered pair twice throws std::invalid_argument.
  // A matrix map obtained earlier may be invalidated by a later couple().
  int couple(int a, int b);
  // Couples a and b with a matrix kept elsewhere (M_a x M_b, column-major),
  // which must stay unchanged until the problem is reset; it is never copied.
  // pairwise(pair) of such a pair is read-only (the writable one throws).
  int couple_external(int a, int b, const double* psi);
  Eigen::Map<Eigen::MatrixXd> pairwise(int pair);
  Eigen::Map<const Eigen::MatrixXd> pairwise(int pair) const;
  int pair_first(int pair) const { return pairs_[static_cast<size_t>(pair)].a; }
  int pair_second(int pair) const { return pairs_[static_cast<size_t>(pair)].b; }
  // Index of the pair coupling h and j, or -1.
  int pair_index(int h, int j) const;

  // The current marginal q_h (writable, e.g. for a warm start or a test).
  Eigen::Map<Eigen::VectorXd> belief(int h);
  Eigen::Map<const Eigen::VectorXd> belief(int h) const;

  // q_h <- uniform for every member; clears the infeasible flags.
  void set_uniform();
  // One coordinate-ascent update of member h with the others fixed; returns
  // max_m |q_h(m) - q_h_old(m)|.
  double update(int h);
  // Whether member h's last update had +inf energy on every label.
  bool member_infeasible(int h) const { return infeasible_[static_cast<size_t>(h)] != 0; }

  // Algorithm 1: q uniform, then sweeps over h = 0..C-1 in order until a sweep
  // changes no q by `tolerance` or more, or `max_iterations` sweeps.
  MeanFieldResult solve(const MeanFieldOptions& options = {});

  // F(q) = E_q[-psi] + H(q) for the current q (0 * inf counted as 0; -inf
  // when q puts mass on an infinite energy). At most log Z.
  double free_energy() const;

  // Label of the largest q_h; ties go to the lowest index.
  int argmax(int h) const;
  static int argmax(const Eigen::Ref<const Eigen::VectorXd>& values);

 private:
  struct Pair {
    int a = 0, b = 0;
    size_t offset = 0;  // into pair_data_, column-major M_a x M_b
    const double* external = nullptr;  // or the caller's matrix
  };
  int add_pair(int a, int b);
  // out = Psi * x (transpose=false) or Psi^T * x, with 0 * inf = 0 and NaN -> +inf.
  static void product(const Eigen::Map<const Eigen::MatrixXd>& psi, bool transpose,
                      const Eigen::Map<const Eigen::VectorXd>& x, Eigen::Map<Eigen::VectorXd> out);

  std::vector<int> labels_;
  std::vector<size_t> offset_;  // member offsets into unary_data_ / q_data_
  std::vector<double> unary_data_;
  std::vector<double> q_data_;
  std::vector<Pair> pairs_;
  std::vector<double> pair_data_;
  std::vector<int> pair_of_;  // C x C, pair index or -1
  std::vector<char> infeasible_;
  std::vector<double> field_, prod_, qnew_;  // scratch, max M_h long
};

}  // namespace gibbsflock
