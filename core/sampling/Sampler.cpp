// Surface sampling (docs/DESIGN.md 3.2). Three methods share one area-uniform point generator:
//
//  * random     – area-weighted face pick (cumulative area table + binary search) and a uniform
//                 point in the triangle with the square-root trick of Osada et al. 2002, "Shape
//                 distributions", eq. 1: p = (1-sqrt(r1)) a + sqrt(r1)(1-r2) b + sqrt(r1) r2 c.
//  * poisson    – weighted sample elimination (Yuksel 2015, "Sample Elimination for Generating
//                 Poisson Disk Sample Sets"): oversampling x count random candidates, each
//                 weighted by its neighbours within 2 r_max, the heaviest eliminated first.
//  * curvature  – exact importance sampling with density proportional to w(kappa(p)): a face is
//                 picked with probability proportional to area x (max vertex weight), a uniform
//                 point in it is accepted with probability w(p) / (max vertex weight). Because
//                 kappa is interpolated linearly and w is monotone in kappa, the maximum of w over
//                 a triangle is attained at a vertex, so the bound is exact and the accepted
//                 points are i.i.d. with density exactly proportional to w (no saturation of a
//                 finite candidate pool, unlike weighted sampling without replacement).
//
// Determinism: every random draw comes from one gf::Rng stream per call, consumed sequentially;
// the only parallel loops (neighbour weights, nearest-neighbour distances) write per-index
// results and every reduction runs afterwards in index order, so results do not depend on the
// number of TBB threads.
#include "core/sampling/Sampler.h"

#include "core/common/Error.h"
#include "core/common/Rng.h"
#include "core/geometry/SpatialGrid.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace gf {
namespace {

constexpr std::size_t kCheckEvery = 4096; ///< iterations between cancel checks / progress

/// Run body(range) over [0, n): in parallel for large n, inline below `serialBelow`. A few
/// thousand grid queries take about a millisecond; waking TBB workers on a busy machine can cost
/// more than that, so small sets stay on the calling thread. Either way each index writes only
/// its own result, so the outcome is the same.
template <class Body> void forRange(std::size_t n, std::size_t serialBelow, const Body& body) {
    if (n < serialBelow) {
        body(tbb::blocked_range<std::size_t>(0, n));
        return;
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), body);
}
constexpr std::size_t kSerialBelow = 50000;
constexpr std::size_t kStoreNeighboursUpTo = 100000;

/// Faces, areas, normals and per-vertex curvature of one call, validated once.
struct Surface {
    const PreparedMesh* pm = nullptr;
    std::vector<double> area;  ///< per face, m^2
    std::vector<Vec3> normal;  ///< per face, unit (zero for degenerate faces)
    std::vector<double> kappa; ///< per vertex, the configured curvature measure (1/m)
    bool hasCurvature = false; ///< kappa came from the prepared mesh (else zeros)
    bool hasVertexNormals = false;
    bool interpolateNormals = false;
    double totalArea = 0;
};

