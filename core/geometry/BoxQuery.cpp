#include "core/geometry/BoxQuery.h"

#include "core/common/Error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

namespace gf {

namespace {

/// Separating-axis test of the closed triangle (p0, p1, p2) against the closed box [-h, h], all
/// in the box's frame (Akenine-Moeller 2001). Each axis is tested on the projections of all three
/// vertices, not on the two the algebra says are distinct: the answer is then right up to the
/// rounding of those projections even when an axis is nearly zero. A zero axis (an edge parallel
/// to a box axis, a zero-length edge, the normal of a degenerate triangle) projects everything
/// to 0 with radius 0 and never separates, so no axis is ever normalised and no NaN can arise.
bool overlapsLocal(const Vec3& h, const Vec3& p0, const Vec3& p1, const Vec3& p2) {
    // The box's face normals: the triangle's bounding box against [-h, h].
    for (int i = 0; i < 3; ++i) {
        const double lo = std::min({p0[i], p1[i], p2[i]});
        const double hi = std::max({p0[i], p1[i], p2[i]});
        if (lo > h[i] || hi < -h[i])
            return false;
    }
    const Vec3 e0 = p1 - p0, e1 = p2 - p1, e2 = p0 - p2;
    // The triangle's plane: n = e0 x (p2 - p0) = -(e0 x e2).
    {
        const Vec3 n = e2.cross(e0);
        const double d0 = n.dot(p0), d1 = n.dot(p1), d2 = n.dot(p2);
        const double r =
            h.x() * std::abs(n.x()) + h.y() * std::abs(n.y()) + h.z() * std::abs(n.z());
        if (std::min({d0, d1, d2}) > r || std::max({d0, d1, d2}) < -r)
            return false;
    }
    // The nine edge x box-axis directions. X x e = (0, -e.z, e.y), Y x e = (e.z, 0, -e.x),
    // Z x e = (-e.y, e.x, 0): the sign of an axis does not matter.
    const std::array<const Vec3*, 3> edges = {&e0, &e1, &e2};
    for (const Vec3* ep : edges) {
        const Vec3& e = *ep;
        const double ax = std::abs(e.x()), ay = std::abs(e.y()), az = std::abs(e.z());
        // Axis X x e.
        {
            const double q0 = e.y() * p0.z() - e.z() * p0.y();
            const double q1 = e.y() * p1.z() - e.z() * p1.y();
            const double q2 = e.y() * p2.z() - e.z() * p2.y();
            const double r = h.y() * az + h.z() * ay;
            if (std::min({q0, q1, q2}) > r || std::max({q0, q1, q2}) < -r)
                return false;
        }
        // Axis Y x e.
        {
            const double q0 = e.z() * p0.x() - e.x() * p0.z();
            const double q1 = e.z() * p1.x() - e.x() * p1.z();
            const double q2 = e.z() * p2.x() - e.x() * p2.z();
            const double r = h.x() * az + h.z() * ax;
            if (std::min({q0, q1, q2}) > r || std::max({q0, q1, q2}) < -r)
                return false;
        }
        // Axis Z x e.
        {
            const double q0 = e.x() * p0.y() - e.y() * p0.x();
            const double q1 = e.x() * p1.y() - e.y() * p1.x();
            const double q2 = e.x() * p2.y() - e.y() * p2.x();
            const double r = h.x() * ay + h.y() * ax;
            if (std::min({q0, q1, q2}) > r || std::max({q0, q1, q2}) < -r)
                return false;
        }
    }
    return true;
}

std::string vecText(const Vec3& v) {
    return "(" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " +
           std::to_string(v.z()) + ")";
}

void requireFinite(const OrientedBox& box) {
    if (!box.frame.matrix().allFinite() || !box.half.allFinite())
        throw Error("box query: the box is not finite (centre " + vecText(box.frame.translation()) +
                    ", half extents " + vecText(box.half) + ")");
}

/// The query box in the forms the tests want, with a pad that keeps the tree's pruning
/// conservative against rounding: a node is skipped only when it is separated by more than the
/// pad, and taken as inside the box only when it is inside by more than the pad. The pad (1e-12
/// relative) is far above the rounding of the few operations involved (~1e-16 relative) and far
/// below any clearance; the triangles themselves are decided by overlapsLocal without it.
struct QueryBox {
    explicit QueryBox(const OrientedBox& box)
        : rt(box.frame.linear().transpose()), absR(box.frame.linear().cwiseAbs()),
          c(box.frame.translation()), h(box.half) {
        const double pad = 1e-12 * (c.cwiseAbs().maxCoeff() + h.sum());
        world = absR * h + Vec3::Constant(pad);
        hOut = h + Vec3::Constant(pad);
        hIn = h - Vec3::Constant(pad);
    }
    Vec3 toLocal(const Vec3& p) const { return rt * (p - c); }

