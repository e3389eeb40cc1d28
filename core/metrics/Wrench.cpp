// Grasp wrench space: linearized friction cones, contact wrenches, the hull-free force-closure test
// (a small dense simplex LP solver with checked certificates), the Ferrari-Canny L1 quality by a
// nearest-facet search (an expanding polytope started from that LP's simplex), Qhull's full hull
// as its reference and fallback (reentrant libqhull_r, one qhT per call, so it is thread-safe),
// and the closed-form two-contact force-closure test of Nguyen (1988). All scratch memory is
// per thread; results depend on the input only.
#include "core/metrics/Wrench.h"

#include <Eigen/LU>
#include <libqhull_r/qhull_ra.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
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

constexpr int kDim = 6;
constexpr int kRows = kDim + 1; // LP rows: the six wrench coordinates and sum(weights) = 1

/// Vertices of the regular 6-simplex inscribed in the unit sphere: e_1 ... e_6 and t (1, ..., 1)
/// with t = (1 - sqrt 7) / 6 (all seven pairwise sqrt 2 apart), centred and normalized. Built
/// once, by the same operations on every run and thread: the orientation never changes.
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

namespace {

// ---- Hull-free force closure ---------------------------------------------------------------
//
// The origin is strictly inside conv(W) iff a small simplex around it is. With S = the regular
// simplex of simplexVertices() (circumradius 1), the margin r* = max { r : r S in conv(W) } =
// min_j r_j, r_j = max { r : r v_j in conv(W) }, each a linear program in the weights lambda of
// the wrenches:
//   max r  s.t.  sum_i lambda_i w_i - r v_j = 0,  sum_i lambda_i = 1,  lambda >= 0, r >= 0.
// A phase-1 LP first finds a basis with r = 0 (the origin as a convex combination of 7 wrenches;
// none exists when the origin is outside the hull), shared by all seven rays; each ray then
// starts from it with r entering. Dense tableau, 7 rows, n + 9 columns; Dantzig's rule with
// Bland's rule after a few degenerate steps, so it always terminates.
//
// Tolerances are relative: the wrenches are scaled to a largest norm of 1 first.
constexpr double kPivotTol = 1e-9; // smallest pivot element accepted in a ratio test
constexpr double kCostTol = 1e-11; // reduced costs up to this count as optimal
constexpr double kFeasTol = 1e-12; // largest phase-1 residual of a feasible system
// Residual allowed in a checked certificate: 1% of kForceClosureTolerance.
constexpr double kCertTol = 1e-11;
constexpr double kInf = std::numeric_limits<double>::infinity();

class ClosureLp {
public:
    /// Scaled copy of the wrenches (largest norm 1; `scale` is that norm). The object is reused
    /// (scratchLp()), so its buffers are allocated only once per thread.
    void reset(const std::vector<Wrench>& w) {
        n_ = int(w.size());
        stride_ = n_ + kRows + 2;
        w_ = w;
        scale_ = 0;
        for (const Wrench& x : w_)
            scale_ = std::max(scale_, x.norm());
        if (scale_ > 0)
            for (Wrench& x : w_)
                x /= scale_;
    }

    double scale() const { return scale_; }

    enum class Origin { Inside, NotInside, Unknown };