Surface makeSurface(const PreparedMesh& pm, const Config::sampling_t& cfg) {
    const TriMesh& m = pm.mesh;
    Surface s;
    s.pm = &pm;
    if (cfg.normals == "interpolated")
        s.interpolateNormals = true;
    else if (cfg.normals != "face")
        throw ConfigError("sampling.normals: unknown value '" + cfg.normals +
                          "' (expected face|interpolated)");
    if (cfg.curvature.prefer != "high" && cfg.curvature.prefer != "low")
        throw ConfigError("sampling.curvature.prefer: unknown value '" + cfg.curvature.prefer +
                          "' (expected high|low)");
    if (!std::isfinite(cfg.curvature.strength) || cfg.curvature.strength < 0)
        throw ConfigError("sampling.curvature.strength: must be a finite number >= 0 (got " +
                          std::to_string(cfg.curvature.strength) + ")");
    if (cfg.poisson.oversampling < 1)
        throw ConfigError("sampling.poisson.oversampling: must be at least 1 (got " +
                          std::to_string(cfg.poisson.oversampling) + ")");
    if (cfg.curvature.measure != "total" && cfg.curvature.measure != "mean")
        throw ConfigError("sampling.curvature.measure: unknown value '" + cfg.curvature.measure +
                          "' (expected total|mean)");
    if (m.faces.empty() || m.vertices.empty())
        throw MeshError("sampling: the mesh has no triangles (zero surface area), nothing to "
                        "sample");
    const int nv = int(m.vertices.size());
    const std::size_t nf = m.faces.size();
    // Use the derived arrays when present; recompute them when a caller forgot updateDerived()
    // rather than reading out of bounds.
    const bool derivedOk = m.faceAreas.size() == nf && m.faceNormals.size() == nf;
    s.area.resize(nf);
    s.normal.resize(nf);
    for (std::size_t f = 0; f < nf; ++f) {
        const Face& F = m.faces[f];
        for (int k = 0; k < 3; ++k)
            if (F[std::size_t(k)] < 0 || F[std::size_t(k)] >= nv)
                throw MeshError("sampling: face " + std::to_string(f) + " references vertex " +
                                std::to_string(F[std::size_t(k)]) + " (the mesh has " +
                                std::to_string(nv) + " vertices)");
        if (derivedOk) {
            s.area[f] = m.faceAreas[f];
            s.normal[f] = m.faceNormals[f];
        } else {
            const Vec3 c =
                (m.vertices[std::size_t(F[1])] - m.vertices[std::size_t(F[0])])
                    .cross(m.vertices[std::size_t(F[2])] - m.vertices[std::size_t(F[0])]);
            const double n = c.norm();
            s.area[f] = 0.5 * n;
            s.normal[f] = n > 0 ? Vec3(c / n) : Vec3::Zero();
        }
        if (!std::isfinite(s.area[f]) || s.area[f] < 0)
            throw MeshError("sampling: face " + std::to_string(f) + " has an invalid area");
        s.totalArea += s.area[f];
    }
    if (!(s.totalArea > 0))
        throw MeshError("sampling: the mesh has zero surface area (all " + std::to_string(nf) +
                        " triangles are degenerate), nothing to sample");

    s.hasVertexNormals = pm.vertexNormals.size() == std::size_t(nv);
    s.kappa.assign(std::size_t(nv), 0.0);
    s.hasCurvature = pm.vertexMeanCurvature.size() == std::size_t(nv) &&
                     pm.vertexGaussianCurvature.size() == std::size_t(nv);
    if (s.hasCurvature) {
        const bool total = cfg.curvature.measure == "total";
        // The measure is evaluated per vertex and then interpolated (not H and K separately):
        // the measure is non-negative, so neighbouring vertices of opposite H cannot cancel.
        for (std::size_t v = 0; v < std::size_t(nv); ++v) {
            const double H = pm.vertexMeanCurvature[v], K = pm.vertexGaussianCurvature[v];
            const double k = total ? totalCurvature(H, K) : std::abs(H);
            s.kappa[v] = std::isfinite(k) ? k : 0.0;
        }
    }
    return s;
}

/// Prefix sums of per-face weights for the binary-search face pick.
std::vector<double> cumulative(const std::vector<double>& weight) {
    std::vector<double> c(weight.size());
    double acc = 0;
    for (std::size_t i = 0; i < weight.size(); ++i)
        c[i] = acc += weight[i];
    return c;
}

/// The face whose cumulative interval contains u * total; faces with zero weight are never
/// returned (their interval is empty).
int pickFace(const std::vector<double>& cum, double u) {
    const double x = u * cum.back();
    auto it = std::upper_bound(cum.begin(), cum.end(), x);
    if (it == cum.end()) {
        // u * total rounded up to total: take the last face with positive weight.
        it = cum.end() - 1;
        while (it != cum.begin() && *(it - 1) == *it)
            --it;
    }
    return int(it - cum.begin());
}

/// Uniform barycentric coordinates (Osada et al. 2002).
Vec3 uniformBary(Rng& rng) {
    const double s = std::sqrt(rng.uniform());
    const double r2 = rng.uniform();
    return {1.0 - s, s * (1.0 - r2), s * r2};
}

struct Draw {
    int face;
    Vec3 bary;
};