    Mat3 rt;   ///< world to box axes
    Mat3 absR; ///< |R|: projection radii between the two frames
    Vec3 c, h;
    Vec3 world; ///< half extents of the box's world AABB, padded
    Vec3 hOut;  ///< h + pad
    Vec3 hIn;   ///< h - pad
};

} // namespace

bool triangleOverlapsBox(const Vec3& a, const Vec3& b, const Vec3& c, const OrientedBox& box) {
    requireFinite(box);
    if ((box.half.array() < 0).any())
        return false;
    const QueryBox q(box);
    return overlapsLocal(q.h, q.toLocal(a), q.toLocal(b), q.toLocal(c));
}

TriangleBoxIndex::TriangleBoxIndex(const TriMesh& mesh)
    : TriangleBoxIndex(mesh.vertices, mesh.faces) {}

TriangleBoxIndex::TriangleBoxIndex(const std::vector<Vec3>& vertices,
                                   const std::vector<Face>& faces) {
    const int nv = int(vertices.size());
    const int nf = int(faces.size());
    std::vector<Vec3> centroids(faces.size());
    for (int f = 0; f < nf; ++f) {
        for (int k = 0; k < 3; ++k) {
            const int v = faces[std::size_t(f)][std::size_t(k)];
            if (v < 0 || v >= nv)
                throw Error("box query index: face " + std::to_string(f) + " refers to vertex " +
                            std::to_string(v) + ", but the mesh has " + std::to_string(nv) +
                            " vertices");
            if (!vertices[std::size_t(v)].allFinite())
                throw Error("box query index: vertex " + std::to_string(v) + " (of face " +
                            std::to_string(f) + ") is not finite");
        }
        const Face& fc = faces[std::size_t(f)];
        centroids[std::size_t(f)] = (vertices[std::size_t(fc[0])] + vertices[std::size_t(fc[1])] +
                                     vertices[std::size_t(fc[2])]) /
                                    3.0;
    }
    if (nf == 0)
        return;
    // Triangles are copied in leaf order as the leaves are made; a balanced tree of leaves of at
    // most kLeafSize triangles has fewer than 2 * nf / (kLeafSize / 2) nodes.
    tris_.reserve(faces.size());
    faceOf_.reserve(faces.size());
    nodes_.reserve(std::size_t(4 * nf / kLeafSize + 2));
    std::vector<int> order(faces.size());
    for (int f = 0; f < nf; ++f)
        order[std::size_t(f)] = f;
    std::vector<Tri> byFace(faces.size());
    for (int f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k)
            byFace[std::size_t(f)].p[k] =
                vertices[std::size_t(faces[std::size_t(f)][std::size_t(k)])];
    build(order, byFace, centroids, 0, nf, 1);
}

int TriangleBoxIndex::build(std::vector<int>& order, const std::vector<Tri>& byFace,
                            const std::vector<Vec3>& centroids, int begin, int end, int level) {
    const int idx = int(nodes_.size());
    nodes_.push_back(Node{});
    depth_ = std::max(depth_, level);
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 hi = -lo;
    Vec3 clo = lo, chi = hi;
    for (int k = begin; k < end; ++k) {
        const int f = order[std::size_t(k)];
        for (const Vec3& p : byFace[std::size_t(f)].p) {
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
        }
        clo = clo.cwiseMin(centroids[std::size_t(f)]);
        chi = chi.cwiseMax(centroids[std::size_t(f)]);
    }
    {
        Node& n = nodes_[std::size_t(idx)];
        for (int i = 0; i < 3; ++i) {
            // Padded so that rounding of the centre and extent never shrinks the node below its
            // triangles' bounds.
            const double pad = 1e-12 * std::max(std::abs(lo[i]), std::abs(hi[i]));
            n.centre[i] = 0.5 * (lo[i] + hi[i]);
            n.extent[i] = 0.5 * (hi[i] - lo[i]) + pad;
        }
    }
    if (end - begin <= kLeafSize) {
        Node& n = nodes_[std::size_t(idx)];
        n.first = int(tris_.size());
        n.count = end - begin;
        for (int k = begin; k < end; ++k) {
            const int f = order[std::size_t(k)];
            tris_.push_back(byFace[std::size_t(f)]);
            faceOf_.push_back(f);
        }
        return idx;
    }
    // Median split along the centroids' longest axis: a balanced tree (depth log2 of the leaf
    // count) built in O(n log n); ties are broken by face index so the tree does not depend on
    // the standard library's selection algorithm.
    int axis = 0;
    const Vec3 ext = chi - clo;
    if (ext.y() > ext[axis])
        axis = 1;
    if (ext.z() > ext[axis])
        axis = 2;
    const int mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](int a, int b) {
                         const double ca = centroids[std::size_t(a)][axis];
                         const double cb = centroids[std::size_t(b)][axis];
                         return ca < cb || (ca == cb && a < b);
                     });
    build(order, byFace, centroids, begin, mid, level + 1); // = idx + 1
    const int right = build(order, byFace, centroids, mid, end, level + 1);
    Node& n = nodes_[std::size_t(idx)];
    n.first = right;
    n.count = 0;
    return idx;
}