    /// Phase 1: is the origin a convex combination of the wrenches, with a full-dimensional
    /// hull? NotInside only with a checked hyperplane (certifiedBelow()) showing that the margin
    /// is at most `stop` (a separating hyperplane, or the hyperplane a flat hull lies in);
    /// Unknown when no answer could be checked.
    Origin phase1(double stop) {
        base_.assign(std::size_t(kRows + 1) * std::size_t(stride_), 0.0);
        double* t = base_.data();
        for (int i = 0; i < n_; ++i) {
            for (int k = 0; k < kDim; ++k)
                t[k * stride_ + i] = w_[std::size_t(i)][k];
            t[kDim * stride_ + i] = 1.0;
        }
        for (int k = 0; k < kRows; ++k) {
            t[k * stride_ + artCol(k)] = 1.0;
            baseBasis_[std::size_t(k)] = artCol(k);
        }
        t[kDim * stride_ + rhsCol()] = 1.0;
        // Phase-1 objective max -sum(artificials): reduced costs are the column sums of the
        // lambda columns; the last entry (minus the objective) is the residual sum(b) = 1.
        double* d = t + kRows * stride_;
        for (int i = 0; i < n_; ++i)
            for (int k = 0; k < kRows; ++k)
                d[i] += t[k * stride_ + i];
        d[rhsCol()] = 1.0;
        const Status st = run(base_, baseBasis_, n_, kInf);
        if (st != Status::Optimal)
            return Origin::Unknown;
        if (d[rhsCol()] > kFeasTol) {
            // Infeasible: the phase-1 duals y = -1 - d_art give (u, y0) with u . w_i >= -y0 > 0
            // for every wrench: h = -u separates the origin from the hull.
            Wrench h;
            for (int k = 0; k < kDim; ++k)
                h[k] = 1.0 + d[artCol(k)];
            return certifiedBelow(h, stop) ? Origin::NotInside : Origin::Unknown;
        }
        // Drive artificials (at level ~0) out of the basis. A row without a usable lambda entry
        // is a linear dependency of the rows of [W; 1]: the wrenches lie in a hyperplane.
        for (int r = 0; r < kRows; ++r) {
            if (baseBasis_[std::size_t(r)] < artCol(0))
                continue;
            double* row = t + r * stride_;
            // Its level is at most kFeasTol: set it to 0 (a perturbation of b that the
            // certificates of the rays check against the real data).
            row[rhsCol()] = 0.0;
            int best = -1;
            double big = kPivotTol;
            for (int i = 0; i < n_; ++i)
                if (std::abs(row[i]) > big) {
                    big = std::abs(row[i]);
                    best = i;
                }
            if (best < 0) {
                // That row of B^-1 is (u, y0) with u . w_i + y0 ~ 0 for all i: the hull is flat.
                Wrench u;
                for (int k = 0; k < kDim; ++k)
                    u[k] = row[artCol(k)];
                return certifiedBelow(u, stop) || certifiedBelow(-u, stop) ? Origin::NotInside
                                                                           : Origin::Unknown;
            }
            pivot(base_, baseBasis_, r, best);
        }
        for (int r = 0; r < kRows; ++r) {
            double& x = t[r * stride_ + rhsCol()];
            if (x < -kFeasTol)
                return Origin::Unknown;
            x = std::max(0.0, x);
        }
        return Origin::Inside;
    }

    /// The phase-1 basis: seven affinely independent wrenches whose simplex holds the origin
    /// (after phase1() returned Inside).
    const std::array<int, kRows>& originSimplex() const { return baseBasis_; }
    /// The scaled wrenches.
    const std::vector<Wrench>& scaled() const { return w_; }

    /// The margin of the phase-1 simplex T itself (a lower bound of the hull's, T being inside
    /// the hull): the largest r with r v_j in T for every j, from the barycentric coordinates
    /// of the origin (lambda, the phase-1 solution) and of the directions (beta_j = B^-1 (v_j,
    /// 0), B^-1 from the artificial columns): r_j = min lambda_i / -beta_ji over beta_ji < 0.
    /// Every r_j v_j is checked as a convex combination of the original wrenches; false when a
    /// check fails (then the ray LPs decide).
    bool simplexMargin(double& margin) const {
        const double* t = base_.data();
        std::array<double, kRows> lambda{};
        for (int i = 0; i < kRows; ++i)
            lambda[std::size_t(i)] = t[i * stride_ + rhsCol()];
        margin = kInf;
        for (const Wrench& v : simplexVertices()) {
            std::array<double, kRows> beta{};
            double r = kInf;
            for (int i = 0; i < kRows; ++i) {
                const double* row = t + i * stride_;
                double b = 0;
                for (int k = 0; k < kDim; ++k)
                    b += row[artCol(k)] * v[k];
                beta[std::size_t(i)] = b;
                if (b < 0)
                    r = std::min(r, lambda[std::size_t(i)] / -b);
            }
            if (!std::isfinite(r))
                return false;
            Wrench q = Wrench::Zero();
            double total = 0;
            for (int i = 0; i < kRows; ++i) {
                const double mu = std::max(0.0, lambda[std::size_t(i)] + r * beta[std::size_t(i)]);
                q += mu * w_[std::size_t(baseBasis_[std::size_t(i)])];
                total += mu;
            }
            if (!(std::abs(total - 1.0) < 1e-6) ||
                !((q / total - r * v).lpNorm<Eigen::Infinity>() <= kCertTol + 1e-8 * r))
                return false;
            margin = std::min(margin, r);
        }
        return true;
    }

