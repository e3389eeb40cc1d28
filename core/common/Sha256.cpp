#include "core/common/Sha256.h"
#include "core/common/Error.h"

#include <array>
#include <cstring>
#include <fstream>
#include <vector>

#if defined(__x86_64__) && defined(__GNUC__)
#include <cpuid.h>
#include <immintrin.h>
#endif

namespace gf {
namespace {

constexpr std::array<std::uint32_t, 64> kRound = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};

inline std::uint32_t rotr(std::uint32_t x, int n) {
    return (x >> n) | (x << (32 - n));
}

// The x86 SHA extensions (Intel, "New Instructions Supporting the Secure Hash Algorithm on
// Intel Architecture Processors", 2013): sha256rnds2 does two rounds on the state held as
// ABEF / CDGH, sha256msg1 / sha256msg2 extend the message schedule (FIPS 180-4, 6.2.2) four
// words at a time. About 5x the portable code below; used when CPUID reports SHA and SSE4.1.
#if defined(__x86_64__) && defined(__GNUC__)
bool cpuHasShaNi() {
    unsigned a = 0, b = 0, c = 0, d = 0;
    if (!__get_cpuid(1, &a, &b, &c, &d) || !(c & bit_SSE4_1) || !(c & bit_SSSE3))
        return false;
    if (!__get_cpuid_count(7, 0, &a, &b, &c, &d))
        return false;
    return (b & (1u << 29)) != 0; // CPUID.(EAX=7,ECX=0):EBX.SHA
}
const bool kShaNi = cpuHasShaNi();

__attribute__((target("sha,sse4.1,ssse3"))) void
compressShaNi(std::uint32_t* h, const unsigned char* data, std::size_t blocks) {
    // Big-endian words of the block into the lanes.
    const __m128i swap = _mm_set_epi64x(0x0c0d0e0f08090a0bLL, 0x0405060700010203LL);
    __m128i t = _mm_loadu_si128(reinterpret_cast<const __m128i*>(h));        // D C B A
    __m128i cdgh = _mm_loadu_si128(reinterpret_cast<const __m128i*>(h + 4)); // H G F E
    t = _mm_shuffle_epi32(t, 0xB1);                                          // C D A B
    cdgh = _mm_shuffle_epi32(cdgh, 0x1B);                                    // E F G H
    __m128i abef = _mm_alignr_epi8(t, cdgh, 8);                              // A B E F
    cdgh = _mm_blend_epi16(cdgh, t, 0xF0);                                   // C D G H
    for (; blocks > 0; --blocks, data += 64) {
        const __m128i abef0 = abef, cdgh0 = cdgh;
        __m128i w[4];
        for (int i = 0; i < 16; ++i) {
            __m128i& m = w[i & 3];
            if (i < 4) {
                m = _mm_shuffle_epi8(
                    _mm_loadu_si128(reinterpret_cast<const __m128i*>(data + 16 * i)), swap);
            } else {
                // W[t..t+3] from W[t-16..t-13] (m), W[t-12..], W[t-8..], W[t-4..].
                const __m128i& m12 = w[(i + 1) & 3];
                const __m128i& m8 = w[(i + 2) & 3];
                const __m128i& m4 = w[(i + 3) & 3];
                m = _mm_add_epi32(_mm_sha256msg1_epu32(m, m12), _mm_alignr_epi8(m4, m8, 4));
                m = _mm_sha256msg2_epu32(m, m4);
            }
            __m128i k = _mm_add_epi32(
                m, _mm_loadu_si128(reinterpret_cast<const __m128i*>(kRound.data() + 4 * i)));
            cdgh = _mm_sha256rnds2_epu32(cdgh, abef, k);
            k = _mm_shuffle_epi32(k, 0x0E);
            abef = _mm_sha256rnds2_epu32(abef, cdgh, k);
        }
        abef = _mm_add_epi32(abef, abef0);
        cdgh = _mm_add_epi32(cdgh, cdgh0);
    }
    t = _mm_shuffle_epi32(abef, 0x1B);     // F E B A
    cdgh = _mm_shuffle_epi32(cdgh, 0xB1);  // D C H G
    abef = _mm_blend_epi16(t, cdgh, 0xF0); // D C B A
    cdgh = _mm_alignr_epi8(cdgh, t, 8);    // H G F E
    _mm_storeu_si128(reinterpret_cast<__m128i*>(h), abef);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(h + 4), cdgh);
}
#else
constexpr bool kShaNi = false;
void compressShaNi(std::uint32_t*, const unsigned char*, std::size_t) {}
#endif

