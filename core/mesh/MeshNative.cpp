// Native OBJ, STL, PLY and OFF parsers (docs/ARCHITECTURE.md, "Loading"). They exist for two
// reasons: speed (assimp needs 55 ms for a 15k-triangle OBJ, 6.7 s for a 2M-triangle one) and
// safety (they run in the calling process, so they must be safe on any input: no recursion,
// every allocation bounded by the file size, every index checked, every loop advancing).
//
// They reproduce assimp 5.2's result with aiProcess_Triangulate | JoinIdenticalVertices |
// SortByPType exactly, because the exported datasets must stay byte-identical to those of the
// assimp loader (the weld counts of the prepare stage depend on the raw vertex list):
// - numbers are converted with the same arithmetic as assimp's fast_atoreal_move (not correctly
//   rounded: integer part, up to 15 fraction digits scaled by a table of doubles, powf for the
//   exponent);
// - OBJ and STL meshes are "verbose" in assimp (one vertex per face corner, with the corner's
//   normal and texture coordinate), PLY and OFF meshes are indexed;
// - quads are split as assimp's TriangulateProcess splits them (fan from the concave corner) and
//   the triangles of meshes with quads are rotated by its n-gon encoding;
// - JoinIdenticalVertices is emulated step by step: assimp keeps an std::unordered_map keyed by
//   the position's hash whose equality is "position, normal and texture coordinate within 1e-5";
//   with that non-transitive equality the result depends on which vertices share a bucket, so
//   the emulation uses the same hash, the same bucket count and the same bucket order (newest
//   first) as libstdc++'s table.
// Anything outside that common subset (n-gons, lines and points, vertex colours, several objects
// or materials, unusual headers, indices out of range...) is declined and goes to assimp in the
// isolated loader process instead; files that are plainly broken (a PLY header without
// end_header, data cut short) get a MeshError here.
#include "core/common/Error.h"
#include "internal/BigBuffer.h"
#include "internal/JoinHash.h"
#include "internal/MeshLoad.h"

#include <assimp/defs.h>
#include <assimp/vector3.h>
#include <assimp/vector3.inl>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace gf::detail {
namespace {

/// Thrown inside the parsers when the file uses something left to assimp.
struct Decline {
    std::string why;
};

[[noreturn]] void decline(const std::string& why) {
    std::string clean = why;
    for (char& c : clean)
        if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126)
            c = '?';
    throw Decline{clean};
}

constexpr std::size_t kCancelEvery = 1 << 16;

// ---- numbers ---------------------------------------------------------------------------------

/// 10^-k as assimp's fast_atof_table holds them (double literals, so not exact powers).
constexpr double kFracScale[16] = {0.0,  0.1,  0.01,  0.001, 1e-4,  1e-5,  1e-6,  1e-7,
                                   1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13, 1e-14, 1e-15};

