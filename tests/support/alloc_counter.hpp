// Allocation counter for tests: include in exactly one file of a test
// executable. It interposes glibc's malloc family for the executable and every
// library it loads (operator new and Eigen both end in malloc).
#pragma once
#include <atomic>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

// ---- allocation counter: interposes glibc's malloc family for this test
// executable and every library it loads (operator new and Eigen both end in
// malloc), counting calls while `counting` is set. Off under Address- and
// ThreadSanitizer, which own malloc themselves; the allocation tests are then skipped.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define GF_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define GF_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef GF_COUNT_ALLOCATIONS
#define GF_COUNT_ALLOCATIONS 1
#endif
namespace alloc_probe {
constexpr bool kEnabled = GF_COUNT_ALLOCATIONS != 0;
std::atomic<long> calls{0};
std::atomic<bool> counting{false};
struct Scope {
  long start;
  Scope() : start(calls.load()) { counting = true; }
  ~Scope() { counting = false; }
  long count() const { return calls.load() - start; }
};
// The counter must see operator new and Eigen's heap (4 allocations here).
inline long self_check() {
  Scope scope;
  auto* v = new std::vector<double>(1000);
  auto* x = new Eigen::VectorXd(Eigen::VectorXd::Zero(1000));
  volatile double sink = (*v)[3] + (*x)[4];
  (void)sink;
  const long n = scope.count();
  delete v;
  delete x;
  return n;
}
}  // namespace alloc_probe
#if GF_COUNT_ALLOCATIONS
extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* malloc(size_t n) noexcept {
  if (alloc_probe::counting.load(std::memory_order_relaxed)) alloc_probe::calls.fetch_add(1);
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t n, size_t s) noexcept {
  if (alloc_probe::counting.load(std::memory_order_relaxed)) alloc_probe::calls.fetch_add(1);
  return __libc_calloc(n, s);
}
extern "C" void* realloc(void* p, size_t n) noexcept {
  if (alloc_probe::counting.load(std::memory_order_relaxed)) alloc_probe::calls.fetch_add(1);
  return __libc_realloc(p, n);
}
#endif
