#pragma once
// Counts the heap allocations the current thread makes (the hot paths must make none). malloc
// itself is interposed, which sees operator new (libstdc++'s calls malloc) and Eigen alike. Under
// a sanitizer, whose runtime owns malloc, nothing is interposed and the checks are skipped.

namespace saunter::test {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SAUNTER_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define SAUNTER_TEST_SANITIZED 1
#endif
#endif
#ifndef SAUNTER_TEST_SANITIZED
#define SAUNTER_TEST_SANITIZED 0
#endif

inline constexpr bool kAllocationsCountable = !SAUNTER_TEST_SANITIZED;

/// Counts this thread's allocations from construction to stop() (or destruction). Counters do not nest.
class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  /// Stops counting; returns the allocations counted.
  long stop();
};

}  // namespace saunter::test
