// A fixed pool of worker threads for "every robot, in parallel" loops.
// Workers sleep on a condition variable between steps (no spinning, unlike an
// OpenMP runtime on a busy machine), a dispatch allocates nothing, and work is
// handed out one index at a time. Callers write results per index, so the
// outcome does not depend on which thread ran which index.
#pragma once
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace gibbsflock {

class WorkerPool {
 public:
  explicit WorkerPool(int threads);  // threads <= 1: everything runs on the caller
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  // Calls f(i) for every i in [0, n); returns when all are done.
  template <class F>
  void for_each(int n, F& f) {
    if (workers_.empty() || n <= 1) {
      for (int i = 0; i < n; ++i) f(i);
      return;
    }
    run(n, [](void* ctx, int i) { (*static_cast<F*>(ctx))(i); }, &f);
  }

 private:
  using Task = void (*)(void*, int);
  void run(int n, Task task, void* ctx);
  void work();
  void drain();

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable start_, done_;
  uint64_t generation_ = 0;
  int busy_ = 0;
  bool stop_ = false;
  Task task_ = nullptr;
  void* ctx_ = nullptr;
  int n_ = 0;
  std::atomic<int> next_{0};
};

// "Every robot" loops of the simulation: small flocks run on the caller,
// where a dispatch would cost more than their work.
class RobotLoop {
 public:
  static constexpr int kParallelMinRobots = 16;
  explicit RobotLoop(int threads) : threads_(threads < 1 ? 1 : threads) {
    if (threads_ > 1) pool_ = std::make_unique<WorkerPool>(threads_);
  }
  int threads() const { return threads_; }
  template <class F>
  void operator()(int n, F& f) {
    if (pool_ && n >= kParallelMinRobots) pool_->for_each(n, f);
    else
      for (int i = 0; i < n; ++i) f(i);
  }

 private:
  int threads_ = 1;
  std::unique_ptr<WorkerPool> pool_;
};

}  // namespace gibbsflock