template <class Hit>
bool TriangleBoxIndex::visit(const OrientedBox& box, bool firstOnly, Hit&& hit) const {
    requireFinite(box);
    if (nodes_.empty() || (box.half.array() < 0).any())
        return false;
    const QueryBox q(box);
    // The tree is balanced (depth <= 32 for any int count of triangles) and a pop pushes at
    // most two nodes, so the stack never holds more than depth + 1 entries.
    std::array<int, 64> stack;
    int top = 0;
    stack[std::size_t(top++)] = 0;
    bool any = false;
    while (top > 0) {
        const Node& n = nodes_[std::size_t(stack[std::size_t(--top)])];
        const Vec3 nc(n.centre[0], n.centre[1], n.centre[2]);
        const Vec3 ne(n.extent[0], n.extent[1], n.extent[2]);
        // The node against the box's world AABB, then against the box's own three face axes
        // (the node's projection radius on box axis i is sum_j |R_ji| ne_j). Both are separating
        // axes, so a node skipped here holds no triangle that touches the box.
        const Vec3 d = nc - q.c;
        if ((d.cwiseAbs().array() > (ne + q.world).array()).any())
            continue;
        const Vec3 t = q.rt * d;
        const Vec3 r = q.absR.transpose() * ne;
        if ((t.cwiseAbs().array() > (q.hOut + r).array()).any())
            continue;
        // A node wholly inside the box: each of its triangles lies in the box.
        if (firstOnly && ((t.cwiseAbs() + r).array() <= q.hIn.array()).all())
            return true;
        if (n.count == 0) {
            stack[std::size_t(top++)] = n.first;
            stack[std::size_t(top++)] = int(&n - nodes_.data()) + 1;
            continue;
        }
        for (int k = n.first; k < n.first + n.count; ++k) {
            const Tri& tri = tris_[std::size_t(k)];
            if (!overlapsLocal(q.h, q.toLocal(tri.p[0]), q.toLocal(tri.p[1]), q.toLocal(tri.p[2])))
                continue;
            if (firstOnly)
                return true;
            any = true;
            hit(faceOf_[std::size_t(k)]);
        }
    }
    return any;
}

bool TriangleBoxIndex::overlaps(const OrientedBox& box) const {
    return visit(box, true, [](int) {});
}

int TriangleBoxIndex::countOverlapping(const OrientedBox& box) const {
    int count = 0;
    visit(box, false, [&](int) { ++count; });
    return count;
}

void TriangleBoxIndex::forEachOverlapping(const OrientedBox& box,
                                          const std::function<void(int)>& f) const {
    visit(box, false, [&](int face) { f(face); });
}

} // namespace gf
