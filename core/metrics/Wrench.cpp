// Grasp wrench space: linearized friction cones, contact wrenches, Ferrari-Canny L1 quality via
// Qhull (reentrant libqhull_r, one qhT per call, so it is thread-safe), and the closed-form
// two-contact force-closure test of Nguyen (1988).
#include "core/metrics/Wrench.h"

#include <libqhull_r/qhull_ra.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace gf {
namespace {

// Qhull reports errors and warnings to a FILE*; a null errfile means stderr. The engine must not
// print, so everything goes to /dev/null (opened once; glibc locks FILE streams, so sharing it
// between threads is safe).
FILE* qhullSink() {
    static FILE* sink = std::fopen("/dev/null", "w");
    return sink;
}

// Angle-free form of "angle(a, b) <= alpha" for unit vectors: a.b >= cos(alpha).
double cosAtanMu(double mu) {
    return 1.0 / std::sqrt(1.0 + std::max(0.0, mu) * std::max(0.0, mu));
}

} // namespace

std::vector<Vec3> frictionConeEdges(const Vec3& inward, double mu, int edges) {
    std::vector<Vec3> out;
    if (edges <= 0)
        return out;
    const Vec3 n = inward.normalized();
    const Vec3 u = anyPerpendicular(n);
    const Vec3 v = n.cross(u);
    out.reserve(std::size_t(edges));
    for (int k = 0; k < edges; ++k) {
        const double t = 2.0 * kPi * double(k) / double(edges);
        out.push_back((n + mu * (std::cos(t) * u + std::sin(t) * v)).normalized());
    }
    return out;
}

std::vector<Wrench> contactWrenches(const std::vector<Vec3>& contacts,
                                    const std::vector<Vec3>& inwardNormals, double mu, int edges,
                                    const Vec3& com, double length) {
    std::vector<Wrench> out;
    const double invL = length > 0 ? 1.0 / length : 1.0;
    const std::size_t n = std::min(contacts.size(), inwardNormals.size());
    out.reserve(n * std::size_t(std::max(0, edges)));
    for (std::size_t c = 0; c < n; ++c) {
        const Vec3 r = contacts[c] - com;
        for (const Vec3& f : frictionConeEdges(inwardNormals[c], mu, edges)) {
            Wrench w;
            w.head<3>() = f;
            w.tail<3>() = r.cross(f) * invL;
            out.push_back(w);
        }
    }
    return out;
}

std::vector<Wrench> softFingerWrenches(const std::vector<Vec3>& contacts,
                                       const std::vector<Vec3>& inwardNormals, double mu, int edges,
                                       const Vec3& com, double length, double torsional) {
    std::vector<Wrench> out = contactWrenches(contacts, inwardNormals, mu, edges, com, length);
    if (torsional <= 0)
        return out;
    const double invL = length > 0 ? 1.0 / length : 1.0;
    const std::size_t n = std::min(contacts.size(), inwardNormals.size());
    for (std::size_t c = 0; c < n; ++c) {
        const Vec3 m = inwardNormals[c].normalized() * (torsional * invL);
        for (double s : {1.0, -1.0}) {
            Wrench w = Wrench::Zero();
            w.tail<3>() = s * m;
            out.push_back(w);
        }
    }
    return out;
}

namespace {

/// Hull of `n` 6-D points with the given Qhull options; returns Qhull's exit code and, on
/// success, the smallest distance from the origin to a facet hyperplane (negative or 0 when the
/// origin is not strictly inside).
int hullInradius(std::vector<coordT>& pts, int n, const char* options, double& eps) {
    FILE* sink = qhullSink();
    qhT qhStorage;
    qhT* qh = &qhStorage;
    qh_zero(qh, sink);
    char cmd[64];
    std::snprintf(cmd, sizeof cmd, "%s", options);
    const int exitcode = qh_new_qhull(qh, 6, n, pts.data(), False, cmd, nullptr, sink);
    eps = std::numeric_limits<double>::infinity();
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
        }
    }
    qh_freeqhull(qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh, &curlong, &totlong);
    return exitcode;
}

} // namespace

double epsilonQuality(const std::vector<Wrench>& wrenches) {
    constexpr int dim = 6;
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

// The normals here are inward (the direction each finger pushes). A squeeze grasp pushes both
// contacts toward each other, an expand grasp pushes them apart; both are force closure when the
// line p1p2 lies in both friction cones (Nguyen 1988). The sign of n1 . (p2 - p1) tells which.
bool twoContactForceClosure(const Vec3& p1, const Vec3& n1, const Vec3& p2, const Vec3& n2,
                            double mu) {
    const Vec3 d = p2 - p1;
    const double len = d.norm();
    if (!(len > 0) || mu < 0)
        return false;
    const Vec3 u = d / len;
    const Vec3 a = n1.normalized(), b = n2.normalized();
    const double s = a.dot(u) >= 0 ? 1.0 : -1.0;
    const double c = cosAtanMu(mu);
    // Tiny tolerance so that a contact exactly on the cone boundary (e.g. mu = tan of the
    // constructed angle) counts as inside.
    constexpr double tol = 1e-12;
    return a.dot(s * u) >= c - tol && b.dot(-s * u) >= c - tol;
}

double twoContactMinFriction(const Vec3& p1, const Vec3& n1, const Vec3& p2, const Vec3& n2) {
    const Vec3 d = p2 - p1;
    const double len = d.norm();
    const double inf = std::numeric_limits<double>::infinity();
    if (!(len > 0))
        return inf;
    const Vec3 u = d / len;
    const Vec3 a = n1.normalized(), b = n2.normalized();
    const double s = a.dot(u) >= 0 ? 1.0 : -1.0;
    const double ca = a.dot(s * u), cb = b.dot(-s * u);
    const double c = std::min(ca, cb); // cosine of the larger axis angle
    if (!(c > 0))
        return inf; // the normals do not push against each other along the axis
    const double sn = std::sqrt(std::max(0.0, 1.0 - c * c));
    return sn / c; // tan(angle)
}

} // namespace gf
