// Grasp wrench space: linearized friction cones, contact wrenches, the hull-free force-closure
// test and margin (internal/ClosureLp.h: a small dense simplex LP solver with checked
// certificates), the Ferrari-Canny L1 quality by a nearest-facet search
// (internal/NearestFacetSearch.h: an expanding polytope started from that LP's simplex), and the
// closed-form two-contact force-closure test of Nguyen (1988). Qhull's full hull is the
// reference and fallback (WrenchHull.cpp). All scratch memory is per thread; results depend on
// the input only.
#include "core/grasp/Wrench.h"
#include "internal/ClosureLp.h"
#include "internal/NearestFacetSearch.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace gf {
namespace {

// Angle-free form of "angle(a, b) <= alpha" for unit vectors: a.b >= cos(alpha).
double cosAtanMu(double mu) {
    return 1.0 / std::sqrt(1.0 + std::max(0.0, mu) * std::max(0.0, mu));
}

} // namespace

std::vector<Vec3> frictionConeEdges(const Vec3& inward, double mu, int edges,
                                    const Vec3& tangentRef) {
    std::vector<Vec3> out;
    if (edges <= 0)
        return out;
    const Vec3 n = inward.normalized();
    const Vec3 t = tangentRef - n * n.dot(tangentRef);
    const double refNorm = tangentRef.norm();
    const Vec3 u =
        refNorm > 0 && t.norm() > 1e-6 * refNorm ? Vec3(t.normalized()) : anyPerpendicular(n);
    const Vec3 v = n.cross(u);
    // cos / sin of the edge angles, computed once per thread and edge count (the same values as
    // computing them each time; robust_force_closure asks for them millions of times).
    static thread_local std::vector<std::array<double, 2>> trig;
    if (int(trig.size()) != edges) {
        trig.resize(std::size_t(edges));
        for (int k = 0; k < edges; ++k) {
            const double t = 2.0 * kPi * double(k) / double(edges);
            trig[std::size_t(k)] = {std::cos(t), std::sin(t)};
        }
    }
    out.reserve(std::size_t(edges));
    for (const auto& [c, s] : trig)
        out.push_back((n + mu * (c * u + s * v)).normalized());
    return out;
}