class Sha256 {
public:
    explicit Sha256(bool cpu = kShaNi) : cpu_(cpu) {}
    void update(const unsigned char* data, std::size_t len) {
        total_ += len;
        // Whole blocks straight from the input, with the CPU's SHA instructions when it has them.
        if (used_ == 0 && len >= 64 && cpu_) {
            const std::size_t blocks = len / 64;
            compressShaNi(h_.data(), data, blocks);
            data += blocks * 64;
            len -= blocks * 64;
        }
        while (len > 0) {
            const std::size_t take = std::min(len, std::size_t(64) - used_);
            std::memcpy(block_.data() + used_, data, take);
            used_ += take;
            data += take;
            len -= take;
            if (used_ == 64) {
                compress();
                used_ = 0;
            }
        }
    }
    std::string hex() {
        const std::uint64_t bits = total_ * 8;
        const unsigned char pad = 0x80;
        update(&pad, 1);
        const unsigned char zero = 0;
        while (used_ != 56)
            update(&zero, 1);
        unsigned char len[8];
        for (int i = 0; i < 8; ++i)
            len[i] = static_cast<unsigned char>(bits >> (56 - 8 * i));
        update(len, 8);
        static const char* digits = "0123456789abcdef";
        std::string out;
        for (std::uint32_t w : h_)
            for (int i = 7; i >= 0; --i)
                out += digits[(w >> (4 * i)) & 0xF];
        return out;
    }

private:
    void compress() {
        std::uint32_t w[64];
        for (int i = 0; i < 16; ++i)
            w[i] = std::uint32_t(block_[4 * i]) << 24 | std::uint32_t(block_[4 * i + 1]) << 16 |
                   std::uint32_t(block_[4 * i + 2]) << 8 | std::uint32_t(block_[4 * i + 3]);
        for (int i = 16; i < 64; ++i) {
            const std::uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
            const std::uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
            w[i] = w[i - 16] + s0 + w[i - 7] + s1;
        }
        std::uint32_t a = h_[0], b = h_[1], c = h_[2], d = h_[3], e = h_[4], f = h_[5], g = h_[6],
                      h = h_[7];
        for (int i = 0; i < 64; ++i) {
            const std::uint32_t s1 = rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25);
            const std::uint32_t ch = (e & f) ^ (~e & g);
            const std::uint32_t t1 = h + s1 + ch + kRound[i] + w[i];
            const std::uint32_t s0 = rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22);
            const std::uint32_t maj = (a & b) ^ (a & c) ^ (b & c);
            const std::uint32_t t2 = s0 + maj;
            h = g;
            g = f;
            f = e;
            e = d + t1;
            d = c;
            c = b;
            b = a;
            a = t1 + t2;
        }
        h_[0] += a;
        h_[1] += b;
        h_[2] += c;
        h_[3] += d;
        h_[4] += e;
        h_[5] += f;
        h_[6] += g;
        h_[7] += h;
    }

    std::array<std::uint32_t, 8> h_ = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                       0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
    std::array<unsigned char, 64> block_{};
    std::size_t used_ = 0;
    std::uint64_t total_ = 0;
    bool cpu_ = false;
};

} // namespace

std::string sha256Hex(std::string_view bytes) {
    Sha256 s;
    s.update(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
    return s.hex();
}

std::string sha256File(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw IoError(file.string() + ": cannot be opened for reading");
    Sha256 s;
    std::vector<char> buf(1 << 16);
    while (in) {
        in.read(buf.data(), std::streamsize(buf.size()));
        s.update(reinterpret_cast<const unsigned char*>(buf.data()), std::size_t(in.gcount()));
    }
    return s.hex();
}

namespace detail {

bool sha256UsesCpu() {
    return kShaNi;
}

std::string sha256HexPortable(std::string_view bytes) {
    Sha256 s(false);
    s.update(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
    return s.hex();
}

} // namespace detail

std::uint64_t digestPrefix(const std::string& hex) {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < 16 && i < hex.size(); ++i) {
        const char c = hex[i];
        const int d = c >= 'a' ? c - 'a' + 10 : c - '0';
        v = (v << 4) | std::uint64_t(d & 0xF);
    }
    return v;
}

} // namespace gf