    enum class Ray { Above, AtMost, Unknown };

    /// Ray j from the phase-1 basis: Above when r_j > stop (checked convex combination of
    /// r v_j, `value` a certified lower bound), AtMost when r_j <= stop (checked hyperplane,
    /// `value` the LP optimum). Call after phase1() returned Inside.
    Ray ray(int j, double stop, double& value) {
        const Wrench& v = simplexVertices()[std::size_t(j)];
        work_ = base_;
        basis_ = baseBasis_;
        double* t = work_.data();
        // Column of r: B^-1 (-v, 0); B^-1 sits in the artificial columns.
        for (int r = 0; r < kRows; ++r) {
            const double* row = t + r * stride_;
            double a = 0;
            for (int k = 0; k < kDim; ++k)
                a -= row[artCol(k)] * v[k];
            t[r * stride_ + n_] = a;
        }
        // Phase-2 objective max r: every basic variable costs 0, so the reduced costs are 0
        // except for r.
        double* d = t + kRows * stride_;
        std::fill(d, d + stride_, 0.0);
        d[n_] = 1.0;
        const Status st = run(work_, basis_, n_ + 1, stop);
        value = -d[rhsCol()];
        if (st == Status::Reached)
            return checkedCombination(v, value) ? Ray::Above : Ray::Unknown;
        if (st != Status::Optimal)
            return Ray::Unknown; // unbounded (impossible for a bounded hull) or no termination
        // Optimal (so value <= stop): the duals y = -d_art give h = -(y_1..y_6) with
        // h . w_i <= r_j for all i and h . v_j >= 1, an upper bound; the basis itself is the
        // lower bound (checked when the exact value is wanted).
        Wrench h;
        for (int k = 0; k < kDim; ++k)
            h[k] = d[artCol(k)];
        if (!certifiedBelow(h, std::max(0.0, value)))
            return Ray::Unknown;
        if (!std::isfinite(stop) && !checkedCombination(v, value))
            return Ray::Unknown;
        return Ray::AtMost;
    }

private:
    enum class Status { Optimal, Reached, Unbounded, Stalled };

    int artCol(int k) const { return n_ + 1 + k; }
    int rhsCol() const { return stride_ - 1; }

    void pivot(std::vector<double>& tab, std::array<int, kRows>& basis, int r, int c) const {
        double* t = tab.data();
        double* pr = t + r * stride_;
        const double inv = 1.0 / pr[c];
        for (int j = 0; j < stride_; ++j)
            pr[j] *= inv;
        pr[c] = 1.0;
        for (int i = 0; i <= kRows; ++i) {
            if (i == r)
                continue;
            double* pi = t + i * stride_;
            const double f = pi[c];
            if (f == 0)
                continue;
            for (int j = 0; j < stride_; ++j)
                pi[j] -= f * pr[j];
            pi[c] = 0.0;
        }
        basis[std::size_t(r)] = c;
    }

    /// Primal simplex on `tab` (maximize), entering columns [0, enterEnd). Stops early once the
    /// objective exceeds `stop`.
    Status run(std::vector<double>& tab, std::array<int, kRows>& basis, int enterEnd,
               double stop) const {
        const int blandAfter = 2 * (n_ + kRows);
        const int maxIter = 50 * (n_ + kRows);
        const double* t = tab.data();
        const double* d = t + kRows * stride_;
        for (int it = 0; it < maxIter; ++it) {
            if (-d[rhsCol()] > stop)
                return Status::Reached;
            const bool bland = it >= blandAfter;
            int c = -1;
            double best = kCostTol;
            for (int j = 0; j < enterEnd; ++j)
                if (d[j] > best) {
                    c = j;
                    if (bland)
                        break;
                    best = d[j];
                }
            if (c < 0)
                return Status::Optimal;
            // Ratio test; among (near-)ties the largest pivot (Dantzig phase) or the smallest
            // basic index (Bland phase).
            int r = -1;
            double ratio = kInf, piv = 0;
            for (int i = 0; i < kRows; ++i) {
                const double a = t[i * stride_ + c];
                if (!(a > kPivotTol))
                    continue;
                const double q = std::max(0.0, t[i * stride_ + rhsCol()]) / a;
                const double tie = 1e-12 * (1.0 + q);
                bool take = r < 0 || q < ratio - tie;
                if (!take && q <= ratio + tie)
                    take = bland ? basis[std::size_t(i)] < basis[std::size_t(r)] : a > piv;
                if (take) {
                    r = i;
                    ratio = q;
                    piv = a;
                }
            }
            if (r < 0)
                return Status::Unbounded;
            pivot(tab, basis, r, c);
        }
        return Status::Stalled;
    }

