// Shared pieces of the wrench-space solvers of core/grasp (internal): the 6-D dimensions, the
// fixed regular simplex used by the force-closure margin, and the Qhull reference that the
// solvers fall back on when one of their checks fails.
#pragma once

#include "core/grasp/Wrench.h"

#include <array>
#include <limits>
#include <vector>

namespace gf::wrench {

constexpr int kDim = 6;
constexpr int kRows = kDim + 1; // LP rows: the six wrench coordinates and sum(weights) = 1
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Vertices of the regular 6-simplex inscribed in the unit sphere: e_1 ... e_6 and t (1, ..., 1)
/// with t = (1 - sqrt 7) / 6 (all seven pairwise sqrt 2 apart), centred and normalized. Built
/// once, by the same operations on every run and thread: the orientation never changes.
const std::array<Wrench, kRows>& simplexVertices();

/// The force-closure margin from the Qhull hull's facets (forceClosureMargin()'s fallback when
/// an LP certificate fails): the smallest distance from the origin to the hull boundary along
/// the simplexVertices() directions; 0 when the origin is not strictly inside.
double hullMargin(const std::vector<Wrench>& wrenches);

} // namespace gf::wrench
