// The nearest-facet search behind the Ferrari-Canny epsilon (internal to core/grasp).
#pragma once

#include "WrenchSpace.h"

#include <Eigen/QR>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

namespace gf::wrench {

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

} // namespace gf::wrench