    /// Upper bound of the margin from a hyperplane: every hull point has h . x <= sigma(h), so
    /// the ray t v_j leaves the hull before sigma(h) / (h . v_j) for each j with h . v_j > 0.
    /// (Some v_j has h . v_j >= |h| / 6, the simplex's inradius, so the bound is at most
    /// 6 sigma(h) / |h|; sigma(h) / |h| itself bounds epsilon.) True when the bound is <= stop.
    bool certifiedBelow(const Wrench& h, double stop) const {
        if (!h.allFinite() || !(h.norm() > 0))
            return false;
        double sigma = -kInf;
        for (const Wrench& x : w_)
            sigma = std::max(sigma, h.dot(x));
        double hv = 0;
        for (const Wrench& v : simplexVertices())
            hv = std::max(hv, h.dot(v));
        if (!(hv > 0))
            return false;
        const double bound = std::max(0.0, sigma) / hv;
        return bound <= stop * (1.0 + 1e-6) + kCertTol;
    }

    /// The final basis of a ray LP as a convex combination: weights >= -kCertTol (then clamped
    /// to 0) whose normalized wrench sum q, a point of the hull, is r v up to kCertTol + 1e-8 r.
    /// The tableau's basic solution is tried first; when round-off of the pivots spoils it, the
    /// basic solution is solved afresh from the original columns. `value` becomes that r.
    bool checkedCombination(const Wrench& v, double& value) const {
        std::array<double, kRows> x{};
        for (int r = 0; r < kRows; ++r)
            x[std::size_t(r)] = work_[std::size_t(r * stride_ + rhsCol())];
        if (combinationHolds(v, x, value))
            return true;
        Eigen::Matrix<double, kRows, kRows> B;
        for (int r = 0; r < kRows; ++r) {
            const int b = basis_[std::size_t(r)];
            if (b == n_)
                B.col(r) << -v, 0.0;
            else if (b < n_)
                B.col(r) << w_[std::size_t(b)], 1.0;
            else
                return false; // an artificial in the basis
        }
        Eigen::Matrix<double, kRows, 1> rhs = Eigen::Matrix<double, kRows, 1>::Zero();
        rhs[kDim] = 1.0;
        const Eigen::Matrix<double, kRows, 1> fresh = B.partialPivLu().solve(rhs);
        for (int r = 0; r < kRows; ++r)
            x[std::size_t(r)] = fresh[r];
        return combinationHolds(v, x, value);
    }

    /// The check of checkedCombination() for the basic values x (row order of basis_).
    bool combinationHolds(const Wrench& v, const std::array<double, kRows>& x,
                          double& value) const {
        Wrench q = Wrench::Zero();
        double total = 0, r = 0;
        for (int k = 0; k < kRows; ++k) {
            const int b = basis_[std::size_t(k)];
            const double xk = x[std::size_t(k)];
            if (b == n_) {
                r = xk;
                continue;
            }
            if (b > n_ || !(xk >= -kCertTol)) // an artificial in the basis, or a negative weight
                return false;
            q += std::max(0.0, xk) * w_[std::size_t(b)];
            total += std::max(0.0, xk);
        }
        if (!(std::abs(total - 1.0) < 1e-6) || !(r >= -kCertTol))
            return false;
        r = std::max(0.0, r);
        if (!((q / total - r * v).lpNorm<Eigen::Infinity>() <= kCertTol + 1e-8 * r))
            return false;
        value = r;
        return true;
    }

