// Scratch objects for controllers, one per call running at once (no
// allocation after the first step). A controller's scratch (workspace,
// private clique cache) is needed only during a call, and calls of one group
// run on at most SceneInfo::threads threads at once. Leasing it from the
// group's pool keeps its memory at threads x one clique rather than robots x
// one clique, so it can be sized at configure time for the largest clique and
// still be small; and a larger clique than that grows one pooled object, not
// every robot's. What a call computes does not depend on which object it gets.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include <Eigen/Core>

#include "gibbsflock/clique_cache.hpp"  // SpinLock, GIBBSFLOCK_SDK_LOCAL

namespace gibbsflock {

// Grows scratch to at least n, doubling: a run's cliques grow a little at a
// time, and each new maximum would otherwise allocate.
template <class T>
void grow(std::vector<T>& v, size_t n) {
  if (v.size() < n) v.resize(std::max(n, 2 * v.size()));
}
inline void grow(Eigen::Matrix3Xd& m, Eigen::Index cols) {
  if (m.cols() < cols) m.resize(3, cols);
}

template <class T>
class GIBBSFLOCK_SDK_LOCAL ScratchPool {
 public:
  struct Lease {
    T* item = nullptr;
    uint64_t serial = 0;  // never the same twice in this pool (e.g. a private cache's snapshot)
    size_t slot = 0;
  };

  // At least `count` objects, each passed to `size` now, and so is every
  // object made later (more calls at once than that). Call before the steps.
  void reserve(int count, std::function<void(T&)> size) {
    std::lock_guard<SpinLock> lock(lock_);
    size_ = std::move(size);
    for (auto& item : items_) size_(*item);
    while (items_.size() < static_cast<size_t>(std::max(count, 1))) add();
  }

  Lease acquire() {
    std::lock_guard<SpinLock> lock(lock_);
    if (free_.empty()) add();
    Lease l;
    l.slot = free_.back();
    free_.pop_back();
    l.item = items_[l.slot].get();
    l.serial = ++serial_;
    return l;
  }

  void release(const Lease& lease) {
    std::lock_guard<SpinLock> lock(lock_);
    free_.push_back(lease.slot);  // capacity is items_.size(): no allocation
  }

  // Returns its lease to the pool however the scope ends.
  class Scoped {
   public:
    explicit Scoped(ScratchPool& pool) : pool_(pool), lease_(pool.acquire()) {}
    ~Scoped() { pool_.release(lease_); }
    Scoped(const Scoped&) = delete;
    Scoped& operator=(const Scoped&) = delete;
    T& operator*() const { return *lease_.item; }
    uint64_t serial() const { return lease_.serial; }

   private:
    ScratchPool& pool_;
    Lease lease_;
  };

 private:
  void add() {  // under the lock
    items_.push_back(std::make_unique<T>());
    if (size_) size_(*items_.back());
    free_.reserve(items_.size());
    free_.push_back(items_.size() - 1);
  }

  SpinLock lock_;
  std::vector<std::unique_ptr<T>> items_;
  std::vector<size_t> free_;
  uint64_t serial_ = 0;
  std::function<void(T&)> size_;
};

}  // namespace gibbsflock
