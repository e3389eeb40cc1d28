// The arithmetic of the vertex joiner's table (core/mesh/MeshNative.cpp, docs/ARCHITECTURE.md
// "Loading"), inline so that the joiner does not pay a library call per coordinate and a 64-bit
// division per vertex, nor a table of buckets to learn their count. All are checked against
// what they replace (std::hash<float> and std::unordered_map of libstdc++, the % operator) in
// tests/core/mesh/test_mesh_loaders.cpp. Include only from
// core/mesh as "internal/JoinHash.h" (tests may include it too).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <unordered_map>

namespace gf::detail {

/// libstdc++'s std::hash<float>: 0 for both zeros, else its _Hash_bytes (a 64-bit Murmur2
/// variant) of the float's 4 bytes with the seed 0xc70f6907. A 4-byte input has no 8-byte
/// blocks, so only the tail step and the final mix remain.
inline std::size_t libstdcxxFloatHash(float x) {
    if (x == 0.0f)
        return 0;
    static_assert(sizeof(std::size_t) == 8, "the 64-bit variant of _Hash_bytes");
    constexpr std::uint64_t mul = (std::uint64_t(0xc6a4a793U) << 32) + 0x5bd1e995U;
    std::uint32_t bits;
    std::memcpy(&bits, &x, 4);
    std::uint64_t h = std::uint64_t(0xc70f6907U) ^ (4 * mul);
    h ^= bits; // the tail bytes, read little-endian
    h *= mul;
    h = (h ^ (h >> 47)) * mul;
    return h ^ (h >> 47);
}

/// libstdcxxFloatHash() when it agrees with this standard library's std::hash<float> on a few
/// values (checked once), else std::hash<float> itself.
inline std::size_t floatHash(float x) {
    static const bool same = [] {
        const float probe[] = {1.0f, -1.0f, 0.5f, 3.14159f, -2.5e-7f, 1e30f, 123456.789f};
        for (float p : probe)
            if (libstdcxxFloatHash(p) != std::hash<float>()(p))
                return false;
        return libstdcxxFloatHash(-0.0f) == std::hash<float>()(-0.0f);
    }();
    return same ? libstdcxxFloatHash(x) : std::hash<float>()(x);
}

/// The bucket count libstdc++'s std::unordered_map has when constructed with and reserved for
/// `n` elements (max_load_factor 1), from its rehash policy without allocating the buckets:
/// the constructor takes _M_next_bkt(n) buckets and reserve(n) rehashes to _M_next_bkt(max(
/// _M_bkt_for_elements(1), _M_bkt_for_elements(n))), which is the final count either way. The
/// table itself would be 8 bytes per bucket of fresh, zeroed memory (51 MB for 6M keys).
/// 0 for another standard library.
inline std::size_t libstdcxxBucketCount(std::size_t n) {
#ifdef __GLIBCXX__
    const std::__detail::_Prime_rehash_policy policy;
    return policy._M_next_bkt(
        std::max(policy._M_bkt_for_elements(1), policy._M_bkt_for_elements(n)));
#else
    (void)n;
    return 0;
#endif
}

/// a % d for a fixed d by multiplication (Lemire, Kaser, Kurz, "Faster remainder by direct
/// computation", Software: Practice and Experience 49(6), 2019): with c = ceil(2^128 / d), the
/// remainder is the high 64 bits of (c * a mod 2^128) * d, exact for every 64-bit a.
class FastMod {
public:
    explicit FastMod(std::uint64_t d) : d_(d), c_(~Wide(0) / d + 1) {}
    std::uint64_t operator()(std::uint64_t a) const {
        const Wide low = c_ * a; // mod 2^128
        const Wide lo = Wide(std::uint64_t(low)) * d_;
        const Wide hi = (low >> 64) * d_;
        return std::uint64_t((hi + (lo >> 64)) >> 64);
    }
    std::uint64_t divisor() const { return d_; }

private:
    __extension__ typedef unsigned __int128 Wide;
    std::uint64_t d_;
    Wide c_;
};

} // namespace gf::detail
