// Exact overlap of oriented boxes with a triangle mesh: the conservative collision check of a
// gripper body. Every part of a gripper body sweeps a box (a finger translated along one of its
// axes while closing, a part extended back along the approach), so "does this box touch the
// surface?" answered exactly replaces a sampled grid of rays, through which thin features slip.
//
// The query is about the SURFACE: a box strictly inside a closed mesh touches no triangle and
// does not overlap it. Callers that must also reject a box buried inside the object check a point
// of the box for containment separately.
//
// Precision: the test is the separating-axis theorem evaluated in double precision in the box's
// frame, exact up to rounding (about 1e-12 relative to the coordinates' magnitude). Boxes are
// closed, so touching counts as overlap; callers shrink a box by their clearance before asking,
// which makes touching a matter of that tolerance rather than of rounding.
#pragma once

#include "core/common/Types.h"
#include "core/mesh/Mesh.h"

#include <functional>
#include <vector>

namespace gf {

/// A box centred at frame.translation(), with axes the columns of frame.linear() (orthonormal)
/// and half extents `half` along them. A box with a negative half extent is empty.
struct OrientedBox {
    Isometry frame = Isometry::Identity();
    Vec3 half = Vec3::Zero();
};

/// True iff the closed box and the closed triangle (a, b, c) share a point. Exact separating-axis
/// test (Akenine-Moeller, "Fast 3D Triangle-Box Overlap Testing", JGT 6(1), 2001): the 3 box
/// axes, the triangle's normal and the 9 cross products of its edges with the box axes, in the
/// box's frame. Degenerate triangles (segments, points) are handled: their zero axes never
/// separate and the remaining ones are exactly those of a segment or point against a box.
/// Throws Error when the box is not finite.
bool triangleOverlapsBox(const Vec3& a, const Vec3& b, const Vec3& c, const OrientedBox& box);

/// A static bounding volume hierarchy over a mesh's triangles for box queries. Built once per
/// mesh in O(n log n) (median split of the centroids along the longest axis, leaves of at most
/// kLeafSize triangles, nodes in one flat array); it owns copies of the triangles, so the mesh
/// need not outlive it. Queries are const and thread-safe.
class TriangleBoxIndex {
public:
    static constexpr int kLeafSize = 4;

    TriangleBoxIndex() = default;
    /// Throws Error when a face refers to a vertex that does not exist or a vertex is not
    /// finite. Faces of any shape (degenerate ones included) are kept.
    TriangleBoxIndex(const std::vector<Vec3>& vertices, const std::vector<Face>& faces);
    explicit TriangleBoxIndex(const TriMesh& mesh);

    /// True iff some triangle intersects the closed box; stops at the first one found. Throws
    /// Error when the box is not finite.
    bool overlaps(const OrientedBox& box) const;
    /// Number of triangles that intersect the closed box.
    int countOverlapping(const OrientedBox& box) const;
    /// Calls f(face index) for every triangle that intersects the closed box (tree order).
    void forEachOverlapping(const OrientedBox& box, const std::function<void(int)>& f) const;

    int triangleCount() const { return int(faceOf_.size()); }
    int nodeCount() const { return int(nodes_.size()); }
    /// Levels of the tree (1 for a single leaf, 0 when empty).
    int depth() const { return depth_; }

private:
    /// An axis-aligned box as centre and half extents (the form the box tests want). Inner node:
    /// count == 0, its children are this node + 1 and `first`. Leaf: triangles [first,
    /// first + count) of tris_.
    struct Node {
        double centre[3];
        double extent[3];
        int first;
        int count;
    };
    struct Tri {
        Vec3 p[3];
    };

    template <class Hit> bool visit(const OrientedBox& box, bool firstOnly, Hit&& hit) const;
    int build(std::vector<int>& order, const std::vector<Tri>& byFace,
              const std::vector<Vec3>& centroids, int begin, int end, int level);

    std::vector<Node> nodes_;
    std::vector<Tri> tris_;   ///< triangles in leaf order
    std::vector<int> faceOf_; ///< face index of each entry of tris_
    int depth_ = 0;
};

} // namespace gf
