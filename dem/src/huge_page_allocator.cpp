#include "silo/dem/huge_page_allocator.hpp"

#include <cstdint>
#include <cstdlib>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace silo::dem {

namespace {
std::size_t RoundUp(std::size_t bytes, std::size_t unit) {
  return (bytes + unit - 1) / unit * unit;
}
}  // namespace

#if defined(__linux__)
void* MapHugePageBacked(std::size_t bytes) {
  const std::size_t length = RoundUp(bytes, kSmallPageBytes);
  // One huge page more than needed, then the unaligned head and the tail given back: mmap only
  // promises small-page alignment.
  const std::size_t reserved = length + kHugePageBytes;
  void* raw = mmap(nullptr, reserved, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const auto begin = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = RoundUp(begin, kHugePageBytes);
  if (aligned > begin) munmap(raw, aligned - begin);
  const std::uintptr_t end = begin + reserved;
  if (end > aligned + length)
    munmap(reinterpret_cast<void*>(aligned + length), end - aligned - length);
  // The whole huge pages only: the tail stays on small pages, so no memory is wasted. Advice
  // only: where THP is off ("never") the call fails and the pages stay small.
  const std::size_t huge = length / kHugePageBytes * kHugePageBytes;
  if (huge > 0) madvise(reinterpret_cast<void*>(aligned), huge, MADV_HUGEPAGE);
  return reinterpret_cast<void*>(aligned);
}

void UnmapHugePageBacked(void* p, std::size_t bytes) noexcept {
  munmap(p, RoundUp(bytes, kSmallPageBytes));
}

ZeroPages::ZeroPages(std::size_t count, bool dense) : size_(count), dense_(dense) {
  if (count == 0) return;
  const std::size_t bytes = count * sizeof(double);
  if (dense) {
    data_ = static_cast<double*>(MapHugePageBacked(bytes));  // anonymous memory: zero
    return;
  }
  void* p = mmap(nullptr, RoundUp(bytes, kSmallPageBytes), PROT_READ | PROT_WRITE,
                 MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  madvise(p, RoundUp(bytes, kSmallPageBytes), MADV_NOHUGEPAGE);  // advice only, as above
  data_ = static_cast<double*>(p);
}

void ZeroPages::Release() noexcept {
  if (data_ == nullptr) return;
  const std::size_t bytes = size_ * sizeof(double);
  if (dense_)
    UnmapHugePageBacked(data_, bytes);
  else
    munmap(data_, RoundUp(bytes, kSmallPageBytes));
  data_ = nullptr;
}
#else
ZeroPages::ZeroPages(std::size_t count, bool dense) : size_(count), dense_(dense) {
  if (count == 0) return;
  data_ = static_cast<double*>(std::calloc(count, sizeof(double)));
  if (data_ == nullptr) throw std::bad_alloc();
}

void ZeroPages::Release() noexcept {
  std::free(data_);
  data_ = nullptr;
}

void* MapHugePageBacked(std::size_t bytes) {
  void* p = std::aligned_alloc(kHugePageBytes, RoundUp(bytes, kHugePageBytes));
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

void UnmapHugePageBacked(void* p, std::size_t) noexcept { std::free(p); }
#endif

ZeroPages& ZeroPages::operator=(ZeroPages&& other) noexcept {
  if (this != &other) {
    Release();
    data_ = other.data_;
    size_ = other.size_;
    dense_ = other.dense_;
    other.data_ = nullptr;
    other.size_ = 0;
  }
  return *this;
}

}  // namespace silo::dem