std::vector<Wrench> contactWrenches(const std::vector<Vec3>& contacts,
                                    const std::vector<Vec3>& inwardNormals, double mu, int edges,
                                    const Vec3& com, double length, const Vec3& tangentRef) {
    std::vector<Wrench> out;
    const double invL = length > 0 ? 1.0 / length : 1.0;
    const std::size_t n = std::min(contacts.size(), inwardNormals.size());
    out.reserve(n * std::size_t(std::max(0, edges)));
    for (std::size_t c = 0; c < n; ++c) {
        const Vec3 r = contacts[c] - com;
        for (const Vec3& f : frictionConeEdges(inwardNormals[c], mu, edges, tangentRef)) {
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
                                       const Vec3& com, double length, double torsional,
                                       const Vec3& tangentRef) {
    std::vector<Wrench> out =
        contactWrenches(contacts, inwardNormals, mu, edges, com, length, tangentRef);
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

namespace wrench {

const std::array<Wrench, kRows>& simplexVertices() {
    static const std::array<Wrench, kRows> vertices = [] {
        std::array<Wrench, kRows> p;
        for (int k = 0; k < kDim; ++k)
            p[std::size_t(k)] = Wrench::Unit(k);
        p[kDim] = Wrench::Constant((1.0 - std::sqrt(7.0)) / 6.0);
        Wrench g = Wrench::Zero();
        for (const Wrench& x : p)
            g += x;
        g /= double(kRows);
        for (Wrench& x : p)
            x = (x - g).normalized();
        return p;
    }();
    return vertices;
}

} // namespace wrench

namespace {

using namespace wrench;

bool usable(const std::vector<Wrench>& wrenches) {
    if (wrenches.size() < std::size_t(kRows)) // a 6-D hull needs at least 7 points
        return false;
    for (const Wrench& w : wrenches)
        if (!w.allFinite())
            return false;
    return true;
}

/// One LP object per thread, reused so that its buffers are allocated once. (No caller holds it
/// across a call of another: the Qhull fallbacks do not use it.)
ClosureLp& scratchLp() {
    static thread_local ClosureLp lp;
    return lp;
}

/// Margin of the scaled wrenches, stopping each ray at `stop` (kInf: the exact margin), in
/// scaled units; negative when a certificate failed.
double lpMargin(ClosureLp& lp, double stop) {
    // "Not inside" claims a margin of at most stop (decision) or 0 (exact value).
    switch (lp.phase1(std::isfinite(stop) ? stop : 0.0)) {
    case ClosureLp::Origin::NotInside:
        return 0.0;
    case ClosureLp::Origin::Unknown:
        return -1.0;
    case ClosureLp::Origin::Inside:
        break;
    }
    // Most closure tests end here: the phase-1 simplex alone already holds the margin.
    double margin = kInf;
    if (std::isfinite(stop) && lp.simplexMargin(margin) && margin > stop)
        return margin;
    margin = kInf;
    for (int j = 0; j < kRows; ++j) {
        double r = 0;
        switch (lp.ray(j, stop, r)) {
        case ClosureLp::Ray::Unknown:
            return -1.0;
        case ClosureLp::Ray::AtMost:
            if (std::isfinite(stop))
                return std::max(0.0, r); // at most stop: the answer is decided
            margin = std::min(margin, std::max(0.0, r));
            break;
        case ClosureLp::Ray::Above:
            margin = std::min(margin, r);
            break;
        }
    }
    return margin;
}

} // namespace

double forceClosureMargin(const std::vector<Wrench>& wrenches, bool* usedHull) {
    if (usedHull)
        *usedHull = false;
    if (!usable(wrenches))
        return 0.0;
    ClosureLp& lp = scratchLp();
    lp.reset(wrenches);
    if (!(lp.scale() > 0))
        return 0.0;
    const double m = lpMargin(lp, kInf);
    if (m >= 0) // below the certificates' resolution the origin is on the boundary: exactly 0
        return m > kCertTol ? m * lp.scale() : 0.0;
    if (usedHull)
        *usedHull = true;
    return hullMargin(wrenches);
}

bool wrenchForceClosure(const std::vector<Wrench>& wrenches, bool* usedHull) {
    if (usedHull)
        *usedHull = false;
    if (!usable(wrenches))
        return false;
    ClosureLp& lp = scratchLp();
    lp.reset(wrenches);
    if (!(lp.scale() > 0))
        return false;
    const double m = lpMargin(lp, kForceClosureTolerance);
    if (m >= 0)
        return m > kForceClosureTolerance;
    if (usedHull)
        *usedHull = true;
    return hullMargin(wrenches) > kForceClosureTolerance * lp.scale();
}

double epsilonQuality(const std::vector<Wrench>& wrenches, bool* usedHull) {
    if (usedHull)
        *usedHull = false;
    if (!usable(wrenches))
        return 0.0;
    ClosureLp& lp = scratchLp();
    lp.reset(wrenches);
    if (!(lp.scale() > 0))
        return 0.0;
    // Scratch reused by each thread: no allocation after the first calls.
    static thread_local NearestFacetSearch search;
    double eps = 0;
    switch (lp.phase1(0.0)) {
    case ClosureLp::Origin::NotInside: // outside, or on the boundary up to kCertTol
        return 0.0;
    case ClosureLp::Origin::Inside:
        if (search.run(lp.scaled(), lp.originSimplex(), eps)) {
            eps *= lp.scale();
            // Below round-off the origin is on the boundary: exactly 0 (as epsilonQualityHull).
            return eps < 1e-12 ? 0.0 : eps;
        }
        break;
    case ClosureLp::Origin::Unknown:
        break;
    }
    if (usedHull)
        *usedHull = true;
    return epsilonQualityHull(wrenches);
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

bool pointContactForceClosure(const std::vector<Vec3>& contacts,
                              const std::vector<Vec3>& inwardNormals, double mu, int edges,
                              const Vec3& com, double length, const Vec3& tangentRef) {
    if (contacts.size() < 2 || inwardNormals.size() != contacts.size())
        return false;
    if (contacts.size() == 2)
        return twoContactForceClosure(contacts[0], inwardNormals[0], contacts[1], inwardNormals[1],
                                      mu);
    // Exact LP test (no hull): the origin strictly inside the convex hull of the wrenches, up to
    // kForceClosureTolerance (Wrench.h).
    return wrenchForceClosure(
        contactWrenches(contacts, inwardNormals, mu, edges, com, length, tangentRef));
}

} // namespace gf
