// Private helpers of the mesh stage (not part of the public API; include only from core/mesh).
#pragma once

#include "core/common/Types.h"

#include <vector>

namespace gf::detail {

/// Number of pairs of faces that intersect other than along their shared vertices or edge
/// (CGAL exact predicates on a triangle soup, so non-manifold input is fine). Returns -1 when
/// the test could not be run (e.g. CGAL threw). Faces must reference valid vertices and be
/// non-degenerate after welding.
int countSelfIntersections(const std::vector<Vec3>& vertices, const std::vector<Face>& faces);

} // namespace gf::detail
