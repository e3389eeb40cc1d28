// Self-intersection count of a triangle soup with CGAL exact predicates.
//
// CGAL 5.5's PMP::self_intersections needs a valid halfedge mesh, which non-manifold input is
// not; its triangle-soup overload only arrived in 5.6. So this file does the same thing on the
// indexed soup directly: candidate pairs from CGAL's box_self_intersection_d on face bounding
// boxes, then an exact test that ignores the contact faces legitimately share (a vertex or an
// edge), following the case split PMP uses internally.
#include "internal/MeshInternal.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>

namespace gf::detail {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P3 = K::Point_3;
using T3 = K::Triangle_3;
using S3 = K::Segment_3;
using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, int>;

/// True when faces fa and fb (non-degenerate) intersect anywhere other than on the vertices or
/// edge they share by index.
bool facesIntersect(const std::vector<P3>& pts, const Face& fa, const Face& fb) {
    // Which vertices are shared, and where they sit in each face.
    int shared = 0;
    int ia[3], ib[3];
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            if (fa[i] == fb[j]) {
                ia[shared] = i;
                ib[shared] = j;
                ++shared;
            }
        }
    }
    const P3& a0 = pts[fa[0]];
    const P3& a1 = pts[fa[1]];
    const P3& a2 = pts[fa[2]];
    const P3& b0 = pts[fb[0]];
    const P3& b1 = pts[fb[1]];
    const P3& b2 = pts[fb[2]];
    switch (shared) {
    case 0:
        return CGAL::do_intersect(T3(a0, a1, a2), T3(b0, b1, b2));
    case 1: {
        // Shared vertex v: the intersection, if any, is a segment starting at v; its far end lies
        // on the edge opposite v in one triangle, inside the other triangle.
        const int ra = ia[0], rb = ib[0];
        const S3 oppA(pts[fa[(ra + 1) % 3]], pts[fa[(ra + 2) % 3]]);
        const S3 oppB(pts[fb[(rb + 1) % 3]], pts[fb[(rb + 2) % 3]]);
        return CGAL::do_intersect(oppA, T3(b0, b1, b2)) || CGAL::do_intersect(oppB, T3(a0, a1, a2));
    }
    case 2: {
        // Shared edge pq: the faces overlap only if coplanar with both opposite vertices on the
        // same side of pq.
        const int oa = 3 - ia[0] - ia[1];
        const int ob = 3 - ib[0] - ib[1];
        const P3& p = pts[fa[ia[0]]];
        const P3& q = pts[fa[ia[1]]];
        const P3& r = pts[fa[oa]];
        const P3& s = pts[fb[ob]];
        return CGAL::coplanar(p, q, r, s) &&
               CGAL::coplanar_orientation(p, q, r, s) == CGAL::POSITIVE;
    }
    default:
        return true; // the same triangle twice overlaps itself
    }
}

} // namespace

bool selfIntersectionFaceSampled(std::size_t face, std::size_t faces) {
    if (faces <= std::size_t(kSelfIntersectionExactFaces))
        return true;
    // SplitMix64's finaliser of the index: a fixed pseudo-random subset, uncorrelated with the
    // order a scanner or exporter wrote the faces in (a stride would follow scan lines).
    std::uint64_t z = std::uint64_t(face) + 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    // Keep a face with probability limit / faces (exact in 2^-64 steps).
    const unsigned __int128 threshold = (unsigned __int128)(std::uint64_t(-1)) *
                                        std::uint64_t(kSelfIntersectionExactFaces) /
                                        std::uint64_t(faces);
    return z <= std::uint64_t(threshold);
}

SelfIntersections countSelfIntersections(const std::vector<Vec3>& vertices,
                                         const std::vector<Face>& faces) {
    SelfIntersections out;
    try {
        std::vector<P3> pts;
        pts.reserve(vertices.size());
        for (const Vec3& v : vertices) {
            pts.emplace_back(v.x(), v.y(), v.z());
        }
        std::vector<Box> boxes, sampled;
        boxes.reserve(faces.size());
        std::size_t nSampled = 0;
        for (std::size_t f = 0; f < faces.size(); ++f) {
            const P3& a = pts[faces[f][0]];
            const P3& b = pts[faces[f][1]];
            const P3& c = pts[faces[f][2]];
            const bool inSample = selfIntersectionFaceSampled(f, faces.size());
            nSampled += inSample ? 1 : 0;
            // Exactly collinear faces have no well-defined intersection test; prepareMesh has
            // already dropped zero-area faces, this only catches round-off survivors.
            if (CGAL::collinear(a, b, c)) {
                continue;
            }
            boxes.emplace_back(a.bbox() + b.bbox() + c.bbox(), static_cast<int>(f));
            if (inSample)
                sampled.push_back(boxes.back());
        }
        long long count = 0;
        // Sequential: the count is order independent, and the machine's cores are better spent
        // on the object-level parallelism of the pipeline.
        if (nSampled == faces.size()) {
            auto callback = [&](const Box& x, const Box& y) {
                if (facesIntersect(pts, faces[x.info()], faces[y.info()])) {
                    ++count;
                }
            };
            CGAL::box_self_intersection_d<CGAL::Sequential_tag>(boxes.begin(), boxes.end(),
                                                                callback, std::ptrdiff_t(2000));
            out.fraction = 1.0;
        } else {
            // A pair {a, b} (a < b) is tested when its lower face a is in the sample: each pair
            // with probability nSampled / faces, so count * faces / nSampled estimates the total
            // without bias. The bipartite scan of sample x all faces reports a pair of two
            // sampled faces twice (once from each side); only the report from its lower face
            // is kept.
            auto callback = [&](const Box& x, const Box& y) {
                if (x.info() < y.info() && facesIntersect(pts, faces[x.info()], faces[y.info()])) {
                    ++count;
                }
            };
            CGAL::box_intersection_d<CGAL::Sequential_tag>(sampled.begin(), sampled.end(),
                                                           boxes.begin(), boxes.end(), callback,
                                                           std::ptrdiff_t(2000));
            out.fraction = double(nSampled) / double(faces.size());
            if (count > 0)
                count = std::llround(double(count) / out.fraction);
        }
        out.pairs = static_cast<int>(std::min<long long>(count, 2147483647LL));
    } catch (const std::exception&) {
        out.pairs = -1;
    } catch (...) {
        out.pairs = -1;
    }
    return out;
}

} // namespace gf::detail
