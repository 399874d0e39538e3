// Allocation counter: counts calls to glibc's malloc family (operator new and
// Eigen both end in malloc) in the whole process, plugins included, while an
// AllocationScope is alive. Linking anything from this header into an
// executable interposes malloc, calloc and realloc for it (testing/src/alloc_counter.cpp).
// Off under AddressSanitizer and ThreadSanitizer, which own malloc: then
// allocation_counting() is false and tests should skip.
#pragma once

namespace gibbsflock::testing {

// True when allocations are counted (false under ASan / TSan).
bool allocation_counting();

// Counts the allocations made while it lives (scopes may not overlap across threads).
class AllocationScope {
 public:
  AllocationScope();
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;
  long count() const;  // allocations so far in this scope

 private:
  long start_;
};

// Allocates a std::vector and an Eigen vector inside a scope and returns the
// count: 4 when the counter sees operator new and Eigen's heap.
long allocation_self_check();

}  // namespace gibbsflock::testing