    int n_ = 0, stride_ = 0;
    double scale_ = 0;
    std::vector<Wrench> w_;
    std::vector<double> base_, work_;              // phase-1 tableau, ray tableau
    std::array<int, kRows> baseBasis_{}, basis_{}; // basic column of each row
};

// ---- Ferrari-Canny epsilon without the full hull --------------------------------------------
//
// epsilon = distance from the origin to the nearest facet of conv(W). An expanding-polytope
// search finds that facet without building the others: keep a polytope conv(V), V a subset of
// W, around the origin (it starts as the phase-1 simplex), take its nearest facet F (normal h,
// distance d) and the wrench w* maximizing h . w. If h . w* <= d (+ kGapTol), F's hyperplane
// supports all of W: it is a facet of conv(W), and no facet of conv(W) is nearer because
// conv(V) lies inside conv(W), so epsilon = d. Otherwise w* is added (beneath-beyond: the facets
// it sees are replaced by cones from their horizon to w*) and the search goes on; it ends after
// at most |W| additions. On three-finger soft-finger wrenches (30 points) it adds about a third
// of the points and creates 150-550 facets (Qhull's whole hull: ~570), but each new facet's
// hyperplane comes from the two it replaces (a few flops, checked; a QR of its vertices only
// when that check fails), there is no merging or precision bookkeeping, and all scratch memory
// is reused: 10-20x faster than Qhull. Facets are simplices (6 vertices and the neighbour
// across each vertex's opposite ridge). Any inconsistency (a degenerate facet, an open horizon)
// returns false and the caller uses Qhull.
constexpr double kGapTol = 1e-12; // a wrench this little beyond the nearest facet is on it
constexpr double kVisTol = 1e-12; // a facet is visible from a point this far beyond it

class NearestFacetSearch {
public:
    /// Distance from the origin to the nearest facet of conv(w) (in w's units), starting from
    /// the simplex of the seven wrenches `start` (affinely independent, the origin inside or on
    /// it). The object only keeps scratch memory between calls.
    bool run(const std::vector<Wrench>& w, const std::array<int, kRows>& start, double& eps) {
        wp_ = &w;
        inV_.assign(w_().size(), 0);
        c0_ = Wrench::Zero();
        for (int i : start) {
            c0_ += w_()[std::size_t(i)];
            inV_[std::size_t(i)] = 1;
        }
        c0_ /= double(kRows); // strictly inside every later polytope
        facets_.clear();
        facets_.reserve(512);
        heap_.clear();
        for (int k = 0; k < kRows; ++k) { // facet k omits start[k]
            Facet f;
            int m = 0;
            for (int j = 0; j < kRows; ++j)
                if (j != k) {
                    f.v[std::size_t(m)] = start[std::size_t(j)];
                    f.nb[std::size_t(m)] = j; // across the ridge without start[j]: facet j
                    ++m;
                }
            if (!plane(f))
                return false;
            facets_.push_back(f);
            heap_.push_back({f.d, k});
        }
        std::make_heap(heap_.begin(), heap_.end(), std::greater<>());
        for (std::size_t iter = 0; iter <= w_().size(); ++iter) {
            while (!heap_.empty() && !facets_[std::size_t(heap_.front().second)].alive) {
                std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
                heap_.pop_back();
            }
            if (heap_.empty())
                return false;
            const int best = heap_.front().second; // nearest (ties: the lowest index)
            const Facet& fb = facets_[std::size_t(best)];
            int p = -1;
            double top = -kInf;
            for (std::size_t i = 0; i < w_().size(); ++i) {
                const double x = fb.h.dot(w_()[i]);
                if (x > top) {
                    top = x;
                    p = int(i);
                }
            }
            if (top - fb.d <= kGapTol) {
                eps = fb.d;
                return true;
            }
            if (inV_[std::size_t(p)] || !addPoint(best, p))
                return false;
            inV_[std::size_t(p)] = 1;
        }
        return false;
    }

private:
    struct Facet {
        std::array<int, kDim> v{};  ///< vertex indices into w_
        std::array<int, kDim> nb{}; ///< nb[k]: the facet across the ridge without v[k]
        Wrench h = Wrench::Zero();  ///< unit outward normal
        double d = 0;               ///< h . x on the facet: the origin's distance
        bool alive = true;
        int seen = -1;                ///< addPoint() pass that found it visible
        std::array<int, kDim> made{}; ///< while visible: new facet on the ridge without v[k]
    };

