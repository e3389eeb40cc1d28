// The candidate cap (docs/DESIGN.md 3.3) on bare centres and axes, so the selection can pick a
// subset before it builds full GraspCandidate records.
#pragma once

#include "core/common/Types.h"

#include <vector>

namespace gf {

/// Farthest-point subset of n items under d(i, j) = |c_i - c_j| + length (1 - |a_i . a_j|)
/// (axes are lines: a and -a are the same grasp axis). Starts from the item nearest the centroid
/// of the centres; each step adds the item farthest from the chosen set. Ties break by the
/// smaller index. O(size x n). Returns indices in selection order (all of them when n >= size).
std::vector<int> farthestPointSubset(const std::vector<Vec3>& centers,
                                     const std::vector<Vec3>& axes, int n, double length);

} // namespace gf
