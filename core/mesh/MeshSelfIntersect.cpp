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

/// SplitMix64's finaliser: a well-mixed 64-bit hash of `x`.
std::uint64_t mix(std::uint64_t x) {
    std::uint64_t z = x + 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/// The sample of a large mesh: whole grid cells (about kFacesPerCell faces each, and at least four
/// times the largest face box across), each kept with probability q by a hash of its coordinates.
/// core[f]: face f's centroid lies in a kept cell; reach[f]: face f's box comes within `margin`
/// (the largest face box extent) of a kept cell, so every face whose box meets a core face's box is
/// in reach (a core face's box lies within margin of its cell). Cells rather than single faces
/// because the box scan's cost is the neighbours it reports: a face's neighbours mostly share its
/// cell, so scanning the faces in reach costs about q times the full scan, where sampling single
/// faces against all of them still scanned every box.
struct CellSample {
    std::vector<char> core, reach;
    std::size_t coreFaces = 0;
};

CellSample sampleCells(const std::vector<P3>& pts, const std::vector<Face>& faces, double q) {
    constexpr double kFacesPerCell = 1024;
    CellSample out;
    out.core.assign(faces.size(), 0);
    out.reach.assign(faces.size(), 0);
    double area = 0, margin = 0;
    double lo[3] = {1e300, 1e300, 1e300};
    for (const Face& f : faces) {
        const CGAL::Bbox_3 b = pts[f[0]].bbox() + pts[f[1]].bbox() + pts[f[2]].bbox();
        for (int d = 0; d < 3; ++d) {
            margin = std::max(margin, b.max(d) - b.min(d));
            lo[d] = std::min(lo[d], b.min(d));
        }
        area += std::sqrt(CGAL::to_double(CGAL::squared_area(pts[f[0]], pts[f[1]], pts[f[2]])));
    }
    // A surface crosses a cell of edge h in about h^2 of area: kFacesPerCell mean faces' worth.
    // And at least 4 margins: the faces in reach of a kept cell then number at most about
    // (1 + 2/4)^3 = 3.4 times those in it (usually far fewer: a surface, not a volume).
    const double h =
        std::max(4.0 * margin,
                 std::sqrt(kFacesPerCell * area / double(std::max<std::size_t>(1, faces.size()))));
    if (!(h > 0) || !std::isfinite(h)) {
        out.core.assign(faces.size(), 1);
        out.reach.assign(faces.size(), 1);
        out.coreFaces = faces.size();
        return out;
    }
    const auto threshold = std::uint64_t(std::ldexp(std::min(1.0, q), 64) - 1.0);
    auto kept = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
        return mix(std::uint64_t(x) ^ mix(std::uint64_t(y) ^ mix(std::uint64_t(z)))) <= threshold;
    };
    auto cell = [&](double v, int d) { return std::int64_t(std::floor((v - lo[d]) / h)); };
    for (std::size_t i = 0; i < faces.size(); ++i) {
        const Face& f = faces[i];
        const CGAL::Bbox_3 b = pts[f[0]].bbox() + pts[f[1]].bbox() + pts[f[2]].bbox();
        double c[3];
        for (int d = 0; d < 3; ++d)
            c[d] = (CGAL::to_double(pts[f[0]][d]) + CGAL::to_double(pts[f[1]][d]) +
                    CGAL::to_double(pts[f[2]][d])) /
                   3.0;
        out.core[i] = kept(cell(c[0], 0), cell(c[1], 1), cell(c[2], 2)) ? 1 : 0;
        out.coreFaces += std::size_t(out.core[i]);
        std::int64_t c0[3], c1[3];
        std::int64_t cells = 1;
        for (int d = 0; d < 3; ++d) {
            c0[d] = cell(b.min(d) - margin, d);
            c1[d] = cell(b.max(d) + margin, d);
            cells *= c1[d] - c0[d] + 1;
        }
        if (out.core[i] || cells > 64) { // (a long sliver: in reach, to be safe)
            out.reach[i] = 1;
            continue;
        }
        for (std::int64_t x = c0[0]; x <= c1[0] && !out.reach[i]; ++x)
            for (std::int64_t y = c0[1]; y <= c1[1] && !out.reach[i]; ++y)
                for (std::int64_t z = c0[2]; z <= c1[2] && !out.reach[i]; ++z)
                    out.reach[i] = kept(x, y, z) ? 1 : 0;
    }
    return out;
}

} // namespace

SelfIntersections countSelfIntersections(const std::vector<Vec3>& vertices,
                                         const std::vector<Face>& faces) {
    SelfIntersections out;
    try {
        std::vector<P3> pts;
        pts.reserve(vertices.size());
        for (const Vec3& v : vertices) {
            pts.emplace_back(v.x(), v.y(), v.z());
        }
        const bool exact = faces.size() <= std::size_t(kSelfIntersectionExactFaces);
        CellSample sample;
        if (!exact)
            sample =
                sampleCells(pts, faces, double(kSelfIntersectionExactFaces) / double(faces.size()));
        std::vector<Box> boxes;
        boxes.reserve(faces.size());
        for (std::size_t f = 0; f < faces.size(); ++f) {
            if (!exact && !sample.reach[f])
                continue;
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
        // A pair {a, b} (a < b) of a large mesh counts when a is a core face of the sample: with
        // the probability of a's cell being kept, so count * faces / core faces estimates the
        // total (a ratio estimator; exact when every cell is kept).
        auto callback = [&](const Box& x, const Box& y) {
            if (!exact && !sample.core[std::size_t(std::min(x.info(), y.info()))])
                return;
            if (facesIntersect(pts, faces[x.info()], faces[y.info()])) {
                ++count;
            }
        };
        // Sequential: the count is order independent, and the machine's cores are better spent
        // on the object-level parallelism of the pipeline.
        CGAL::box_self_intersection_d<CGAL::Sequential_tag>(boxes.begin(), boxes.end(), callback,
                                                            std::ptrdiff_t(2000));
        if (!exact) {
            out.fraction =
                double(std::max<std::size_t>(sample.coreFaces, 1)) / double(faces.size());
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