double kappaAt(const Surface& s, const Draw& d) {
    const Face& F = s.pm->mesh.faces[std::size_t(d.face)];
    return d.bary[0] * s.kappa[std::size_t(F[0])] + d.bary[1] * s.kappa[std::size_t(F[1])] +
           d.bary[2] * s.kappa[std::size_t(F[2])];
}

Vec3 positionAt(const Surface& s, const Draw& d) {
    const TriMesh& m = s.pm->mesh;
    const Face& F = m.faces[std::size_t(d.face)];
    const Vec3& a = m.vertices[std::size_t(F[0])];
    // a + b1 (b - a) + b2 (c - a): exact on axis-aligned faces (the edge differences vanish in
    // the constant coordinate), unlike the symmetric weighted sum.
    return a + d.bary[1] * (m.vertices[std::size_t(F[1])] - a) +
           d.bary[2] * (m.vertices[std::size_t(F[2])] - a);
}

SurfaceSample makeSample(const Surface& s, const Draw& d) {
    SurfaceSample out;
    out.face = d.face;
    out.position = positionAt(s, d);
    out.normal = s.normal[std::size_t(d.face)];
    if (s.interpolateNormals && s.hasVertexNormals) {
        const Face& F = s.pm->mesh.faces[std::size_t(d.face)];
        const auto& vn = s.pm->vertexNormals;
        const Vec3 n = d.bary[0] * vn[std::size_t(F[0])] + d.bary[1] * vn[std::size_t(F[1])] +
                       d.bary[2] * vn[std::size_t(F[2])];
        const double len = n.norm();
        if (len > 1e-12 && std::isfinite(len))
            out.normal = n / len;
    }
    out.curvature = kappaAt(s, d);
    return out;
}

/// n area-uniform points; progress mapped to [p0, p1].
std::vector<Draw> drawUniform(const Surface& s, std::size_t n, Rng& rng, const TaskContext& task,
                              double p0, double p1) {
    const std::vector<double> cum = cumulative(s.area);
    std::vector<Draw> out;
    out.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        if (i % kCheckEvery == 0) {
            task.checkCancel();
            task.progress(p0 + (p1 - p0) * double(i) / double(n));
        }
        const int f = pickFace(cum, rng.uniform());
        out.push_back({f, uniformBary(rng)});
    }
    return out;
}

/// Indexed binary max-heap over candidate weights; ties go to the lower index so elimination
/// order is fully determined by the data.
class WeightHeap {
public:
    explicit WeightHeap(const std::vector<double>& w) : w_(w), heap_(w.size()), pos_(w.size()) {
        for (std::size_t i = 0; i < w.size(); ++i)
            heap_[i] = pos_[i] = int(i);
        for (std::size_t i = heap_.size() / 2; i-- > 0;)
            siftDown(i);
    }
    bool empty() const { return heap_.empty(); }
    int pop() {
        const int top = heap_[0];
        const int last = heap_.back();
        heap_.pop_back();
        pos_[std::size_t(top)] = -1;
        if (!heap_.empty()) {
            heap_[0] = last;
            pos_[std::size_t(last)] = 0;
            siftDown(0);
        }
        return top;
    }
    /// Restore the heap after w[i] decreased.
    void decreased(int i) {
        const int p = pos_[std::size_t(i)];
        if (p >= 0)
            siftDown(std::size_t(p));
    }

private:
    bool above(int a, int b) const {
        const double wa = w_[std::size_t(a)], wb = w_[std::size_t(b)];
        return wa > wb || (wa == wb && a < b);
    }
    void siftDown(std::size_t p) {
        const std::size_t n = heap_.size();
        for (;;) {
            const std::size_t l = 2 * p + 1, r = l + 1;
            std::size_t best = p;
            if (l < n && above(heap_[l], heap_[best]))
                best = l;
            if (r < n && above(heap_[r], heap_[best]))
                best = r;
            if (best == p)
                return;
            std::swap(heap_[p], heap_[best]);
            pos_[std::size_t(heap_[p])] = int(p);
            pos_[std::size_t(heap_[best])] = int(best);
            p = best;
        }
    }
    const std::vector<double>& w_;
    std::vector<int> heap_;
    std::vector<int> pos_;
};

