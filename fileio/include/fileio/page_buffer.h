// Large zero-filled buffers straight from the kernel, on transparent huge pages where it
// offers them. On the machines measured here a first write to a fresh 4 KiB page costs
// about 12 us (a 16 MiB image: 49 ms of page faults before a pixel is rendered), to a
// 2 MiB page about 0.2 ms (the same image: 1.5 ms). The kernel's `madvise` mode of
// transparent huge pages only gives them to memory that asks; elsewhere this is plain
// anonymous memory.
#pragma once
#include <cstddef>
#include <memory>

namespace fileio {

// Zero-filled, 2 MiB aligned; throws std::bad_alloc. Free with freePages(p, bytes).
void* allocatePages(size_t bytes);
void freePages(void* p, size_t bytes);

// For std::vector: blocks of at least kMinBytes from allocatePages, smaller ones from
// std::allocator. Stateless (every instance equal).
template <class T>
struct PageAllocator {
  using value_type = T;
  static constexpr size_t kMinBytes = size_t(2) << 20;
  PageAllocator() = default;
  template <class U>
  PageAllocator(const PageAllocator<U>&) {}
  T* allocate(size_t n) {
    if (n * sizeof(T) >= kMinBytes) return static_cast<T*>(allocatePages(n * sizeof(T)));
    return std::allocator<T>().allocate(n);
  }
  void deallocate(T* p, size_t n) {
    if (n * sizeof(T) >= kMinBytes) freePages(p, n * sizeof(T));
    else std::allocator<T>().deallocate(p, n);
  }
  template <class U>
  bool operator==(const PageAllocator<U>&) const { return true; }
  template <class U>
  bool operator!=(const PageAllocator<U>&) const { return false; }
};

}  // namespace fileio