    /// Hyperplane through the facet's six vertices, oriented away from c0_: the normal is the
    /// last column of Q in a Householder QR of the five edge vectors (orthogonal to all).
    bool plane(Facet& f) const {
        const Wrench& x0 = w_()[std::size_t(f.v[0])];
        std::array<Wrench, kDim - 1> a, v;
        std::array<double, kDim - 1> beta{};
        double scale = 0;
        for (int k = 1; k < kDim; ++k) {
            a[std::size_t(k - 1)] = w_()[std::size_t(f.v[std::size_t(k)])] - x0;
            scale = std::max(scale, a[std::size_t(k - 1)].cwiseAbs().maxCoeff());
        }
        if (!(scale > 0))
            return false;
        double rLast = 0;
        for (int k = 0; k < kDim - 1; ++k) {
            Wrench& vk = v[std::size_t(k)];
            vk = Wrench::Zero();
            vk.tail(kDim - k) = a[std::size_t(k)].tail(kDim - k);
            const double norm = vk.norm();
            const double alpha = vk[k] > 0 ? -norm : norm;
            rLast = alpha;
            vk[k] -= alpha;
            const double vv = vk.squaredNorm();
            beta[std::size_t(k)] = vv > 0 ? 2.0 / vv : 0.0;
            for (int j = k + 1; j < kDim - 1; ++j)
                a[std::size_t(j)] -= (beta[std::size_t(k)] * vk.dot(a[std::size_t(j)])) * vk;
        }
        if (!(std::abs(rLast) > 1e-12 * scale))
            return false; // (nearly) degenerate simplex
        Wrench h = Wrench::Unit(kDim - 1);
        for (int k = kDim - 2; k >= 0; --k)
            h -= (beta[std::size_t(k)] * v[std::size_t(k)].dot(h)) * v[std::size_t(k)];
        h.normalize();
        double d = 0;
        for (int k = 0; k < kDim; ++k)
            d += h.dot(w_()[std::size_t(f.v[std::size_t(k)])]);
        d /= double(kDim);
        const double c = h.dot(c0_) - d;
        if (!(std::abs(c) > 1e-14))
            return false;
        if (c > 0) {
            h = -h;
            d = -d;
        }
        f.h = h;
        f.d = d;
        return h.allFinite();
    }

    /// The new facet's hyperplane from the two it replaces at its horizon ridge: every
    /// hyperplane through that ridge is a combination of the visible facet's (f) and the hidden
    /// one's (g); the one through x has weights (-s_g, s_f), s = h . x - d, both >= 0, so it is
    /// oriented outwards. Accepted when all six vertices lie on it up to 1e-13 (else the caller
    /// computes it from the vertices: nearly coplanar f and g make the combination inaccurate).
    bool pencilPlane(const Facet& f, const Facet& g, const Wrench& x, Facet& nf) const {
        const double sf = f.h.dot(x) - f.d, sg = g.h.dot(x) - g.d;
        Wrench h = -sg * f.h + sf * g.h;
        double d = -sg * f.d + sf * g.d;
        const double len = h.norm();
        if (!(len > 0))
            return false;
        h /= len;
        d /= len;
        for (int k = 0; k < kDim; ++k)
            if (!(std::abs(h.dot(w_()[std::size_t(nf.v[std::size_t(k)])]) - d) <= 1e-13))
                return false;
        nf.h = h;
        nf.d = d;
        return true;
    }