std::vector<Draw> samplePoisson(const Surface& s, std::size_t count, int oversampling, Rng& rng,
                                const TaskContext& task, double& radius) {
    const std::size_t m = count * std::size_t(std::max(1, oversampling));
    std::vector<Draw> cand = drawUniform(s, m, rng, task, 0.0, 0.2);
    std::vector<Vec3> pts(m);
    for (std::size_t i = 0; i < m; ++i)
        pts[i] = positionAt(s, cand[i]);

    // Yuksel 2015, eq. 5 (2-D): r_max = sqrt(A / (2 sqrt(3) N)), the radius of N disks in
    // hexagonal packing on area A; neighbours within 2 r_max interact with weight
    // w_ij = (1 - d_ij / (2 r_max))^8 (alpha = 8, the paper's default). Euclidean distance
    // approximates geodesic distance well at these densities.
    radius = std::sqrt(s.totalArea / (2.0 * std::sqrt(3.0) * double(count)));
    const double R = 2.0 * radius;
    const auto pairWeight = [R](double d2) {
        double t = 1.0 - std::sqrt(d2) / R;
        t = std::max(0.0, t);
        t *= t;       // ^2
        t *= t;       // ^4
        return t * t; // ^8
    };
    const SpatialGrid grid(pts, R);
    // neighbours(i, f): f(j, w_ij) for every other candidate within R, in grid order.
    const auto neighbours = [&](std::size_t i, auto&& f) {
        grid.forEachWithin(pts[i], R, [&](int j) {
            if (std::size_t(j) != i)
                f(j, pairWeight((pts[std::size_t(j)] - pts[i]).squaredNorm()));
        });
    };
    // Up to kStoreNeighboursUpTo candidates (~20 neighbours each, 12 bytes per entry) the
    // neighbour lists are kept, so elimination does not query the grid again; above that they
    // are recomputed (same order, same values: the result is identical either way).
    const bool store = m <= kStoreNeighboursUpTo;
    std::vector<double> w(m, 0.0);
    std::vector<std::size_t> start;
    std::vector<int> nbr;
    std::vector<double> nbrW;
    task.checkCancel();
    if (store && m < kSerialBelow) {
        start.resize(m + 1);
        nbr.reserve(m * 24);
        nbrW.reserve(m * 24);
        for (std::size_t i = 0; i < m; ++i) {
            start[i] = nbr.size();
            double sum = 0; // summed in grid order: deterministic
            neighbours(i, [&](int j, double wij) {
                nbr.push_back(j);
                nbrW.push_back(wij);
                sum += wij;
            });
            w[i] = sum;
        }
        start[m] = nbr.size();
    } else if (store) {
        // Two passes: count, then fill at per-candidate offsets.
        std::vector<std::size_t> cnt(m + 1, 0);
        forRange(m, kSerialBelow, [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i)
                neighbours(i, [&](int, double) { ++cnt[i + 1]; });
        });
        for (std::size_t i = 0; i < m; ++i)
            cnt[i + 1] += cnt[i];
        start = std::move(cnt);
        nbr.resize(start[m]);
        nbrW.resize(start[m]);
        task.checkCancel();
        forRange(m, kSerialBelow, [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                std::size_t k = start[i];
                double sum = 0;
                neighbours(i, [&](int j, double wij) {
                    nbr[k] = j;
                    nbrW[k++] = wij;
                    sum += wij;
                });
                w[i] = sum;
            }
        });
    } else {
        forRange(m, kSerialBelow, [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                double sum = 0;
                neighbours(i, [&](int, double wij) { sum += wij; });
                w[i] = sum;
            }
        });
    }
    task.progress(0.5);

    WeightHeap heap(w);
    std::vector<char> alive(m, 1);
    const std::size_t toRemove = m - count;
    for (std::size_t k = 0; k < toRemove; ++k) {
        if (k % kCheckEvery == 0) {
            task.checkCancel();
            task.progress(0.5 + 0.5 * double(k) / double(toRemove));
        }
        const std::size_t j = std::size_t(heap.pop());
        alive[j] = 0;
        // Removing j takes its contribution off every live neighbour (Yuksel 2015, Alg. 1).
        const auto update = [&](int i, double wij) {
            if (!alive[std::size_t(i)])
                return;
            w[std::size_t(i)] -= wij;
            heap.decreased(i);
        };
        if (store)
            for (std::size_t e = start[j]; e < start[j + 1]; ++e)
                update(nbr[e], nbrW[e]);
        else
            neighbours(j, update);
    }
    std::vector<Draw> out;
    out.reserve(count);
    for (std::size_t i = 0; i < m; ++i)
        if (alive[i])
            out.push_back(cand[i]);
    return out;
}

