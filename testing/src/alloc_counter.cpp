// The allocation counter: this file interposes glibc's malloc family for any
// executable that links it (the kit is a static library, so only executables
// that use the counter get this object).
#include "gibbsflock/testing/alloc_counter.hpp"

#include <atomic>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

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

namespace {
std::atomic<long> g_calls{0};
std::atomic<int> g_scopes{0};
inline void count_one() {
  if (g_scopes.load(std::memory_order_relaxed) > 0) g_calls.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

namespace gibbsflock::testing {

bool allocation_counting() { return GF_COUNT_ALLOCATIONS != 0; }

AllocationScope::AllocationScope() : start_(g_calls.load()) { g_scopes.fetch_add(1); }
AllocationScope::~AllocationScope() { g_scopes.fetch_sub(1); }
long AllocationScope::count() const { return g_calls.load() - start_; }

long allocation_self_check() {
  AllocationScope scope;
  auto* v = new std::vector<double>(1000);
  auto* x = new Eigen::VectorXd(Eigen::VectorXd::Zero(1000));
  volatile double sink = (*v)[3] + (*x)[4];
  (void)sink;
  const long n = scope.count();
  delete v;
  delete x;
  return n;
}

}  // namespace gibbsflock::testing

#if GF_COUNT_ALLOCATIONS
extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* malloc(size_t n) noexcept {
  count_one();
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t n, size_t s) noexcept {
  count_one();
  return __libc_calloc(n, s);
}
extern "C" void* realloc(void* p, size_t n) noexcept {
  count_one();
  return __libc_realloc(p, n);
}
#endif
