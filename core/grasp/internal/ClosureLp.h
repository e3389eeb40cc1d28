// The dense simplex LP solver behind the hull-free force-closure test and margin (internal to
// core/grasp; see Wrench.h for what the public functions promise).
#pragma once

#include "WrenchSpace.h"

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace gf::wrench {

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

} // namespace gf::wrench