bool isDigit(char c) {
    return c >= '0' && c <= '9';
}
bool isBlank(char c) {
    return c == ' ' || c == '\t';
}
bool isSpace(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

bool matchNoCase(const char* c, const char* word) {
    for (; *word != '\0'; ++c, ++word)
        if ((*c | 0x20) != *word)
            return false;
    return true;
}

/// std::pow(Real(10), exponent) with the exponent as assimp computes it (the digits converted
/// to Real, then negated), from a table of the same calls for the common exponents.
template <class Real> Real powerOfTen(std::uint64_t e, bool negative) {
    constexpr std::uint64_t kTable = 64;
    static const auto table = [] {
        std::array<std::array<Real, kTable>, 2> t{};
        for (std::uint64_t k = 0; k < kTable; ++k) {
            t[0][k] = std::pow(static_cast<Real>(10.0), static_cast<Real>(k));
            t[1][k] = std::pow(static_cast<Real>(10.0), -static_cast<Real>(k));
        }
        return t;
    }();
    if (e < kTable)
        return table[negative ? 1 : 0][e];
    Real exp = static_cast<Real>(e);
    if (negative)
        exp = -exp;
    return std::pow(static_cast<Real>(10.0), exp);
}

/// Parses a real number the way assimp's fast_atoreal_move<Real> does (with its comma-as-point
/// rule), at c; returns false (and leaves c) when assimp would throw or we would not match it.
/// The character after the number must be a space or the end (trailing junk is declined).
template <class Real> bool parseReal(const char*& c, Real& out) {
    const char* p = c;
    const bool neg = *p == '-';
    if (neg || *p == '+')
        ++p;
    if ((*p == 'n' || *p == 'N') && matchNoCase(p, "nan")) {
        out = std::numeric_limits<Real>::quiet_NaN();
        p += 3;
    } else if ((*p == 'i' || *p == 'I') && matchNoCase(p, "inf")) {
        out = neg ? -std::numeric_limits<Real>::infinity() : std::numeric_limits<Real>::infinity();
        p += 3;
        if (matchNoCase(p, "inity"))
            p += 5;
    } else {
        const bool point = *p == '.' || *p == ',';
        if (!isDigit(*p) && !(point && isDigit(p[1])))
            return false;
        Real f = 0;
        if (!point) {
            std::uint64_t v = 0;
            int digits = 0;
            while (isDigit(*p)) {
                if (++digits > 19)
                    return false; // assimp's overflow path returns 0 without advancing
                v = v * 10 + std::uint64_t(*p - '0');
                ++p;
            }
            f = static_cast<Real>(v);
        }
        if ((*p == '.' || *p == ',') && isDigit(p[1])) {
            ++p;
            std::uint64_t v = 0;
            unsigned used = 0;
            while (isDigit(*p)) {
                if (used < 15) {
                    v = v * 10 + std::uint64_t(*p - '0');
                    ++used;
                }
                ++p;
            }
            f += static_cast<Real>(static_cast<double>(v) * kFracScale[used]);
        } else if (*p == '.') {
            ++p;
        }
        if (*p == 'e' || *p == 'E') {
            ++p;
            const bool eneg = *p == '-';
            if (eneg || *p == '+')
                ++p;
            if (!isDigit(*p))
                return false;
            std::uint64_t e = 0;
            int digits = 0;
            while (isDigit(*p)) {
                if (++digits > 9)
                    return false;
                e = e * 10 + std::uint64_t(*p - '0');
                ++p;
            }
            f *= powerOfTen<Real>(e, eneg);
        }
        out = neg ? -f : f;
    }
    if (*p != '\0' && !isSpace(*p))
        return false;
    c = p;
    return true;
}

/// A plain decimal integer (optionally signed) followed by a space or the end.
bool parseInt(const char*& c, long long& out) {
    const char* p = c;
    const bool neg = *p == '-';
    if (neg || *p == '+')
        ++p;
    if (!isDigit(*p))
        return false;
    long long v = 0;
    int digits = 0;
    while (isDigit(*p)) {
        if (++digits > 12)
            return false;
        v = v * 10 + (*p - '0');
        ++p;
    }
    if (*p != '\0' && !isSpace(*p))
        return false;
    out = neg ? -v : v;
    c = p;
    return true;
}

// ---- text scanning ---------------------------------------------------------------------------

struct Text {
    const char* p;
    const char* end;
    bool atEnd() const { return p >= end; }
    void skipBlanks() {
        while (p < end && isBlank(*p))
            ++p;
    }
    void skipSpaces() {
        while (p < end && isSpace(*p))
            ++p;
    }
    void skipLine() {
        while (p < end && *p != '\n')
            ++p;
        if (p < end)
            ++p;
    }
    bool atLineEnd() const { return p >= end || *p == '\n' || *p == '\r'; }
    /// Only blanks (and a CR) remain on this line.
    bool restOfLineEmpty() {
        skipBlanks();
        return atLineEnd();
    }
    std::string_view word() {
        skipBlanks();
        const char* s = p;
        while (p < end && !isSpace(*p))
            ++p;
        return {s, std::size_t(p - s)};
    }
};

// ---- assimp's post-processing ----------------------------------------------------------------

void pollCancel(const TaskContext& task, std::size_t i) {
    if ((i & (kCancelEvery - 1)) == 0)
        task.checkCancel();
}

/// A vertex as JoinIdenticalVertices sees it: the position, then the normal (K >= 6), then one
/// texture coordinate (K == 9); the parsers decline colours, tangents do not occur. Attributes a
/// mesh does not have are left out of the key: assimp compares them as zeros, which are always
/// equal.
template <int K> using JoinKey = std::array<float, K>;

using Point = std::array<float, 3>;
using Points = BigVector<Point>;

template <int K> std::size_t hashPosition(const JoinKey<K>& v) {
    // Same combination as assimp's std::hash<Vertex>, over std::hash<float> of x, y, z.
    std::size_t seed = 0;
    for (int k = 0; k < 3; ++k)
        seed ^= floatHash(v[std::size_t(k)]) + 0x9e3779b9 + (seed << 6) + (seed >> 2);
    return seed;
}

inline float squareDistance(const float* a, const float* b) {
    const float x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
    return x * x + y * y + z * z;
}

/// assimp's areVerticesEqual for our attributes. NaN distances compare as "equal", as there.
template <int K> bool nearlyEqual(const JoinKey<K>& a, const JoinKey<K>& b) {
    static const float eps = 1e-5f;
    static const float sq = eps * eps;
    for (int k = 0; k < K; k += 3)
        if (squareDistance(a.data() + k, b.data() + k) > sq)
            return false;
    return true;
}

/// libstdc++'s bucket count for an std::unordered_map constructed with and reserved for `n`
/// elements (what assimp's table has): from the rehash policy (internal/JoinHash.h) when that
/// agrees with real tables on a few sizes (checked once), else from a real table (its bucket
/// array is 8 bytes per bucket; it gets huge pages like the other large buffers).
std::size_t tableBuckets(std::size_t n) {
    auto probe = [](std::size_t k) {
        std::unordered_map<int, int, std::hash<int>, std::equal_to<int>,
                           BigAllocator<std::pair<const int, int>>>
            table(k);
        table.reserve(k);
        return table.bucket_count();
    };
    static const bool policyAgrees = [&] {
        for (std::size_t k : {1, 2, 3, 10, 97, 1000, 45000, 100003})
            if (libstdcxxBucketCount(k) != probe(k))
                return false;
        return true;
    }();
    return policyAgrees ? libstdcxxBucketCount(n) : probe(n);
}

/// The table of JoinIdenticalVertices: buckets of unique vertices, newest first in each bucket,
/// with libstdc++'s bucket count for a table constructed with and reserved for `tableSize`
/// elements. Each unique vertex is one node (its key and the next node of its bucket), so that
/// walking a bucket touches one cache line per candidate.
template <int K> class Joiner {
public:
    struct Node {
        JoinKey<K> key;
        int next;
    };

    explicit Joiner(std::size_t tableSize) : buckets_(tableBuckets(tableSize)) {
        reserveBig(head_, buckets_.divisor());
        head_.assign(buckets_.divisor(), -1);
        // Room for every key at once: capacity that is never written costs no memory.
        reserveBig(nodes_, tableSize);
        reserveBig(ids_, tableSize);
    }

    /// Joins the next key; its unique vertex is ids()[number of keys pushed before]. The keys
    /// are joined one after the other as assimp does, a few behind the pushes: the table is far
    /// larger than the caches and read at random, so each key's bucket head is fetched from
    /// memory when it is pushed, its first candidate node half-way through the queue.
    void push(const JoinKey<K>& key) {
        if (pushed_ - done_ == kAhead)
            step();
        Pending& p = ring_[pushed_ & (kAhead - 1)];
        p.key = key;
        p.bucket = std::size_t(buckets_(hashPosition<K>(key)));
        __builtin_prefetch(&head_[p.bucket]);
        ids_.push_back(-1);
        ++pushed_;
    }
    /// Joins the keys still queued; afterwards ids() is complete.
    void finish() {
        while (done_ < pushed_)
            step();
    }
    template <class Keys> void pushAll(const Keys& keys, const TaskContext& task) {
        for (std::size_t i = 0; i < keys.size(); ++i) {
            pollCancel(task, i);
            push(keys[i]);
        }
        finish();
    }
    const BigVector<int>& ids() const { return ids_; }

    std::size_t size() const { return nodes_.size(); }
    const Node& node(std::size_t i) const { return nodes_[i]; }

private:
    static constexpr std::size_t kAhead = 16; // a power of two
    struct Pending {
        JoinKey<K> key;
        std::size_t bucket;
    };

    void step() {
        if (done_ + kAhead / 2 < pushed_) {
            const int h = head_[ring_[(done_ + kAhead / 2) & (kAhead - 1)].bucket];
            if (h >= 0)
                __builtin_prefetch(&nodes_[std::size_t(h)]);
        }
        const Pending& p = ring_[done_ & (kAhead - 1)];
        ids_[done_] = add(p.key, p.bucket);
        ++done_;
    }

    int add(const JoinKey<K>& v, std::size_t b) {
        for (int i = head_[b]; i >= 0; i = nodes_[std::size_t(i)].next)
            if (nearlyEqual<K>(nodes_[std::size_t(i)].key, v))
                return i;
        const int id = int(nodes_.size());
        nodes_.push_back(Node{v, head_[b]});
        head_[b] = id;
        return id;
    }

    FastMod buckets_;
    BigVector<int> head_;
    BigVector<Node> nodes_;
    BigVector<int> ids_;
    std::array<Pending, kAhead> ring_{};
    std::size_t pushed_ = 0, done_ = 0;
};
/// assimp's quad split: fan from the concave corner, if any (computed on assimp's own vector type
/// so that every float operation is the same).
int quadStart(const std::array<Point, 4>& q) {
    for (int i = 0; i < 4; ++i) {
        const aiVector3D v0(q[(i + 3) % 4][0], q[(i + 3) % 4][1], q[(i + 3) % 4][2]);
        const aiVector3D v1(q[(i + 2) % 4][0], q[(i + 2) % 4][1], q[(i + 2) % 4][2]);
        const aiVector3D v2(q[(i + 1) % 4][0], q[(i + 1) % 4][1], q[(i + 1) % 4][2]);
        const aiVector3D v(q[i][0], q[i][1], q[i][2]);
        aiVector3D left = v0 - v;
        aiVector3D diag = v1 - v;
        aiVector3D right = v2 - v;
        left.Normalize();
        diag.Normalize();
        right.Normalize();
        const float angle = std::acos(left * diag) + std::acos(right * diag);
        if (angle > AI_MATH_PI_F)
            return i;
    }
    return 0;
}

/// TriangulateProcess's n-gon encoding: a triangle whose first index equals the first index of
/// the previous polygon is rotated so that it is not read as part of it.
class NgonEncoder {
public:
    void triangle(Face& t) {
        if (t[0] == last_) {
            std::swap(t[0], t[2]);
            std::swap(t[1], t[2]);
        }
        last_ = t[0];
    }
    void quad(Face& a, Face& b) {
        if (a[0] == last_) {
            std::swap(a[0], a[2]);
            std::swap(a[1], a[2]);
            std::swap(b[1], b[2]);
            std::swap(b[0], b[2]);
        }
        last_ = a[0];
    }

private:
    int last_ = -1;
};

/// A polygon (3 or 4 corners) given as indices into `pos`, triangulated the way assimp does;
/// `encode` applies the n-gon encoding (only meshes that contained polygons get it).
void triangulate(const int* idx, int count, const Points& pos, bool encode, NgonEncoder& enc,
                 std::vector<Face>& out) {
    if (count == 3) {
        Face t{idx[0], idx[1], idx[2]};
        if (encode)
            enc.triangle(t);
        out.push_back(t);
        return;
    }
    const std::array<Point, 4> q = {pos[std::size_t(idx[0])], pos[std::size_t(idx[1])],
                                    pos[std::size_t(idx[2])], pos[std::size_t(idx[3])]};
    const int s = quadStart(q);
    Face a{idx[s], idx[(s + 1) % 4], idx[(s + 2) % 4]};
    Face b{idx[s], idx[(s + 2) % 4], idx[(s + 3) % 4]};
    enc.quad(a, b);
    out.push_back(a);
    out.push_back(b);
}

/// Triangles of polygons with these corner counts (3 or 4).
std::size_t triangleCount(const BigVector<int>& faceSize) {
    std::size_t n = 0;
    for (int s : faceSize)
        n += std::size_t(s - 2);
    return n;
}

/// appendMesh()'s identity node transform, 1*x + 0*y + 0*z + 0 in float: -0 becomes +0.
double fromFloat(float x) {
    return double(x + 0.0f);
}

/// The final soup: the unique vertices in join order, faces through `remap`.
template <int K> TriMesh emit(const Joiner<K>& join, std::vector<Face> faces, const int* remap) {
    TriMesh out;
    reserveBig(out.vertices, join.size());
    for (std::size_t i = 0; i < join.size(); ++i) {
        const JoinKey<K>& v = join.node(i).key;
        out.vertices.emplace_back(fromFloat(v[0]), fromFloat(v[1]), fromFloat(v[2]));
    }
    for (Face& f : faces)
        for (int& i : f)
            i = remap[std::size_t(i)];
    out.faces = std::move(faces);
    return out;
}

/// The join of an indexed mesh: the vertices the faces use, in index order.
template <int K>
TriMesh joinIndexed(const Points& pos, const Points& nrm, const std::vector<char>& used,
                    std::vector<Face> faces, const TaskContext& task) {
    BigVector<JoinKey<K>> keys;
    keys.reserve(pos.size());
    for (std::size_t i = 0; i < pos.size(); ++i) {
        if (!used[i])
            continue;
        JoinKey<K> key;
        std::copy(pos[i].begin(), pos[i].end(), key.begin());
        if constexpr (K == 6)
            std::copy(nrm[i].begin(), nrm[i].end(), key.begin() + 3);
        keys.push_back(key);
    }
    Joiner<K> join(pos.size());
    join.pushAll(keys, task);
    const BigVector<int>& ids = join.ids();
    BigVector<int> remap(pos.size(), -1);
    std::size_t k = 0;
    for (std::size_t i = 0; i < pos.size(); ++i)
        if (used[i])
            remap[i] = ids[k++];
    return emit(join, std::move(faces), remap.data());
}

/// An indexed mesh (PLY, OFF) as assimp post-processes it: polygons triangulated on the vertex
/// array (with the n-gon encoding when there were quads), then the vertices the faces use joined
/// in index order. `nrm` is empty or one normal per vertex.
TriMesh indexedMesh(const Points& pos, const Points& nrm, const BigVector<int>& idx,
                    const BigVector<int>& faceSize, const TaskContext& task) {
    bool anyQuad = false;
    for (int n : faceSize)
        anyQuad = anyQuad || n == 4;
    std::vector<Face> faces;
    reserveBig(faces, triangleCount(faceSize));
    NgonEncoder enc;
    std::size_t base = 0;
    for (int n : faceSize) {
        triangulate(idx.data() + base, n, pos, anyQuad, enc, faces);
        base += std::size_t(n);
    }
    std::vector<char> used(pos.size(), 0);
    for (int i : idx)
        used[std::size_t(i)] = 1;
    if (nrm.empty())
        return joinIndexed<3>(pos, nrm, used, std::move(faces), task);
    return joinIndexed<6>(pos, nrm, used, std::move(faces), task);
}

// ---- OBJ -------------------------------------------------------------------------------------

struct ObjCorner {
    int v, t, n;
};

/// One mesh of assimp's OBJ model: a material and the faces given while it was current.
struct ObjMesh {
    bool hasMaterial = false;
    std::string material;
    BigVector<ObjCorner> corners;
    BigVector<int> faceSize;
    bool anyT = false, anyN = false;
};

/// assimp's OBJ model structure: objects (from "o" and "g"), each with its meshes (a new one
/// when "usemtl" switches material after faces), in the order they were created; the scene
/// holds every object's meshes that have faces, in that order.
struct ObjModel {
    std::vector<ObjMesh> meshes;
    std::vector<std::pair<std::string, std::vector<int>>> objects;
    int object = -1, mesh = -1;
    bool haveMaterial = false;
    std::string material, group;

    void createMesh() {
        meshes.emplace_back();
        mesh = int(meshes.size()) - 1;
        if (object >= 0) // a mesh created before any object belongs to none (and stays empty)
            objects[std::size_t(object)].second.push_back(mesh);
    }
    void createObject(const std::string& name) {
        objects.push_back({name, {}});
        object = int(objects.size()) - 1;
        createMesh();
        if (haveMaterial) {
            meshes[std::size_t(mesh)].hasMaterial = true;
            meshes[std::size_t(mesh)].material = material;
        }
    }
    void useMaterial(const std::string& name) {
        if (haveMaterial && material == name)
            return;
        haveMaterial = true;
        material = name;
        const bool fresh = mesh < 0 || (meshes[std::size_t(mesh)].hasMaterial &&
                                        meshes[std::size_t(mesh)].material != name &&
                                        !meshes[std::size_t(mesh)].faceSize.empty());
        if (fresh)
            createMesh();
        meshes[std::size_t(mesh)].hasMaterial = true;
        meshes[std::size_t(mesh)].material = name;
    }
    ObjMesh& faceMesh() {
        if (object < 0)
            createObject("defaultobject");
        if (mesh < 0)
            createMesh();
        return meshes[std::size_t(mesh)];
    }
};

/// The single name after an "o", "g" or "usemtl" keyword; declines anything else.
std::string objName(Text& s) {
    const std::string_view w = s.word();
    if (w.empty() || !s.restOfLineEmpty())
        decline("an OBJ name that is empty or has spaces");
    return std::string(w);
}

/// Which corner last set the join of an OBJ position index (in mesh number `mesh`).
struct ObjSeen {
    int mesh = -1, t = -2, n = -2, key = -1;
};

/// One OBJ mesh, verbose (one vertex per corner, in corner order), triangulated and joined.
template <int K>
TriMesh objMesh(const ObjMesh& m, const Points& v, const Points& vt, const Points& vn, bool hasN,
                bool hasT, int meshNo, BigVector<ObjSeen>& seen, const TaskContext& task) {
    Points pos(m.corners.size());
    for (std::size_t i = 0; i < m.corners.size(); ++i)
        pos[i] = v[std::size_t(m.corners[i].v)];
    std::vector<Face> faces;
    reserveBig(faces, triangleCount(m.faceSize));
    NgonEncoder enc;
    bool anyQuad = false;
    for (int n : m.faceSize)
        anyQuad = anyQuad || n == 4;
    std::size_t base = 0;
    for (int n : m.faceSize) {
        int idx[4];
        for (int k = 0; k < n; ++k)
            idx[k] = int(base) + k;
        triangulate(idx, n, pos, anyQuad, enc, faces);
        base += std::size_t(n);
    }
    // Corners repeating an earlier corner's (v, vt, vn) have its values, so they join the same
    // unique vertex (with assimp's bucket order there is no other candidate unless three
    // distinct vertices lie within 1e-5 of each other); a cache per position index saves most
    // table look-ups. Which corners go to the table depends on the indices only, so the keys
    // are collected first and joined in one go, and the repeating corners take the unique
    // vertex of the key they repeat.
    BigVector<JoinKey<K>> keys;
    keys.reserve(m.corners.size());
    BigVector<int> keyOf(m.corners.size());
    for (std::size_t i = 0; i < m.corners.size(); ++i) {
        const ObjCorner& c = m.corners[i];
        ObjSeen& sv = seen[std::size_t(c.v)];
        const int t = hasT ? c.t : -1, n = hasN ? c.n : -1;
        if (sv.mesh == meshNo && sv.t == t && sv.n == n) {
            keyOf[i] = sv.key;
            continue;
        }
        JoinKey<K> key{};
        const Point& p = v[std::size_t(c.v)];
        std::copy(p.begin(), p.end(), key.begin());
        if constexpr (K >= 6) {
            if (n >= 0)
                std::copy(vn[std::size_t(n)].begin(), vn[std::size_t(n)].end(), key.begin() + 3);
        }
        if constexpr (K == 9) {
            if (t >= 0)
                std::copy(vt[std::size_t(t)].begin(), vt[std::size_t(t)].end(), key.begin() + 6);
        }
        keyOf[i] = int(keys.size());
        if (sv.mesh != meshNo)
            sv = {meshNo, t, n, int(keys.size())};
        keys.push_back(key);
    }
    Joiner<K> join(m.corners.size());
    join.pushAll(keys, task);
    const BigVector<int>& ids = join.ids();
    for (int& k : keyOf)
        k = ids[std::size_t(k)];
    return emit(join, std::move(faces), keyOf.data());
}

TriMesh parseObj(const FileBytes& data, const TaskContext& task) {
    Text s{data.bytes.c_str(), data.bytes.c_str() + data.bytes.size()};
    Points v, vt, vn;
    ObjModel model;
    std::size_t line = 0;
    while (!s.atEnd()) {
        pollCancel(task, ++line);
        s.skipBlanks();
        if (s.atLineEnd()) {
            s.skipLine();
            continue;
        }
        if (*s.p == '#') {
            s.skipLine();
            continue;
        }
        const std::string_view key = s.word();
        if (key == "v" || key == "vn" || key == "vt") {
            std::array<float, 3> x{};
            int n = 0;
            for (;;) {
                s.skipBlanks();
                if (s.atLineEnd())
                    break;
                if (n == 3)
                    decline("a \"" + std::string(key) + "\" line with more than 3 numbers");
                if (!parseReal(s.p, x[std::size_t(n)]))
                    decline("a number assimp reads differently");
                ++n;
            }
            if (key == "vt") {
                if (n != 2 && n != 3)
                    decline("a texture coordinate with " + std::to_string(n) + " numbers");
                // assimp sets non-finite texture coordinates to 0 (the OBJ default).
                for (float& t : x)
                    if (!std::isfinite(t))
                        t = 0;
                vt.push_back(x);
            } else {
                if (n != 3)
                    decline("a \"" + std::string(key) + "\" line with " + std::to_string(n) +
                            " numbers");
                (key == "v" ? v : vn).push_back(x);
            }
        } else if (key == "f") {
            int count = 0, withT = 0, withN = 0;
            ObjCorner face[4];
            for (;;) {
                s.skipBlanks();
                if (s.atLineEnd())
                    break;
                if (count == 4)
                    decline("a polygon with more than 4 corners");
                long long idx[3] = {0, 0, 0};
                bool have[3] = {false, false, false};
                for (int part = 0; part < 3; ++part) {
                    if (part > 0) {
                        if (*s.p != '/')
                            break;
                        ++s.p;
                    }
                    if (*s.p == '/' || isSpace(*s.p) || *s.p == '\0') {
                        if (part == 0)
                            decline("a face corner without a vertex index");
                        continue;
                    }
                    const char* q = s.p;
                    const bool neg = *q == '-';
                    if (neg)
                        ++q;
                    // assimp steps over an index by its value's digit count: leading zeros or
                    // a '+' would be read differently.
                    if (!isDigit(*q) || *q == '0')
                        decline("a face index assimp reads differently");
                    long long val = 0;
                    int digits = 0;
                    while (isDigit(*q)) {
                        if (++digits > 9)
                            decline("a face index out of range");
                        val = val * 10 + (*q - '0');
                        ++q;
                    }
                    idx[part] = neg ? -val : val;
                    have[part] = true;
                    s.p = q;
                }
                if (!(s.atEnd() || isSpace(*s.p)))
                    decline("a face corner assimp reads differently");
                if (have[1] && vt.empty())
                    decline("a texture index without texture coordinates");
                // OBJ indices are 1-based; negative ones count back from the last element.
                auto resolve = [](long long i, std::size_t size) -> long long {
                    return i > 0 ? i - 1 : (long long)size + i;
                };
                ObjCorner cr{int(resolve(idx[0], v.size())), -1, -1};
                if (have[1])
                    cr.t = int(resolve(idx[1], vt.size()));
                if (have[2])
                    cr.n = int(resolve(idx[2], vn.size()));
                if (cr.v < 0 || (have[1] && cr.t < 0) || (have[2] && cr.n < 0))
                    decline("a relative face index before the first element");
                withT += have[1] ? 1 : 0;
                withN += have[2] ? 1 : 0;
                face[count++] = cr;
            }
            if (count < 3)
                decline("a face with fewer than 3 corners");
            if ((withT != 0 && withT != count) || (withN != 0 && withN != count))
                decline("a face whose corners mix index forms");
            ObjMesh& m = model.faceMesh();
            m.anyT = m.anyT || withT > 0;
            m.anyN = m.anyN || withN > 0;
            for (int k = 0; k < count; ++k)
                m.corners.push_back(face[k]);
            m.faceSize.push_back(count);
        } else if (key == "o") {
            const std::string name = objName(s);
            model.object = -1;
            for (std::size_t i = 0; i < model.objects.size(); ++i)
                if (model.objects[i].first == name) {
                    model.object = int(i);
                    break;
                }
            if (model.object < 0)
                model.createObject(name);
        } else if (key == "g") {
            const std::string name = objName(s);
            if (name != model.group) {
                model.createObject(name);
                model.group = name;
            }
        } else if (key == "usemtl") {
            model.useMaterial(objName(s));
        } else if (key == "s" || key == "mtllib") {
            // Smoothing groups and material libraries do not change the geometry.
        } else {
            decline("an OBJ statement \"" + std::string(key.substr(0, 16)) + "\"");
        }
        s.skipLine();
    }

    // Every mesh with faces, object by object: verbose (one vertex per corner, in corner
    // order), triangulated, joined on its own, appended.
    TriMesh out;
    BigVector<ObjSeen> seen(v.size());
    int meshNo = 0;
    for (const auto& object : model.objects) {
        for (int mi : object.second) {
            const ObjMesh& m = model.meshes[std::size_t(mi)];
            if (m.faceSize.empty())
                continue;
            ++meshNo;
            for (const ObjCorner& c : m.corners)
                if (std::size_t(c.v) >= v.size() || (c.t >= 0 && std::size_t(c.t) >= vt.size()) ||
                    (c.n >= 0 && std::size_t(c.n) >= vn.size()))
                    decline("a face index out of range");
            const bool hasN = m.anyN && !vn.empty();
            const bool hasT = m.anyT && !vt.empty();
            TriMesh part = hasT   ? objMesh<9>(m, v, vt, vn, hasN, hasT, meshNo, seen, task)
                           : hasN ? objMesh<6>(m, v, vt, vn, hasN, hasT, meshNo, seen, task)
                                  : objMesh<3>(m, v, vt, vn, hasN, hasT, meshNo, seen, task);
            if (out.faces.empty()) {
                out = std::move(part);
                continue;
            }
            const int offset = int(out.vertices.size());
            out.vertices.insert(out.vertices.end(), part.vertices.begin(), part.vertices.end());
            for (Face f : part.faces) {
                for (int& i : f)
                    i += offset;
                out.faces.push_back(f);
            }
        }
    }
    if (out.faces.empty())
        decline("no faces");
    return out;
}

// ---- STL -------------------------------------------------------------------------------------

float readF32(const unsigned char* p, bool bigEndian) {
    std::uint32_t u = 0;
    for (int k = 0; k < 4; ++k)
        u |= std::uint32_t(p[bigEndian ? 3 - k : k]) << (8 * k);
    float f;
    std::memcpy(&f, &u, 4);
    return f;
}

/// Corners of STL facets (verbose: each corner's key is its position and the facet normal)
/// through join and emit.
TriMesh stlMesh(Joiner<6>& join) {
    join.finish();
    const std::size_t n = join.ids().size();
    std::vector<Face> faces;
    reserveBig(faces, n / 3);
    for (std::size_t f = 0; f < n / 3; ++f)
        faces.push_back(Face{int(3 * f), int(3 * f + 1), int(3 * f + 2)});
    return emit(join, std::move(faces), join.ids().data());
}

/// ASCII STL bodies of at least two chunks are parsed in chunks in parallel; smaller ones in one
/// piece on the calling thread (a 15k-triangle file is ~3 MB).
constexpr std::size_t kStlChunkBytesDefault = std::size_t(16) << 20;
std::atomic<std::size_t> stlChunkBytes{kStlChunkBytesDefault};

} // namespace

