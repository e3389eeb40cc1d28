// Large working buffers of the native parsers (docs/PERFORMANCE.md, "Loading"). A 2M-triangle
// file needs a few hundred MB of fresh memory (the file, the parsed numbers, the join, the
// result); faulting that in 4 KiB pages dominated the load on the virtual machines we measured
// (~4 ms per MB, more than the parsing itself), so buffers of 4 MiB and more ask the kernel for
// transparent huge pages before they are first written. madvise() is only a hint: where
// transparent huge pages are disabled, or none are free, the memory behaves as before. Include
// only from core/mesh as "internal/BigBuffer.h".
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <sys/mman.h>

namespace gf::detail {

/// Buffers smaller than this stay as malloc gives them (a huge page is 2 MiB).
constexpr std::size_t kHugePageMinBytes = std::size_t(4) << 20;

/// Asks for transparent huge pages on the 2 MiB-aligned part of [p, p + bytes), which must not
/// have been written yet to make a difference.
inline void adviseHugePages(const void* p, std::size_t bytes) {
#ifdef MADV_HUGEPAGE
    if (bytes < kHugePageMinBytes)
        return;
    constexpr std::uintptr_t huge = std::uintptr_t(2) << 20;
    const auto begin = (reinterpret_cast<std::uintptr_t>(p) + huge - 1) & ~(huge - 1);
    const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(huge - 1);
    if (end > begin)
        ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
    (void)p;
    (void)bytes;
#endif
}

/// std::allocator with adviseHugePages() on every fresh allocation, for the parsers' growing
/// vectors (each reallocation is fresh memory).
template <class T> struct BigAllocator {
    using value_type = T;
    BigAllocator() = default;
    template <class U> BigAllocator(const BigAllocator<U>&) {}
    T* allocate(std::size_t n) {
        T* p = std::allocator<T>().allocate(n);
        adviseHugePages(p, n * sizeof(T));
        return p;
    }
    void deallocate(T* p, std::size_t n) { std::allocator<T>().deallocate(p, n); }
    template <class U> bool operator==(const BigAllocator<U>&) const { return true; }
};

template <class T> using BigVector = std::vector<T, BigAllocator<T>>;

/// Reserves `n` elements of a vector with the standard allocator (e.g. the result mesh's) and
/// advises huge pages on them before they are written.
template <class V> void reserveBig(V& v, std::size_t n) {
    v.reserve(n);
    adviseHugePages(v.data(), v.capacity() * sizeof(typename V::value_type));
}

} // namespace gf::detail
