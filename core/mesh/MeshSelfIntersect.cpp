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

int countSelfIntersections(const std::vector<Vec3>& vertices, const std::vector<Face>& faces) {
    try {
        std::vector<P3> pts;
        pts.reserve(vertices.size());
        for (const Vec3& v : vertices) {
            pts.emplace_back(v.x(), v.y(), v.z());
        }
        std::vector<Box> boxes;
        boxes.reserve(faces.size());
        for (std::size_t f = 0; f < faces.size(); ++f) {
            const P3& a = pts[faces[f][0]];
            const P3& b = pts[faces[f][1]];
            const P3& c = pts[faces[f][2]];
            // Exactly collinear faces have no well-defined intersection test; prepareMesh has
            // already dropped zero-area faces, this only catches round-off survivors.
            if (CGAL::collinear(a, b, c)) {
                continue;
            }
            boxes.emplace_back(a.bbox() + b.bbox() + c.bbox(), static_cast<int>(f));
        }
        long long count = 0;
        auto callback = [&](const Box& x, const Box& y) {
            if (facesIntersect(pts, faces[x.info()], faces[y.info()])) {
                ++count;
            }
        };
        // Sequential: the count is order independent, and the machine's cores are better spent
        // on the object-level parallelism of the pipeline.
        CGAL::box_self_intersection_d<CGAL::Sequential_tag>(boxes.begin(), boxes.end(), callback,
                                                            std::ptrdiff_t(2000));
        return static_cast<int>(std::min<long long>(count, 2147483647LL));
    } catch (const std::exception&) {
        return -1;
    } catch (...) {
        return -1;
    }
}

} // namespace gf::detail