/// Where the chunks of the ASCII STL body [from, end) start: `from`, then about every
/// kStlChunkBytes the next line whose first word is "facet". Every such line is where a
/// sequential parse that got that far stands between two facets: anywhere else the word
/// "facet" is a keyword or number out of place, which declines the file; "endsolid" ends
/// the statements on its own line. So the chunks parse to the same keys, and the first failure
/// in chunk order is the sequential parse's first failure. The cuts depend on the file alone,
/// not on the number of threads.
std::vector<const char*> stlChunkStarts(const char* from, const char* end) {
    const std::size_t kStlChunkBytes = stlChunkBytes.load(std::memory_order_relaxed);
    std::vector<const char*> cuts{from};
    if (std::size_t(end - from) / 2 < kStlChunkBytes)
        return cuts;
    // The last chunk is at least kStlChunkBytes long too.
    const char* stop = end - kStlChunkBytes;
    const char* p = from + kStlChunkBytes;
    while (p < stop) {
        p = static_cast<const char*>(std::memchr(p, '\n', std::size_t(stop - p)));
        if (p == nullptr)
            break;
        ++p;
        const char* w = p;
        while (w < end && isBlank(*w))
            ++w;
        if (end - w > 5 && std::memcmp(w, "facet", 5) == 0 && isSpace(w[5])) {
            cuts.push_back(p);
            if (std::size_t(stop - p) <= kStlChunkBytes)
                break;
            p += kStlChunkBytes;
        }
    }
    return cuts;
}

