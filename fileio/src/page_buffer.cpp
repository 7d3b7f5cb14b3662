// Page-aligned kernel memory advised as transparent huge pages (page_buffer.h).
#include "fileio/page_buffer.h"

#include <sys/mman.h>

#include <cstdint>
#include <new>

namespace fileio {

namespace {
constexpr size_t kHuge = size_t(2) << 20;
size_t rounded(size_t bytes) { return (bytes + kHuge - 1) & ~(kHuge - 1); }
}  // namespace

void* allocatePages(size_t bytes) {
  const size_t len = rounded(bytes ? bytes : 1);
  // Over-allocate by one huge page and trim to a 2 MiB aligned range.
  void* raw = mmap(nullptr, len + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const uintptr_t r = reinterpret_cast<uintptr_t>(raw);
  const uintptr_t a = (r + kHuge - 1) & ~uintptr_t(kHuge - 1);
  if (a > r) munmap(raw, a - r);
  if (r + kHuge > a) munmap(reinterpret_cast<void*>(a + len), r + kHuge - a);
  madvise(reinterpret_cast<void*>(a), len, MADV_HUGEPAGE);  // a hint: may be refused
  return reinterpret_cast<void*>(a);
}

void freePages(void* p, size_t bytes) {
  if (p) munmap(p, rounded(bytes ? bytes : 1));
}

}  // namespace fileio
