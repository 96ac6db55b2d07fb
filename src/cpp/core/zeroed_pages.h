// Large zero-filled scratch arrays that cost only the pages a computation touches, and large
// vectors on transparent huge pages.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace geodesia {

// n zeroed objects of a trivially copyable T, released on destruction. On Linux the memory is
// an anonymous mapping marked for transparent huge pages: untouched pages stay unallocated, and
// the first touch of each 2 MiB costs one fault (with 4 KiB pages, a read then a write of a fresh
// page costs two faults and a TLB flush on every core running the process).
template <class T>
class ZeroedArray {
 public:
  ZeroedArray() = default;
  explicit ZeroedArray(std::size_t n) : bytes_(std::max<std::size_t>(n, 1) * sizeof(T)) {
#if defined(__linux__)
    void* p = mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    madvise(p, bytes_, MADV_HUGEPAGE);  // advice only: fine if refused
#else
    void* p = std::calloc(bytes_, 1);
    if (p == nullptr) throw std::bad_alloc();
#endif
    data_.reset(static_cast<T*>(p));
    data_.get_deleter().bytes = bytes_;
    size_ = n;
  }
  T& operator[](std::size_t i) { return data_.get()[i]; }
  const T& operator[](std::size_t i) const { return data_.get()[i]; }
  std::size_t size() const { return size_; }

 private:
  struct Release {
    std::size_t bytes = 0;
    void operator()(T* p) const {
#if defined(__linux__)
      munmap(p, bytes);
#else
      std::free(p);
#endif
    }
  };
  std::size_t bytes_ = 0, size_ = 0;
  std::unique_ptr<T, Release> data_;
};

// Sets v to n copies of x, its buffer advised for transparent huge pages before the first touch:
// a per-node array filled once and then read at the front's scattered places costs a page fault
// per 2 MiB instead of per 4 KiB, and far fewer TLB misses (grid marching: 10-25 %).
template <class T>
void assign_on_huge_pages(std::vector<T>& v, std::size_t n, const T& x) {
  std::vector<T>().swap(v);
  v.reserve(n);
#if defined(__linux__)
  constexpr std::uintptr_t kHuge = std::uintptr_t(1) << 21;
  const std::uintptr_t begin = reinterpret_cast<std::uintptr_t>(v.data());
  const std::uintptr_t lo = (begin + kHuge - 1) & ~(kHuge - 1), hi = (begin + n * sizeof(T)) & ~(kHuge - 1);
  if (lo < hi) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);  // advice only
#endif
  v.assign(n, x);
}

}  // namespace geodesia