namespace {

/// One chunk of an ASCII STL body: its facets in file order (the normal, then the three
/// corners; a third less memory than the corners' keys), or why it stopped.
struct StlChunk {
    BigVector<std::array<float, 12>> facets;
    std::exception_ptr failure; ///< Decline, MeshError or Cancelled
};

/// The word w at s after spaces, advancing past it; false (s unchanged beyond the spaces) if the
/// next word is anything else. Compared in place: no string_view of the word is built and
/// compared, as word() would.
template <std::size_t N> bool takeWord(Text& s, const char (&w)[N]) {
    constexpr std::size_t n = N - 1;
    s.skipSpaces();
    if (std::size_t(s.end - s.p) < n || std::memcmp(s.p, w, n) != 0)
        return false;
    if (s.p + n < s.end && !isSpace(s.p[n]))
        return false;
    s.p += n;
    return true;
}

/// Parses the facets of one chunk into c.facets. Reaching the end of a chunk between facets is
/// its normal end except for the last chunk, whose statements must end with "endsolid" and
/// nothing after it; "endsolid" in any other chunk has facets after it, i.e. several solids.
void parseStlChunk(const std::filesystem::path& file, Text s, bool last, const TaskContext& task,
                   StlChunk& c) {
    try {
        // At least ~150 bytes per facet in practice ("facet normal", three "vertex" lines and
        // the closing words with numbers); the vector grows past that if need be.
        c.facets.reserve(std::size_t(s.end - s.p) / 150);
        auto expect = [&](const auto& w) {
            if (!takeWord(s, w))
                decline(std::string("an ASCII STL without the expected \"") + w + "\"");
        };
        auto triple = [&]() {
            std::array<float, 3> x{};
            for (float& v : x) {
                s.skipBlanks();
                if (!parseReal(s.p, v))
                    decline("a number assimp reads differently");
            }
            return x;
        };
        std::size_t facets = 0;
        for (;;) {
            pollCancel(task, ++facets);
            s.skipSpaces();
            if (s.atEnd()) {
                if (!last)
                    return;
                throw MeshError(file.string() + ": the ASCII STL ends without \"endsolid\" "
                                                "(truncated file?)");
            }
            if (!takeWord(s, "facet")) {
                const std::string_view w = s.word();
                if (w == "endsolid")
                    break;
                decline("an ASCII STL statement \"" + std::string(w.substr(0, 16)) + "\"");
            }
            std::array<float, 12> facet;
            expect("normal");
            const Point normal = triple();
            std::copy(normal.begin(), normal.end(), facet.begin());
            expect("outer");
            expect("loop");
            for (std::size_t k = 1; k < 4; ++k) {
                expect("vertex");
                const Point p = triple();
                std::copy(p.begin(), p.end(), facet.begin() + std::ptrdiff_t(3 * k));
            }
            c.facets.push_back(facet);
            expect("endloop");
            expect("endfacet");
        }
        s.skipLine();
        s.skipSpaces();
        if (!last || !s.atEnd())
            decline("several solids in one ASCII STL");
    } catch (...) {
        c.failure = std::current_exception();
    }
}

TriMesh parseStl(const std::filesystem::path& file, const FileBytes& data,
                 const TaskContext& task) {
    const std::string& b = data.bytes;
    const auto* u = reinterpret_cast<const unsigned char*>(b.data());
    if (b.size() >= 84) {
        const std::uint32_t n = std::uint32_t(u[80]) | std::uint32_t(u[81]) << 8 |
                                std::uint32_t(u[82]) << 16 | std::uint32_t(u[83]) << 24;
        if (84 + std::uint64_t(n) * 50 == b.size()) {
            if (n == 0)
                decline("an empty binary STL");
            if (std::string_view(b.data(), 80).find("COLOR=") != std::string_view::npos)
                decline("a binary STL with colours");
            // The corner count is known from the header, so the corners go to the joiner as
            // they are read (the table's size is what assimp's would be).
            Joiner<6> join(std::size_t(n) * 3);
            for (std::uint32_t f = 0; f < n; ++f) {
                pollCancel(task, f);
                const unsigned char* r = u + 84 + std::size_t(f) * 50;
                if ((r[48] | r[49] << 8) & 0x8000)
                    decline("a binary STL with colours");
                for (int c = 0; c < 3; ++c) {
                    JoinKey<6> key;
                    for (int k = 0; k < 3; ++k) {
                        key[std::size_t(k)] = readF32(r + 12 + 12 * c + 4 * k, false);
                        key[std::size_t(k) + 3] = readF32(r + 4 * k, false);
                    }
                    join.push(key);
                }
            }
            return stlMesh(join);
        }
    }
    Text s{b.c_str(), b.c_str() + b.size()};
    s.skipSpaces();
    if (s.end - s.p < 6 || std::strncmp(s.p, "solid", 5) != 0)
        decline("neither an ASCII STL nor a binary STL of matching size");
    s.skipLine(); // "solid <name>"
    const std::vector<const char*> cuts = stlChunkStarts(s.p, s.end);
    std::vector<StlChunk> chunks(cuts.size());
    auto parseChunk = [&](std::size_t i) {
        const bool last = i + 1 == cuts.size();
        parseStlChunk(file, Text{cuts[i], last ? s.end : cuts[i + 1]}, last, task, chunks[i]);
    };
    if (chunks.size() == 1)
        parseChunk(0);
    else // isolated: a thread waiting here takes no unrelated work (another object's export)
        tbb::this_task_arena::isolate(
            [&] { tbb::parallel_for(std::size_t(0), chunks.size(), parseChunk); });
    // The first chunk that did not run to its end decides, as the first failure of a
    // sequential parse would (every chunk starts where the sequential parse would be).
    std::size_t total = 0;
    for (const StlChunk& c : chunks) {
        if (c.failure)
            std::rethrow_exception(c.failure);
        total += 3 * c.facets.size();
    }
    if (total == 0)
        decline("an ASCII STL without facets");
    Joiner<6> join(total);
    std::size_t i = 0;
    for (const StlChunk& c : chunks)
        for (const std::array<float, 12>& f : c.facets) {
            pollCancel(task, i++);
            for (std::size_t k = 3; k < 12; k += 3)
                join.push({f[k], f[k + 1], f[k + 2], f[0], f[1], f[2]});
        }
    return stlMesh(join);
}

// ---- OFF -------------------------------------------------------------------------------------

/// The next line with content (blank lines skipped); false at the end of the file.
bool nextContentLine(Text& s) {
    for (;;) {
        s.skipSpaces();
        if (s.atEnd())
            return false;
        if (*s.p == '#')
            decline("comments in the body of an OFF file");
        return true;
    }
}

TriMesh parseOff(const std::filesystem::path& file, const FileBytes& data,
                 const TaskContext& task) {
    Text s{data.bytes.c_str(), data.bytes.c_str() + data.bytes.size()};
    s.skipSpaces();
    if (s.word() != "OFF" || !s.restOfLineEmpty())
        decline("an OFF variant (only plain \"OFF\" headers are read natively)");
    s.skipLine();
    if (!nextContentLine(s))
        throw MeshError(file.string() + ": the OFF file ends after its header");
    long long nv = 0, nf = 0, ne = 0;
    s.skipBlanks();
    if (!parseInt(s.p, nv))
        decline("an OFF header assimp reads differently");
    s.skipBlanks();
    if (!parseInt(s.p, nf))
        decline("an OFF header assimp reads differently");
    s.skipBlanks();
    if (!s.atLineEnd() && !parseInt(s.p, ne))
        decline("an OFF header assimp reads differently");
    if (!s.restOfLineEmpty())
        decline("an OFF header assimp reads differently");
    // Every vertex needs at least 6 bytes, every face 8 (checked by the preflight as well).
    const auto size = (long long)data.bytes.size();
    if (nv <= 0 || nf <= 0 || nv > size / 6 || nf > size / 8)
        decline("an OFF header with counts assimp rejects");
    Points v(static_cast<std::size_t>(nv));
    for (long long i = 0; i < nv; ++i) {
        pollCancel(task, std::size_t(i));
        if (!nextContentLine(s))
            throw MeshError(file.string() + ": the OFF file ends after " + std::to_string(i) +
                            " of its " + std::to_string(nv) + " vertices (truncated file?)");
        for (float& c : v[std::size_t(i)]) {
            s.skipBlanks();
            if (!parseReal(s.p, c))
                decline("an OFF vertex line assimp reads differently");
        }
        if (!s.restOfLineEmpty())
            decline("an OFF vertex line with more than 3 numbers");
    }
    BigVector<int> cornerVertex;
    BigVector<int> faceSize;
    cornerVertex.reserve(std::size_t(nf) * 3);
    faceSize.reserve(std::size_t(nf));
    for (long long i = 0; i < nf; ++i) {
        pollCancel(task, std::size_t(i));
        if (!nextContentLine(s))
            throw MeshError(file.string() + ": the OFF file ends after " + std::to_string(i) +
                            " of its " + std::to_string(nf) + " faces (truncated file?)");
        long long n = 0;
        if (!parseInt(s.p, n) || n < 3 || n > 4)
            decline("an OFF face that is not a triangle or a quad");
        for (long long k = 0; k < n; ++k) {
            long long idx = 0;
            s.skipBlanks();
            if (!parseInt(s.p, idx) || idx < 0 || idx >= nv)
                decline("an OFF face index out of range");
            cornerVertex.push_back(int(idx));
        }
        faceSize.push_back(int(n));
        s.skipLine(); // per-face colours are ignored, as assimp does
    }
    // assimp 5.2's OFF mesh is indexed: triangulate on the vertex array, join the vertices the
    // faces use, in index order.
    return indexedMesh(v, {}, cornerVertex, faceSize, task);
}

// ---- PLY -------------------------------------------------------------------------------------

enum class PlyType { I8, U8, I16, U16, I32, U32, F32, F64 };

bool plyType(std::string_view n, PlyType& t) {
    static const std::pair<const char*, PlyType> names[] = {
        {"char", PlyType::I8},    {"int8", PlyType::I8},     {"uchar", PlyType::U8},
        {"uint8", PlyType::U8},   {"short", PlyType::I16},   {"int16", PlyType::I16},
        {"ushort", PlyType::U16}, {"uint16", PlyType::U16},  {"int", PlyType::I32},
        {"int32", PlyType::I32},  {"uint", PlyType::U32},    {"uint32", PlyType::U32},
        {"float", PlyType::F32},  {"float32", PlyType::F32}, {"double", PlyType::F64},
        {"float64", PlyType::F64}};
    for (const auto& [name, type] : names)
        if (n == name) {
            t = type;
            return true;
        }
    return false;
}

int plySize(PlyType t) {
    switch (t) {
    case PlyType::I8:
    case PlyType::U8:
        return 1;
    case PlyType::I16:
    case PlyType::U16:
        return 2;
    case PlyType::I32:
    case PlyType::U32:
    case PlyType::F32:
        return 4;
    case PlyType::F64:
        return 8;
    }
    return 1;
}

struct PlyProperty {
    std::string name;
    PlyType type = PlyType::F32;
    bool list = false;
    PlyType countType = PlyType::U8;
};

struct PlyElement {
    std::string name;
    long long count = 0;
    std::vector<PlyProperty> props;
};

/// A scalar value of a PLY property, as assimp converts it: floats to float (doubles through
/// float), integers exactly.
struct PlyValue {
    double asDouble = 0; ///< integers and floats as double
    float asFloat = 0;   ///< the float assimp stores
    long long asInt = 0;
    bool integral = false;
};

class PlyReader {
public:
    PlyReader(const FileBytes& data, std::size_t offset, int format)
        : b_(data.bytes), pos_(offset),
          format_(format), text_{data.bytes.c_str() + offset,
                                 data.bytes.c_str() + data.bytes.size()} {}

