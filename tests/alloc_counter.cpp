#include "alloc_counter.hpp"

#include <cstddef>

namespace {
thread_local bool t_counting = false;
thread_local long t_allocations = 0;
}  // namespace

#if !SAUNTER_TEST_SANITIZED
// Forwards to glibc's allocator, so free/realloc of these blocks stay consistent.
extern "C" void* __libc_malloc(std::size_t n);
extern "C" void* malloc(std::size_t n) noexcept {
  if (t_counting) ++t_allocations;
  return __libc_malloc(n);
}
#endif

namespace saunter::test {

AllocationCounter::AllocationCounter() {
  t_allocations = 0;
  t_counting = true;
}
AllocationCounter::~AllocationCounter() { t_counting = false; }
long AllocationCounter::stop() {
  t_counting = false;
  return t_allocations;
}

}  // namespace saunter::test
