#include "gibbsflock/clique_model.hpp"

#include <algorithm>

#include "gibbsflock/scratch_pool.hpp"  // grow

namespace gibbsflock {

bool CliqueModel::distinct_ids(const Observation& obs) {
  for (size_t a = 0; a < obs.clique.size(); ++a) {
    if (obs.clique[a].id < 0) return false;
    for (size_t b = 0; b < a; ++b)
      if (obs.clique[a].id == obs.clique[b].id) return false;
  }
  return true;
}

void CliqueModel::reserve(size_t members) {
  grow(order_, members);
  grow(count_, members);
  grow(keys_, members);
  grow(blocks_, members);
  grow(states_, members);
  grow(near_, members * members);
}

void CliqueModel::begin(const Observation& obs, CliqueCache& cache, uint64_t snapshot, bool shared,
                        bool whole_clique) {
  obs_ = &obs;
  whole_clique_ = whole_clique;
  cache_ = &cache;
  snapshot_ = snapshot;
  shared_ = shared;
  c_ = static_cast<int>(obs.clique.size());
  evaluations_ = reused_ = 0;
  const int c = c_;
  const double rs = obs.limits.sensing_radius;
  for (int a = 0; a < c; ++a) {
    near_[static_cast<size_t>(a * c + a)] = 0;
    for (int b = a + 1; b < c; ++b) {
      const bool n = (obs.clique[static_cast<size_t>(a)].state.p - obs.clique[static_cast<size_t>(b)].state.p).norm() <= rs;
      near_[static_cast<size_t>(a * c + b)] = near_[static_cast<size_t>(b * c + a)] = n ? 1 : 0;
    }
  }
  for (int a = 0; a < c; ++a) order_[static_cast<size_t>(a)] = a;
  std::sort(order_.begin(), order_.begin() + c, [this](int a, int b) { return before(a, b); });
}

int64_t CliqueModel::count_candidates() {
  int64_t total = 0;
  for (int h = 0; h < c_; ++h) {
    count_[static_cast<size_t>(h)] = blocks_[static_cast<size_t>(h)]->count;
    total += count_[static_cast<size_t>(h)];
  }
  evaluations_ += total;
  return total;
}

int64_t CliqueModel::pair_doubles(int64_t& pairs) const {
  int64_t doubles = 0;
  pairs = 0;
  for (int a = 0; a < c_; ++a)
    for (int b = a + 1; b < c_; ++b)
      if (coupled(a, b)) {
        doubles += static_cast<int64_t>(count_[static_cast<size_t>(a)]) * count_[static_cast<size_t>(b)];
        ++pairs;
      }
  return doubles;
}

}  // namespace gibbsflock