    bool read(PlyType t, PlyValue& out) {
        if (format_ == 0)
            return readAscii(t, out);
        const int n = plySize(t);
        if (pos_ + std::size_t(n) > b_.size())
            return false;
        unsigned char raw[8];
        for (int k = 0; k < n; ++k)
            raw[k] =
                static_cast<unsigned char>(b_[pos_ + std::size_t(format_ == 2 ? n - 1 - k : k)]);
        pos_ += std::size_t(n);
        switch (t) {
        case PlyType::I8:
            setInt(out, static_cast<std::int8_t>(raw[0]));
            break;
        case PlyType::U8:
            setInt(out, raw[0]);
            break;
        case PlyType::I16: {
            std::int16_t x;
            std::memcpy(&x, raw, 2);
            setInt(out, x);
            break;
        }
        case PlyType::U16: {
            std::uint16_t x;
            std::memcpy(&x, raw, 2);
            setInt(out, x);
            break;
        }
        case PlyType::I32: {
            std::int32_t x;
            std::memcpy(&x, raw, 4);
            setInt(out, x);
            break;
        }
        case PlyType::U32: {
            std::uint32_t x;
            std::memcpy(&x, raw, 4);
            setInt(out, x);
            break;
        }
        case PlyType::F32: {
            float x;
            std::memcpy(&x, raw, 4);
            out.asFloat = x;
            out.asDouble = x;
            out.integral = false;
            break;
        }
        case PlyType::F64: {
            double x;
            std::memcpy(&x, raw, 8);
            out.asFloat = static_cast<float>(x);
            out.asDouble = x;
            out.integral = false;
            break;
        }
        }
        return true;
    }

private:
    static void setInt(PlyValue& out, long long x) {
        out.asInt = x;
        out.asDouble = double(x);
        out.asFloat = static_cast<float>(x);
        out.integral = true;
    }