    /// Beneath-beyond step: replace the facets visible from w_()[p] (all reachable from the
    /// visible facet `from`) by the cones from their horizon ridges to w_()[p].
    bool addPoint(int from, int p) {
        const Wrench& x = w_()[std::size_t(p)];
        const int pass = int(facets_.size()); // unique per call: facets only grow
        visible_.clear();
        horizon_.clear();
        auto markVisible = [&](int f) {
            facets_[std::size_t(f)].seen = pass;
            facets_[std::size_t(f)].made.fill(-1);
            visible_.push_back(f);
        };
        markVisible(from);
        for (std::size_t q = 0; q < visible_.size(); ++q) {
            const int f = visible_[q];
            for (int k = 0; k < kDim; ++k) {
                const int g = facets_[std::size_t(f)].nb[std::size_t(k)];
                const Facet& fg = facets_[std::size_t(g)];
                if (fg.seen == pass)
                    continue;
                if (fg.h.dot(x) - fg.d > kVisTol)
                    markVisible(g);
                else
                    horizon_.push_back({f, k});
            }
        }
        // One new facet per horizon ridge: the visible facet with w_()[p] in place of the vertex
        // opposite that ridge; its neighbour there is the hidden facet, which now points to it.
        const int first = int(facets_.size());
        for (const auto& [f, k] : horizon_) {
            Facet nf = facets_[std::size_t(f)];
            nf.v[std::size_t(k)] = p;
            nf.seen = -1;
            const int g = nf.nb[std::size_t(k)];
            if (!pencilPlane(facets_[std::size_t(f)], facets_[std::size_t(g)], x, nf) && !plane(nf))
                return false;
            const int id = int(facets_.size());
            if (!replaceNeighbour(g, f, id))
                return false;
            facets_[std::size_t(f)].made[std::size_t(k)] = id;
            facets_.push_back(nf);
            heap_.push_back({nf.d, id});
            std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
        }
        // The other ridges of a new facet contain w_()[p] and a 3-face S of the horizon; the
        // neighbour there is the new facet on the other horizon ridge through S, found by
        // turning around S through the visible facets until a hidden one is reached.
        for (std::size_t e = 0; e < horizon_.size(); ++e) {
            const auto [f, k] = horizon_[e];
            Facet& nf = facets_[std::size_t(first) + e];
            for (int m = 0; m < kDim; ++m) {
                if (m == k)
                    continue;
                // cur = S + {drop, keep}; cross its ridge without `drop` (which holds keep).
                const std::array<int, kDim>& fv = facets_[std::size_t(f)].v;
                int cur = f, drop = fv[std::size_t(m)], keep = fv[std::size_t(k)];
                int found = -1;
                for (std::size_t step = 0; step <= visible_.size(); ++step) {
                    const Facet& c = facets_[std::size_t(cur)];
                    const int slot = indexOf(c.v, drop);
                    if (slot < 0)
                        return false;
                    const int next = c.nb[std::size_t(slot)];
                    if (facets_[std::size_t(next)].seen != pass) {
                        found = c.made[std::size_t(slot)]; // (cur, slot) is on the horizon
                        break;
                    }
                    // next = S + {keep, b}, b opposite the ridge it shares with cur.
                    const Facet& nx = facets_[std::size_t(next)];
                    const int back = indexOf(nx.nb, cur);
                    if (back < 0)
                        return false;
                    const int b = nx.v[std::size_t(back)];
                    drop = keep;
                    keep = b;
                    cur = next;
                }
                if (found < 0)
                    return false;
                nf.nb[std::size_t(m)] = found;
            }
        }
        for (int f : visible_)
            facets_[std::size_t(f)].alive = false;
        return true;
    }

    static int indexOf(const std::array<int, kDim>& v, int x) {
        for (int j = 0; j < kDim; ++j)
            if (v[std::size_t(j)] == x)
                return j;
        return -1;
    }

    /// In facet g, the neighbour link to `from` becomes `to`.
    bool replaceNeighbour(int g, int from, int to) {
        for (int& nb : facets_[std::size_t(g)].nb)
            if (nb == from) {
                nb = to;
                return true;
            }
        return false;
    }

    const std::vector<Wrench>* wp_ = nullptr;
    const std::vector<Wrench>& w_() const { return *wp_; }
    Wrench c0_ = Wrench::Zero();
    std::vector<char> inV_;
    std::vector<Facet> facets_;
    std::vector<int> visible_;
    std::vector<std::pair<int, int>> horizon_;
    std::vector<std::pair<double, int>> heap_; ///< (distance, facet): min-heap, lazy deletion
};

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

/// The margin from the Qhull hull's facets (fallback when an LP certificate fails).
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

} // namespace gf