std::vector<Draw> sampleCurvature(const Surface& s, const Config::sampling_t& cfg,
                                  std::size_t count, Rng& rng, const TaskContext& task) {
    if (!s.hasCurvature)
        throw MeshError("sampling: curvature sampling needs per-vertex curvature (the mesh was "
                        "not prepared with prepareMesh)");
    const bool high = cfg.curvature.prefer == "high";
    const double alpha = cfg.curvature.strength;

    const TriMesh& m = s.pm->mesh;
    // Reference curvature: the area-weighted mean of kappa over the surface. (A median would be
    // 0 on a subdivided cube, whose faces are flat, and the weights would blow up.)
    double kref = 0;
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
        const Face& F = m.faces[f];
        kref +=
            s.area[f] *
            (s.kappa[std::size_t(F[0])] + s.kappa[std::size_t(F[1])] + s.kappa[std::size_t(F[2])]) /
            3.0;
    }
    kref /= s.totalArea;
    if (!(kref > 0)) // flat everywhere: every weight is equal, i.e. uniform sampling
        kref = 1.0;
    const double eps = 1e-3 * kref; // floor so flat regions keep a nonzero weight
    // prefer high: w = ((kappa + eps) / kref)^alpha; prefer low: w = (1 + kappa / kref)^-alpha.
    // Both are monotone in kappa. Only ratios of weights matter, so "high" is evaluated as
    // ((kappa + eps) / (kappa_max + eps))^alpha, the same density scaled into (0, 1]: a sharp
    // spike at a large exponent cannot overflow the cumulative table.
    double kmax = 0;
    for (double k : s.kappa)
        kmax = std::max(kmax, k);
    const auto weight = [&](double k) {
        return high ? std::pow((k + eps) / (kmax + eps), alpha) : std::pow(1.0 + k / kref, -alpha);
    };

    std::vector<double> vw(s.kappa.size());
    for (std::size_t v = 0; v < vw.size(); ++v)
        vw[v] = weight(s.kappa[v]);
    std::vector<double> fmax(m.faces.size()), fweight(m.faces.size());
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
        const Face& F = m.faces[f];
        fmax[f] = std::max({vw[std::size_t(F[0])], vw[std::size_t(F[1])], vw[std::size_t(F[2])]});
        fweight[f] = s.area[f] * fmax[f];
    }
    const std::vector<double> cum = cumulative(fweight);
    if (!(cum.back() > 0) || !std::isfinite(cum.back()))
        throw MeshError("sampling: curvature weights are degenerate (zero or infinite total)");

    std::vector<Draw> out;
    out.reserve(count);
    // Rejection sampling: the expected number of tries per sample is the ratio of the face bound
    // to the face mean, bounded for reasonable strengths; the cap only guards against pathology.
    const std::size_t maxTries = 10000 * count + 1000000;
    for (std::size_t tries = 0; out.size() < count; ++tries) {
        if (tries % kCheckEvery == 0) {
            task.checkCancel();
            task.progress(double(out.size()) / double(count));
        }
        if (tries >= maxTries)
            throw Error("sampling: curvature sampling accepted only " + std::to_string(out.size()) +
                        " of " + std::to_string(count) + " samples after " + std::to_string(tries) +
                        " tries; lower sampling.curvature.strength");
        const int f = pickFace(cum, rng.uniform());
        const Draw d{f, uniformBary(rng)};
        const double bound = fmax[std::size_t(f)];
        const double u = rng.uniform();
        if (u * bound < weight(kappaAt(s, d)))
            out.push_back(d);
    }
    return out;
}

} // namespace