    bool readAscii(PlyType t, PlyValue& out) {
        text_.skipSpaces();
        if (text_.atEnd())
            return false;
        if (t == PlyType::F32) {
            float x;
            if (!parseReal(text_.p, x))
                decline("a PLY number assimp reads differently");
            out.asFloat = x;
            out.asDouble = x;
            out.integral = false;
        } else if (t == PlyType::F64) {
            double x;
            if (!parseReal(text_.p, x))
                decline("a PLY number assimp reads differently");
            out.asFloat = static_cast<float>(x);
            out.asDouble = x;
            out.integral = false;
        } else {
            long long x;
            if (!parseInt(text_.p, x))
                decline("a PLY integer assimp reads differently");
            setInt(out, x);
        }
        return true;
    }

    const std::string& b_;
    std::size_t pos_;
    int format_; ///< 0 ascii, 1 binary little endian, 2 binary big endian
    Text text_;
};

TriMesh parsePly(const std::filesystem::path& file, const FileBytes& data,
                 const TaskContext& task) {
    const std::string& b = data.bytes;
    auto bad = [&](const std::string& what) -> MeshError {
        return MeshError(file.string() + ": " + what);
    };
    // Header: one statement per line, up to end_header.
    std::size_t at = 0;
    auto nextLine = [&](std::string_view& line) {
        if (at >= b.size())
            return false;
        std::size_t e = b.find('\n', at);
        if (e == std::string::npos)
            e = b.size();
        line = std::string_view(b).substr(at, e - at);
        if (!line.empty() && line.back() == '\r')
            line.remove_suffix(1);
        at = e + 1;
        return true;
    };
    std::string_view line;
    if (!nextLine(line) || line != "ply")
        decline("a PLY magic line assimp reads differently");
    int format = -1;
    std::vector<PlyElement> elements;
    bool ended = false;
    for (int i = 0; i < 10000 && nextLine(line); ++i) {
        Text t{line.data(), line.data() + line.size()};
        const std::string_view kw = t.word();
        if (kw == "format") {
            const std::string_view f = t.word();
            const std::string_view version = t.word();
            if (version != "1.0")
                decline("a PLY format version other than 1.0");
            format = f == "ascii"                  ? 0
                     : f == "binary_little_endian" ? 1
                     : f == "binary_big_endian"    ? 2
                                                   : -2;
            if (format < 0)
                throw bad("unknown PLY format \"" + std::string(f.substr(0, 40)) + "\"");
        } else if (kw == "comment" || kw == "obj_info") {
        } else if (kw == "element") {
            PlyElement e;
            e.name = std::string(t.word());
            t.skipBlanks();
            if (!parseInt(t.p, e.count) || e.count < 0)
                throw bad("a PLY element \"" + e.name.substr(0, 40) + "\" without a valid count");
            elements.push_back(std::move(e));
        } else if (kw == "property") {
            if (elements.empty())
                throw bad("a PLY property before any element");
            PlyProperty p;
            std::string_view type = t.word();
            if (type == "list") {
                p.list = true;
                if (!plyType(t.word(), p.countType))
                    decline("an unknown PLY list count type");
                type = t.word();
            }
            if (!plyType(type, p.type))
                decline("an unknown PLY property type \"" + std::string(type.substr(0, 20)) + "\"");
            p.name = std::string(t.word());
            elements.back().props.push_back(p);
        } else if (kw == "end_header") {
            ended = true;
            break;
        } else if (kw.empty()) {
        } else {
            decline("a PLY header statement \"" + std::string(kw.substr(0, 20)) + "\"");
        }
    }
    if (!ended)
        throw bad("the PLY header has no end_header line (truncated or not a PLY file)");
    if (format < 0)
        throw bad("the PLY header has no format line");
    if (elements.size() != 2 || elements[0].name != "vertex" || elements[1].name != "face")
        decline("PLY elements other than \"vertex\" then \"face\"");
    const PlyElement& ve = elements[0];
    const PlyElement& fe = elements[1];
    int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1;
    for (std::size_t k = 0; k < ve.props.size(); ++k) {
        const PlyProperty& p = ve.props[k];
        if (p.list)
            decline("a list property on PLY vertices");
        const std::string& n = p.name;
        int* slot = n == "x"    ? &ix
                    : n == "y"  ? &iy
                    : n == "z"  ? &iz
                    : n == "nx" ? &inx
                    : n == "ny" ? &iny
                    : n == "nz" ? &inz
                                : nullptr;
        if (slot != nullptr) {
            if (*slot >= 0)
                decline("a repeated PLY vertex property");
            *slot = int(k);
            continue;
        }
        // assimp reads colours and texture coordinates into the mesh (and so into the join).
        static const char* const attrs[] = {"red",
                                            "green",
                                            "blue",
                                            "alpha",
                                            "r",
                                            "g",
                                            "b",
                                            "a",
                                            "u",
                                            "v",
                                            "s",
                                            "t",
                                            "texture_u",
                                            "texture_v",
                                            "texture_s",
                                            "texture_t",
                                            "tx",
                                            "ty",
                                            "diffuse_red",
                                            "diffuse_green",
                                            "diffuse_blue",
                                            "diffuse_alpha"};
        for (const char* a : attrs)
            if (n == a)
                decline("PLY vertex colours or texture coordinates");
    }
    if (ix < 0 || iy < 0 || iz < 0)
        decline("PLY vertices without x, y and z");
    const bool hasN = inx >= 0 || iny >= 0 || inz >= 0;
    if (hasN && (inx < 0 || iny < 0 || inz < 0))
        decline("PLY vertices with only some normal components");
    if (fe.props.size() != 1 || !fe.props[0].list ||
        (fe.props[0].name != "vertex_indices" && fe.props[0].name != "vertex_index"))
        decline("PLY faces with properties besides their vertex index list");
    const PlyProperty& fp = fe.props[0];
    if (fp.type == PlyType::F32 || fp.type == PlyType::F64 || fp.countType == PlyType::F32 ||
        fp.countType == PlyType::F64)
        decline("PLY face indices of a floating-point type");
    if (fe.count == 0)
        decline("a PLY file without faces");

    // Sizes the header promises must fit the data: at least one byte per binary value, two per
    // ascii value ("0 "); only then is anything reserved.
    const std::size_t body = b.size() - std::min(at, b.size());
    std::size_t minVertex = 0;
    for (const PlyProperty& p : ve.props)
        minVertex += format == 0 ? 2 : std::size_t(plySize(p.type));
    const std::size_t minFace = format == 0 ? 8 : std::size_t(plySize(fp.countType)) + 3;
    if (std::uint64_t(ve.count) > body / std::max<std::size_t>(minVertex, 1) ||
        std::uint64_t(fe.count) > body / minFace ||
        std::uint64_t(ve.count) * minVertex + std::uint64_t(fe.count) * minFace > body)
        throw bad("the PLY header declares " + std::to_string(ve.count) + " vertices and " +
                  std::to_string(fe.count) + " faces, more than the " + std::to_string(body) +
                  " bytes after it can hold (truncated file?)");

    PlyReader r(data, at, format);
    Points pos(static_cast<std::size_t>(ve.count)), nrm;
    if (hasN)
        nrm.resize(std::size_t(ve.count));
    PlyValue val;
    for (long long i = 0; i < ve.count; ++i) {
        pollCancel(task, std::size_t(i));
        for (std::size_t k = 0; k < ve.props.size(); ++k) {
            if (!r.read(ve.props[k].type, val))
                throw bad("the PLY data ends after " + std::to_string(i) + " of its " +
                          std::to_string(ve.count) + " vertices (truncated file?)");
            const int ki = int(k);
            auto& p = pos[std::size_t(i)];
            if (ki == ix)
                p[0] = val.asFloat;
            else if (ki == iy)
                p[1] = val.asFloat;
            else if (ki == iz)
                p[2] = val.asFloat;
            else if (ki == inx)
                nrm[std::size_t(i)][0] = val.asFloat;
            else if (ki == iny)
                nrm[std::size_t(i)][1] = val.asFloat;
            else if (ki == inz)
                nrm[std::size_t(i)][2] = val.asFloat;
        }
    }
    BigVector<int> idx;
    BigVector<int> faceSize;
    idx.reserve(std::size_t(fe.count) * 3);
    faceSize.reserve(std::size_t(fe.count));
    for (long long i = 0; i < fe.count; ++i) {
        pollCancel(task, std::size_t(i));
        if (!r.read(fp.countType, val))
            throw bad("the PLY data ends after " + std::to_string(i) + " of its " +
                      std::to_string(fe.count) + " faces (truncated file?)");
        if (val.asInt < 3 || val.asInt > 4)
            decline("a PLY face that is not a triangle or a quad");
        const int n = int(val.asInt);
        for (int k = 0; k < n; ++k) {
            if (!r.read(fp.type, val))
                throw bad("the PLY data ends inside face " + std::to_string(i) + " of " +
                          std::to_string(fe.count) + " (truncated file?)");
            if (val.asInt < 0 || val.asInt >= ve.count)
                decline("a PLY face index out of range");
            idx.push_back(int(val.asInt));
        }
        faceSize.push_back(n);
    }

    return indexedMesh(pos, nrm, idx, faceSize, task);
}

} // namespace

std::size_t setAsciiStlChunkBytes(std::size_t bytes) {
    return stlChunkBytes.exchange(bytes == 0 ? kStlChunkBytesDefault : bytes);
}

std::optional<TriMesh> parseNative(const std::filesystem::path& file, const FileBytes& data,
                                   const TaskContext& task, std::string* declined) {
    const std::string format = nativeFormat(
        file, std::string_view(data.bytes).substr(0, std::min<std::size_t>(64, data.bytes.size())));
    try {
        if (format == "obj")
            return parseObj(data, task);
        if (format == "stl")
            return parseStl(file, data, task);
        if (format == "off")
            return parseOff(file, data, task);
        if (format == "ply")
            return parsePly(file, data, task);
        decline("not a format with a native parser");
    } catch (const Decline& d) {
        if (declined != nullptr)
            *declined = d.why;
    }
    return std::nullopt;
}

} // namespace gf::detail
