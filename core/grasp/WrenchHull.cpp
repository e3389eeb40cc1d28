// The Qhull reference of the wrench-space qualities: epsilonQualityHull() builds the whole 6-D
// convex hull (reentrant libqhull_r, one qhT per call, so it is thread-safe). The hull-free
// solvers (ClosureLp, NearestFacetSearch) fall back on it when one of their checks fails.
#include "core/grasp/Wrench.h"
#include "internal/WrenchSpace.h"

#include <libqhull_r/qhull_ra.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace gf {
namespace wrench {
namespace {

// Qhull reports errors and warnings to a FILE*; a null errfile means stderr. The engine must not
// print, so everything goes to /dev/null (opened once; glibc locks FILE streams, so sharing it
// between threads is safe).
FILE* qhullSink() {
    static FILE* sink = std::fopen("/dev/null", "w");
    return sink;
}

/// Hull of `n` 6-D points with the given Qhull options; returns Qhull's exit code and, on
/// success, the smallest distance from the origin to a facet hyperplane (negative or 0 when the
/// origin is not strictly inside). With `rays`, also the distance from the origin to the hull
/// boundary along each simplexVertices() direction (when the origin is strictly inside).
int hullInradius(std::vector<coordT>& pts, int n, const char* options, double& eps,
                 std::array<double, kRows>* rays = nullptr) {
    FILE* sink = qhullSink();
    qhT qhStorage;
    qhT* qh = &qhStorage;
    qh_zero(qh, sink);
    char cmd[64];
    std::snprintf(cmd, sizeof cmd, "%s", options);
    const int exitcode = qh_new_qhull(qh, 6, n, pts.data(), False, cmd, nullptr, sink);
    eps = std::numeric_limits<double>::infinity();
    if (rays)
        rays->fill(std::numeric_limits<double>::infinity());
    if (exitcode == 0) {
        // Facet hyperplanes: normal . x + offset = 0 with outward unit normals; interior points
        // have negative distance, so the origin's distance to a facet is -offset.
        facetT* facet;
        FORALLfacets {
            const double off = facet->offset;
            if (!(off < 0)) { // origin on or outside this facet (or NaN): no force closure
                eps = 0;
                break;
            }
            eps = std::min(eps, -off);
            if (rays)
                for (int j = 0; j < kRows; ++j) {
                    double nv = 0;
                    for (int k = 0; k < kDim; ++k)
                        nv += facet->normal[k] * simplexVertices()[std::size_t(j)][k];
                    if (nv > 0) // the ray t v_j leaves through this facet at t = -off / nv
                        (*rays)[std::size_t(j)] = std::min((*rays)[std::size_t(j)], -off / nv);
                }
        }
    }
    qh_freeqhull(qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh, &curlong, &totlong);
    return exitcode;
}

} // namespace

double hullMargin(const std::vector<Wrench>& wrenches) {
    const int n = int(wrenches.size());
    std::vector<coordT> pts(std::size_t(n) * kDim);
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < kDim; ++k)
            pts[std::size_t(i) * kDim + std::size_t(k)] = wrenches[std::size_t(i)][k];
    double eps = 0;
    std::array<double, kRows> rays{};
    int exitcode = hullInradius(pts, n, "qhull Q0", eps, &rays);
    if (exitcode != 0 && exitcode != qh_ERRsingular)
        exitcode = hullInradius(pts, n, "qhull Qt", eps, &rays);
    if (exitcode != 0 || !(eps > 0) || !std::isfinite(eps))
        return 0.0;
    double margin = kInf;
    for (double r : rays)
        margin = std::min(margin, r);
    return std::isfinite(margin) ? margin : 0.0;
}

} // namespace wrench

using namespace wrench;

double epsilonQualityHull(const std::vector<Wrench>& wrenches) {
    constexpr int dim = kDim;
    const int n = int(wrenches.size());
    if (n < dim + 1)
        return 0.0; // a 6-D hull needs at least 7 points
    for (const Wrench& w : wrenches)
        if (!w.allFinite())
            return 0.0;
    std::vector<coordT> pts(std::size_t(n) * dim);
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < dim; ++k)
            pts[std::size_t(i) * dim + std::size_t(k)] = wrenches[std::size_t(i)][k];

    // Q0 (no pre-merging of coplanar facets) is 10-15x faster than Qhull's 6-D default on these
    // small, very symmetric point sets and gives the same facets; when it hits a precision
    // problem, fall back to the default merging ("Qt": triangulated output). A flat input
    // (qh_ERRsingular: fewer than 6 dimensions) fails either way and means epsilon 0.
    double eps = 0;
    int exitcode = hullInradius(pts, n, "qhull Q0", eps);
    if (exitcode != 0 && exitcode != qh_ERRsingular)
        exitcode = hullInradius(pts, n, "qhull Qt", eps);
    if (exitcode != 0 || !std::isfinite(eps))
        return 0.0;
    // Below round-off the origin is on the boundary: report exactly 0.
    return eps < 1e-12 ? 0.0 : eps;
}

} // namespace gf
