// Storage for the DEM's large arrays on transparent huge pages (Linux THP; the kernel's
// "transparent_hugepage/enabled" is often "madvise", as here, so a mapping must ask for them with
// madvise(MADV_HUGEPAGE)). A run of 200,000 particles streams about 80 MB per step through some 30
// arrays; on 4 KiB pages that is ~20,000 pages, beyond the second-level TLB, and the hardware
// prefetchers stop at every 4 KiB boundary. With the large arrays on 2 MiB pages the 200,000
// bench hopper ran 1.033x, and the packing 1.077x with the strip order (the strips alone 1.029x;
// scripts/bench_compare, docs/dem.md, fourteenth pass); at 20,000 particles, where only the
// history reaches the threshold, nothing changed (0.997). Results are bitwise the same: only where
// the bytes lie changes.
//
// An array of at least kHugePageThreshold (2 MiB) bytes gets a mapping of its own, 2 MiB aligned
// (a malloc'd block is not), whose whole huge pages are advised; the tail beyond the last whole
// huge page stays on small pages, so no memory is wasted (the 200,000 packing: 93.6 MB resident,
// 38.9 MB of it on huge pages, against 92.1 MB before). Smaller arrays come from the usual
// allocator. Where THP is off ("never"), or not on Linux, the mapping simply stays on small pages.
#pragma once

#include <cstddef>
#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace silo::dem {

/// Size of a transparent huge page on x86-64 (and arm64 with 4 KiB base pages) [bytes].
inline constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
/// Size of a small (base) page [bytes], the unit in which sparse ZeroPages become resident.
inline constexpr std::size_t kSmallPageBytes = 4096;
/// Arrays from this size [bytes] on get a mapping of their own that asks for huge pages.
inline constexpr std::size_t kHugePageThreshold = kHugePageBytes;

/// A mapping of `bytes` (>= 1), kHugePageBytes aligned, whose whole huge pages ask the kernel for
/// THP. Throws std::bad_alloc when the system has no memory left.
void* MapHugePageBacked(std::size_t bytes);
/// Releases a mapping of MapHugePageBacked(bytes).
void UnmapHugePageBacked(void* p, std::size_t bytes) noexcept;

template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() noexcept = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    if (n * sizeof(T) < kHugePageThreshold) return std::allocator<T>{}.allocate(n);
    return static_cast<T*>(MapHugePageBacked(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < kHugePageThreshold)
      std::allocator<T>{}.deallocate(p, n);
    else
      UnmapHugePageBacked(p, n * sizeof(T));
  }
  friend bool operator==(const HugePageAllocator&, const HugePageAllocator&) noexcept {
    return true;
  }
};

/// A per-particle or per-contact array of the DEM (on huge pages where it is large).
template <class T>
using Column = std::vector<T, HugePageAllocator<T>>;

/// `count` doubles of +0.0 on fresh pages of their own, which become resident only where they are
/// written: a force buffer whose window spans more particles than its chunk touches (particles in
/// strips, neighbor_list.hpp) then holds memory only for the blocks it uses. `dense`: written all
/// over, so its whole huge pages are advised (MapHugePageBacked); otherwise huge pages are
/// refused for it (MADV_NOHUGEPAGE), since one written byte would make 2 MiB resident.
class ZeroPages {
 public:
  ZeroPages() = default;
  ZeroPages(std::size_t count, bool dense);
  ZeroPages(ZeroPages&& other) noexcept { *this = std::move(other); }
  ZeroPages& operator=(ZeroPages&& other) noexcept;
  ZeroPages(const ZeroPages&) = delete;
  ZeroPages& operator=(const ZeroPages&) = delete;
  ~ZeroPages() { Release(); }

  double* data() { return data_; }
  const double* data() const { return data_; }
  std::size_t size() const { return size_; }
  bool dense() const { return dense_; }

 private:
  void Release() noexcept;
  double* data_ = nullptr;
  std::size_t size_ = 0;
  bool dense_ = true;
};

}  // namespace silo::dem