std::vector<double> nearestNeighbourDistances(const std::vector<SurfaceSample>& samples) {
    const std::size_t n = samples.size();
    std::vector<double> nn(n, 0.0);
    if (n < 2)
        return nn;
    std::vector<Vec3> pts(n);
    Vec3 lo = samples[0].position, hi = lo;
    for (std::size_t i = 0; i < n; ++i) {
        pts[i] = samples[i].position;
        lo = lo.cwiseMin(pts[i]);
        hi = hi.cwiseMax(pts[i]);
    }
    // Samples lie on a surface, so the expected spacing is about sqrt(area / N); the bounding
    // box's surface area is a cheap over-estimate of the area.
    const Vec3 e = hi - lo;
    const double diag = e.norm();
    if (!(diag > 0))
        return nn; // all samples coincide
    const double boxArea = 2.0 * (e.x() * e.y() + e.y() * e.z() + e.z() * e.x());
    double cell = std::sqrt(std::max(boxArea, diag * diag * 1e-6) / double(n));
    cell = std::max(cell, diag * 1e-9);
    const SpatialGrid grid(pts, cell);
    forRange(n, kSerialBelow, [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            // Grow the query ball until it holds another point: every point
            // inside was examined, so the closest one is the true nearest.
            double rad = cell;
            double best = std::numeric_limits<double>::infinity();
            for (;;) {
                grid.forEachWithin(pts[i], rad, [&](int j) {
                    if (std::size_t(j) != i)
                        best = std::min(best, (pts[std::size_t(j)] - pts[i]).squaredNorm());
                });
                if (best <= rad * rad || rad > 2.0 * diag)
                    break;
                rad *= 2.0;
            }
            nn[i] = std::sqrt(best);
        }
    });
    return nn;
}

void spacingStats(const std::vector<SurfaceSample>& samples, double& minSpacing,
                  double& meanNearest) {
    minSpacing = 0;
    meanNearest = 0;
    if (samples.size() < 2)
        return;
    const std::vector<double> nn = nearestNeighbourDistances(samples);
    double mn = std::numeric_limits<double>::infinity(), sum = 0;
    for (double d : nn) { // sequential, index order: deterministic
        mn = std::min(mn, d);
        sum += d;
    }
    minSpacing = mn;
    meanNearest = sum / double(nn.size());
}

SampleSet sampleSurface(const PreparedMesh& mesh, const Config::sampling_t& cfg, std::uint64_t seed,
                        const TaskContext& task) {
    const auto t0 = std::chrono::steady_clock::now();
    if (cfg.count < 1)
        throw ConfigError("sampling.count: must be at least 1 (got " + std::to_string(cfg.count) +
                          ")");
    if (cfg.method != "random" && cfg.method != "poisson" && cfg.method != "curvature")
        throw ConfigError("sampling.method: unknown value '" + cfg.method +
                          "' (expected random|poisson|curvature)");
    const Surface s = makeSurface(mesh, cfg);
    const std::size_t count = std::size_t(cfg.count);

    SampleSet out;
    out.method = cfg.method;
    std::vector<Draw> draws;
    task.progress(0.0);
    // Strength 0 makes every curvature weight 1: that is exactly the random method, so it uses
    // the same stream and gives the same points.
    const bool uniform =
        cfg.method == "random" || (cfg.method == "curvature" && cfg.curvature.strength == 0.0);
    if (uniform) {
        Rng rng(deriveSeed(seed, "sampling.random"));
        draws = drawUniform(s, count, rng, task, 0.0, 1.0);
    } else if (cfg.method == "poisson") {
        Rng rng(deriveSeed(seed, "sampling.poisson"));
        draws = samplePoisson(s, count, cfg.poisson.oversampling, rng, task, out.poissonRadius);
    } else {
        Rng rng(deriveSeed(seed, "sampling.curvature"));
        draws = sampleCurvature(s, cfg, count, rng, task);
    }
    out.samples.reserve(draws.size());
    for (const Draw& d : draws)
        out.samples.push_back(makeSample(s, d));
    task.checkCancel();
    spacingStats(out.samples, out.minSpacing, out.meanNearest);
    task.progress(1.0);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

} // namespace gf
