#pragma once
// Allocator for the engine's hot arrays (particles, events, event queue, cells). The event loop
// touches them at random places, so at N ~ 1e5-1e6 a large share of the time is address
// translation: with 4 KiB pages the arrays span 10^4-10^5 pages, far more than the TLB holds.
// Arrays of 2 MiB and more are therefore 2 MiB-aligned and marked for transparent huge pages
// (MADV_HUGEPAGE; a no-op where THP is disabled), unless the engine allocating them asked for no
// huge pages (SystemParams::huge_pages, or GW_NO_THP=1 in the environment; HugePageScope).
// Smaller arrays are cache-line aligned, so that no element of a 64-byte record (the particle
// line) straddles two lines.
#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

namespace gw::particles::detail {

inline constexpr std::size_t kCacheLine = 64;
inline constexpr std::size_t kHugePage = std::size_t{2} << 20;

// Whether arrays allocated on this thread get the huge-page advice. The engine sets it from its
// parameters while it allocates (HugePageScope). A flag in the allocator itself would make every
// hot vector 8 bytes larger and shift the engine's fields: that cost the 3D bed 5 % (in-process
// A/B), for a choice made once per engine.
inline thread_local bool huge_page_advice = true;

class HugePageScope {
 public:
  explicit HugePageScope(bool advise) : saved_(huge_page_advice) { huge_page_advice = advise; }
  ~HugePageScope() { huge_page_advice = saved_; }
  HugePageScope(const HugePageScope&) = delete;
  HugePageScope& operator=(const HugePageScope&) = delete;

 private:
  bool saved_;
};

/// The engine's choice: SystemParams::huge_pages unless GW_NO_THP is set.
inline bool huge_pages_wanted(bool requested) { return requested && !std::getenv("GW_NO_THP"); }

template <class T>
struct HotAllocator {
  using value_type = T;
  HotAllocator() noexcept = default;
  template <class U>
  HotAllocator(const HotAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    const std::size_t align = bytes >= kHugePage ? kHugePage : kCacheLine;
    const std::size_t size = (bytes + align - 1) / align * align;  // aligned_alloc wants a multiple
    void* p = std::aligned_alloc(align, size == 0 ? align : size);
    if (p == nullptr) throw std::bad_alloc();
    if (align == kHugePage && huge_page_advice) madvise(p, size, MADV_HUGEPAGE);
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t) noexcept { std::free(p); }

  template <class U>
  bool operator==(const HotAllocator<U>&) const noexcept {
    return true;
  }
};

template <class T>
using HotVector = std::vector<T, HotAllocator<T>>;

}  // namespace gw::particles::detail
