// Parallel-jaw candidate selection (docs/DESIGN.md 3.3).
//
// Memory stays O(N + survivors): the pair search runs per sample over a spatial grid, and every
// pair goes through the filter chain right after it is found (per chunk of samples), so the set
// of all pairs never exists at once. Samples are visited in a seeded pseudo-random order, in
// chunks of kChunkSamples; chunks are processed in parallel in batches whose sizes do not depend
// on the thread count (1, 2, 4, ... up to kMaxBatchChunks chunks). Chunk results are merged in
// chunk order and the early-stop test runs only between batches, so the result is identical for
// any number of threads. The driver (order, batches, early stop, cap) is shared with the other
// grippers: SelectionDriver.h.
#include "core/grippers/ParallelJawGripper.h"

#include "core/common/Error.h"
#include "core/geometry/RayScene.h"
#include "core/geometry/SpatialGrid.h"
#include "core/grasp/Wrench.h"
#include "internal/SelectionDriver.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace gf {
namespace {

using selection::kChunkSamples;
using selection::kMaxRejections;
/// Pairs up to (1 + kSearchSlack) x max_width are produced by the pair search so that the width
/// filter sees (and the funnel reports) the pairs that are too wide: a user tuning max_width sees
/// how many candidates a wider gripper would gain (e.g. the demo cylinder's 0.10 m cap-to-cap
/// pairs for a 0.07 m jaw).
constexpr double kSearchSlack = 0.5;

enum Filter { kPairSearch = 0, kWidth = 1, kOpposition = 2, kForceClosure = 3, kApproach = 4 };
constexpr int kFilterCount = 5;
enum Mode { kSqueeze = 0, kExpand = 1 };

const char* modeName(int m) {
    return m == kSqueeze ? "squeeze" : "expand";
}

struct Params {
    double maxWidth = 0, minWidth = 0, jawDepth = 0, clearance = 0, mu = 0;
    double cosNormal = 1, cosAxis = 1, searchRadius = 0;
    int approachCount = 1, fingerRays = 1;
    bool mode[2] = {false, false};
    std::vector<double> cosK, sinK; ///< approach angle table, theta_k = 2 pi k / K
    std::vector<double> depths;     ///< finger ray depths, deepest first
};

Params makeParams(const Config& cfg) {
    const auto& g = cfg.gripper.parallel_jaw;
    Params p;
    p.maxWidth = g.max_width;
    p.minWidth = g.min_width;
    p.jawDepth = g.jaw_depth;
    p.clearance = g.clearance;
    p.mu = g.friction;
    if (!(p.maxWidth > 0))
        throw ConfigError("gripper.parallel_jaw.max_width must be > 0 (got " +
                          std::to_string(p.maxWidth) + ")");
    if (p.minWidth > p.maxWidth)
        throw ConfigError("gripper.parallel_jaw.min_width (" + std::to_string(p.minWidth) +
                          ") must not exceed max_width (" + std::to_string(p.maxWidth) + ")");
    if (g.approach_count < 1)
        throw ConfigError("gripper.parallel_jaw.approach_count must be >= 1");
    if (g.finger_rays < 1)
        throw ConfigError("gripper.parallel_jaw.finger_rays must be >= 1");
    p.cosNormal = std::cos(degToRad(g.max_normal_angle));
    p.cosAxis = std::cos(degToRad(g.max_axis_angle));
    p.searchRadius = p.maxWidth * (1.0 + kSearchSlack);
    p.approachCount = g.approach_count;
    p.fingerRays = g.finger_rays;
    for (const std::string& m : g.modes) {
        if (m == "squeeze")
            p.mode[kSqueeze] = true;
        else if (m == "expand")
            p.mode[kExpand] = true;
        else
            throw ConfigError("gripper.parallel_jaw.modes: unknown mode '" + m +
                              "' (expected squeeze or expand)");
    }
    if (!p.mode[kSqueeze] && !p.mode[kExpand])
        throw ConfigError("gripper.parallel_jaw.modes is empty (expected squeeze and/or expand)");
    for (int k = 0; k < p.approachCount; ++k) {
        const double t = 2.0 * kPi * double(k) / double(p.approachCount);
        p.cosK.push_back(std::cos(t));
        p.sinK.push_back(std::sin(t));
    }
    // Deepest first: points near the palm are the ones that usually collide, so blocked
    // directions fail fast. With one ray only the fingertip is swept.
    for (int r = p.fingerRays - 1; r >= 0; --r)
        p.depths.push_back(p.fingerRays == 1 ? 0.0
                                             : p.jawDepth * double(r) / double(p.fingerRays - 1));
    return p;
}

/// One oriented pair: contacts with outward unit normals, unit axis p1 -> p2, width, mode.
struct PairGeom {
    Vec3 p1, n1, p2, n2, u;
    double w = 0;
    int mode = kSqueeze;
};

bool passWidth(const PairGeom& g, const Params& P) {
    return g.w >= P.minWidth && g.w <= P.maxWidth;
}

// Normal opposition, axis alignment and mode consistency. Squeeze: each outward normal points
// away from the other contact (n1.u < 0, n2.u > 0); expand: towards it.
bool passOpposition(const PairGeom& g, const Params& P) {
    if (!P.mode[g.mode])
        return false;
    if (-g.n1.dot(g.n2) < P.cosNormal)
        return false;
    const double a1 = g.n1.dot(g.u), a2 = g.n2.dot(g.u);
    if (g.mode == kSqueeze)
        return a1 < 0 && a2 > 0 && -a1 >= P.cosAxis && a2 >= P.cosAxis;
    return a1 > 0 && a2 < 0 && a1 >= P.cosAxis && -a2 >= P.cosAxis;
}

bool passForceClosure(const PairGeom& g, const Params& P) {
    // The fingers push along the inward normals.
    return twoContactForceClosure(g.p1, -g.n1, g.p2, -g.n2, P.mu);
}

// One approach direction a (unit, perpendicular to the axis): the gripper moves along +a onto
// the object. The finger at contact c is the segment {c - a t : t in [0, jaw_depth]}; the palm
// joins the finger bases at t = jaw_depth and spans the whole max-width opening. Squeeze: the
// fingers start at the max-width opening and close along the axis onto the contacts. Expand:
// they start closed at the centre and open onto the contacts. Rays, most often blocked first:
//   palm  - one ray along the palm (the reason contacts in the middle of a large plate fail);
//   tips  - from each open fingertip back along -a: the path the finger came in on (a finger
//           whose open position lies inside material is caught here, which the closing rays,
//           starting inside, could miss);
//   sweep - finger_rays points along each finger, cast along the closing (opening) motion.
// Each sweep ray stops `clearance` short of the finger's end position, so a finger resting on a
// flat face at its contact is not blocked by that face.
bool directionFree(const PairGeom& g, const Vec3& a, const Params& P, const RayScene& scene) {
    const Vec3 m = 0.5 * (g.p1 + g.p2);
    const Vec3 palmStart = m - g.u * (0.5 * P.maxWidth) - a * P.jawDepth;
    if (scene.occluded(palmStart, g.u, 0.0, P.maxWidth))
        return false;
    if (g.mode == kSqueeze) {
        const double o = 0.5 * (P.maxWidth - g.w); // travel of each finger
        const double tipOff = std::max(o, P.clearance);
        if (scene.occluded(g.p1 - g.u * tipOff, -a) || scene.occluded(g.p2 + g.u * tipOff, -a))
            return false;
        const double len = o - P.clearance;
        if (len <= 0)
            return true;
        for (double t : P.depths) {
            const Vec3 back = a * t;
            if (scene.occluded(g.p1 - g.u * o - back, g.u, 0.0, len))
                return false;
            if (scene.occluded(g.p2 + g.u * o - back, -g.u, 0.0, len))
                return false;
        }
    } else {
        if (scene.occluded(m, -a))
            return false;
        const double len = 0.5 * g.w - P.clearance;
        if (len <= 0)
            return true;
        for (double t : P.depths) {
            const Vec3 start = m - a * t;
            if (scene.occluded(start, -g.u, 0.0, len))
                return false;
            if (scene.occluded(start, g.u, 0.0, len))
                return false;
        }
    }
    return true;
}

/// Approach-collision filter. Fills the free direction indices and the representative one (the
/// middle of the widest circular run of free directions; ties -> smallest run start; all free ->
/// direction 0). Returns false when no direction is free.
bool passApproach(const PairGeom& g, const Params& P, const RayScene& scene,
                  std::vector<int>& freeIdx, int& rep) {
    freeIdx.clear();
    const int K = P.approachCount;
    const Vec3 e1 = anyPerpendicular(g.u);
    const Vec3 e2 = g.u.cross(e1);
    std::vector<char> isFree(std::size_t(K), 0);
    for (int k = 0; k < K; ++k) {
        const Vec3 a = P.cosK[std::size_t(k)] * e1 + P.sinK[std::size_t(k)] * e2;
        if (directionFree(g, a, P, scene)) {
            isFree[std::size_t(k)] = 1;
            freeIdx.push_back(k);
        }
    }
    if (freeIdx.empty())
        return false;
    if (int(freeIdx.size()) == K) {
        rep = 0;
        return true;
    }
    int bestStart = -1, bestLen = 0;
    for (int s = 0; s < K; ++s) {
        if (!isFree[std::size_t(s)] || isFree[std::size_t((s + K - 1) % K)])
            continue; // not the start of a run
        int len = 0;
        while (len < K && isFree[std::size_t((s + len) % K)])
            ++len;
        if (len > bestLen) {
            bestLen = len;
            bestStart = s;
        }
    }
    rep = (bestStart + (bestLen - 1) / 2) % K;
    return true;
}

Vec3 approachVector(const Vec3& u, int k, const Params& P) {
    const Vec3 e1 = anyPerpendicular(u);
    const Vec3 e2 = u.cross(e1);
    return P.cosK[std::size_t(k)] * e1 + P.sinK[std::size_t(k)] * e2;
}

void fillCandidate(const PairGeom& g, const std::vector<int>& freeIdx, int rep, const Params& P,
                   GraspCandidate& c) {
    c.contacts = {g.p1, g.p2};
    c.normals = {g.n1, g.n2};
    c.center = 0.5 * (g.p1 + g.p2);
    c.axis = g.u;
    c.approach = approachVector(g.u, rep, P);
    c.width = g.w;
    c.mode = modeName(g.mode);
    c.freeApproaches = freeIdx;
}

struct PairRec {
    int i, j, mode; ///< i < j
};

struct Survivor {
    int i, j, mode, rep;
    int freeBegin, freeCount; ///< slice of the chunk's free pool
};

struct ChunkOut {
    long long in[kFilterCount] = {};
    long long out[kFilterCount] = {};
    double sec[kFilterCount] = {};
    std::vector<Survivor> survivors;
    std::vector<int> freePool;
    std::vector<Rejection> rejected;
};

using selection::Clock;
using selection::since;

struct Search {
    const Params& P;
    const std::vector<Vec3>& pos;
    const std::vector<Vec3>& nrm;
    const std::vector<char>& valid;
    const SpatialGrid& grid;
    const RayScene& scene;
    bool keepRejected;

    PairGeom geom(const PairRec& r) const {
        PairGeom g;
        g.p1 = pos[std::size_t(r.i)];
        g.n1 = nrm[std::size_t(r.i)];
        g.p2 = pos[std::size_t(r.j)];
        g.n2 = nrm[std::size_t(r.j)];
        const Vec3 d = g.p2 - g.p1;
        g.w = d.norm();
        g.u = d / g.w;
        g.mode = r.mode;
        return g;
    }

    // Pairs of sample i: samples j within the search radius whose direction from i lies in i's
    // axis cone (squeeze: around -n_i, expand: around n_i). A pair whose cones contain each other
    // is produced only from its smaller index, so each pair is produced exactly once.
    void pairsOf(int i, std::vector<PairRec>& out) const {
        if (!valid[std::size_t(i)])
            return;
        const Vec3& pi = pos[std::size_t(i)];
        const Vec3& ni = nrm[std::size_t(i)];
        grid.forEachWithin(pi, P.searchRadius, [&](int j) {
            if (j == i || !valid[std::size_t(j)])
                return;
            const Vec3 d = pos[std::size_t(j)] - pi;
            const double len = d.norm();
            if (!(len > 0))
                return;
            const Vec3 dir = d / len;
            const double ci = ni.dot(dir), cj = nrm[std::size_t(j)].dot(dir);
            for (int m = 0; m < 2; ++m) {
                if (!P.mode[m])
                    continue;
                const double s = m == kSqueeze ? -1.0 : 1.0;
                if (s * ci < P.cosAxis)
                    continue; // not in i's cone
                const bool inJCone = -s * cj >= P.cosAxis;
                if (inJCone && j < i)
                    continue; // produced from j
                out.push_back({std::min(i, j), std::max(i, j), m});
            }
        });
    }

    void processChunk(const std::vector<int>& order, std::size_t begin, std::size_t end,
                      ChunkOut& co) const {
        std::vector<PairRec> pairs;
        auto t0 = Clock::now();
        for (std::size_t k = begin; k < end; ++k)
            pairsOf(order[k], pairs);
        co.in[kPairSearch] += (long long)(end - begin);
        co.out[kPairSearch] += (long long)pairs.size();
        co.sec[kPairSearch] += since(t0);

        auto reject = [&](const PairRec& r, int f) {
            if (keepRejected && co.rejected.size() < kMaxRejections) {
                Rejection rj;
                rj.samples[0] = r.i;
                rj.samples[1] = r.j;
                rj.filter = f;
                co.rejected.push_back(rj);
            }
        };
        // Cheap filters, each over the chunk's remaining pairs (so the funnel time is per filter).
        auto run = [&](int f, auto&& pass) {
            const auto t = Clock::now();
            co.in[f] += (long long)pairs.size();
            std::size_t keep = 0;
            for (const PairRec& r : pairs) {
                if (pass(geom(r)))
                    pairs[keep++] = r;
                else
                    reject(r, f);
            }
            pairs.resize(keep);
            co.out[f] += (long long)keep;
            co.sec[f] += since(t);
        };
        run(kWidth, [&](const PairGeom& g) { return passWidth(g, P); });
        run(kOpposition, [&](const PairGeom& g) { return passOpposition(g, P); });
        run(kForceClosure, [&](const PairGeom& g) { return passForceClosure(g, P); });

        const auto t = Clock::now();
        co.in[kApproach] += (long long)pairs.size();
        std::vector<int> freeIdx;
        for (const PairRec& r : pairs) {
            int rep = 0;
            if (passApproach(geom(r), P, scene, freeIdx, rep)) {
                co.survivors.push_back(
                    {r.i, r.j, r.mode, rep, int(co.freePool.size()), int(freeIdx.size())});
                co.freePool.insert(co.freePool.end(), freeIdx.begin(), freeIdx.end());
            } else {
                reject(r, kApproach);
            }
        }
        co.out[kApproach] += (long long)co.survivors.size();
        co.sec[kApproach] += since(t);
    }
};

std::vector<FilterStats> filterList() {
    return {
        {"pair_search",
         "Pairs of samples within 1.5 x max_width whose axis lies in the first contact's axis "
         "cone (spatial grid, never all N^2 pairs)",
         0, 0, 0},
        {"width", "min_width <= |p1p2| <= max_width", 0, 0, 0},
        {"normal_opposition",
         "angle(n1, -n2) <= max_normal_angle, both axis angles <= max_axis_angle, and the normals "
         "match the mode (squeeze: pointing away from the other contact; expand: towards it)",
         0, 0, 0},
        {"force_closure",
         "Both axis angles <= atan(friction): two frictional point contacts in force closure "
         "(Nguyen 1988)",
         0, 0, 0},
        {"approach_collision",
         "At least one of approach_count directions around the axis lets the open gripper come "
         "in, both fingers (jaw_depth long) sweep from the opening to the contacts and the palm "
         "clear the mesh (Embree rays)",
         0, 0, 0},
    };
}

} // namespace

std::vector<FilterStats> ParallelJawGripper::filters() const {
    return filterList();
}

int ParallelJawGripper::classifyPair(const Vec3& p1, const Vec3& n1, const Vec3& p2, const Vec3& n2,
                                     const RayScene& scene, const Config& cfg,
                                     GraspCandidate* out) const {
    const Params P = makeParams(cfg);
    PairGeom g;
    g.p1 = p1;
    g.p2 = p2;
    const Vec3 d = p2 - p1;
    g.w = d.norm();
    if (!(g.w > 0) || g.w > P.searchRadius || !p1.allFinite() || !p2.allFinite())
        return kPairSearch;
    if (!(n1.norm() > 0) || !(n2.norm() > 0) || !n1.allFinite() || !n2.allFinite())
        return kPairSearch;
    g.u = d / g.w;
    g.n1 = n1.normalized();
    g.n2 = n2.normalized();
    // The mode follows from the first normal's direction relative to the axis; a mode that is
    // not enabled fails the normal-opposition filter.
    g.mode = g.n1.dot(g.u) < 0 ? kSqueeze : kExpand;
    if (!passWidth(g, P))
        return kWidth;
    if (!passOpposition(g, P))
        return kOpposition;
    if (!passForceClosure(g, P))
        return kForceClosure;
    std::vector<int> freeIdx;
    int rep = 0;
    if (!passApproach(g, P, scene, freeIdx, rep))
        return kApproach;
    if (out) {
        fillCandidate(g, freeIdx, rep, P, *out);
        out->samples = {-1, -1};
    }
    return -1;
}

SelectionResult ParallelJawGripper::select(const SelectionInput& in,
                                           const TaskContext& task) const {
    const auto tStart = Clock::now();
    const Params P = makeParams(in.config);
    SelectionResult res;
    res.gripper = name();
    res.funnel = filters();

    const std::size_t N = in.samples.samples.size();
    const selection::SampleArrays arrays = selection::sampleArrays(in.samples);
    const auto& pos = arrays.pos;
    const auto& nrm = arrays.nrm;
    const auto& valid = arrays.valid;
    const SpatialGrid grid(pos, P.searchRadius);

    // Seeded visiting order: early stopping then samples the whole surface evenly.
    const std::vector<int> order = selection::seededOrder(N, in.seed, "parallel_jaw.order");
    const int maxCand = in.config.selection.max_candidates;
    const long long target = selection::earlyStopTarget(in.config);

    const Search search{P, pos, nrm, valid, grid, in.scene, in.keepRejected};
    std::vector<Survivor> survivors;
    std::vector<int> freePool;
    const std::size_t nChunks = (N + kChunkSamples - 1) / kChunkSamples;
    std::vector<ChunkOut> outs;
    res.earlyStopped = selection::runChunkBatches(
        nChunks, target, task, [&](std::size_t n) { outs.assign(n, ChunkOut{}); },
        [&](std::size_t c, std::size_t slot) {
            const std::size_t b = c * kChunkSamples, e = std::min(N, b + kChunkSamples);
            search.processChunk(order, b, e, outs[slot]);
        },
        [&](std::size_t slot) {
            ChunkOut& co = outs[slot];
            for (int f = 0; f < kFilterCount; ++f) {
                res.funnel[std::size_t(f)].in += co.in[f];
                res.funnel[std::size_t(f)].out += co.out[f];
                res.funnel[std::size_t(f)].seconds += co.sec[f];
            }
            const int base = int(freePool.size());
            for (Survivor s : co.survivors) {
                s.freeBegin += base;
                survivors.push_back(s);
            }
            freePool.insert(freePool.end(), co.freePool.begin(), co.freePool.end());
            for (const Rejection& r : co.rejected) {
                if (res.rejected.size() >= kMaxRejections)
                    break;
                res.rejected.push_back(r);
            }
            return (long long)survivors.size();
        });
    res.survivedBeforeCap = (long long)survivors.size();

    // The cap: a farthest-point subset over centres and axes.
    std::vector<Vec3> centers(survivors.size()), axes(survivors.size());
    for (std::size_t k = 0; k < survivors.size(); ++k) {
        const Vec3& a = pos[std::size_t(survivors[k].i)];
        const Vec3& b = pos[std::size_t(survivors[k].j)];
        centers[k] = 0.5 * (a + b);
        axes[k] = (b - a).normalized();
    }
    std::vector<int> keep = selection::capSurvivors(centers, axes, maxCand, in.mesh);
    std::sort(keep.begin(), keep.end(), [&](int a, int b) {
        const Survivor& x = survivors[std::size_t(a)];
        const Survivor& y = survivors[std::size_t(b)];
        return std::tie(x.i, x.j, x.mode) < std::tie(y.i, y.j, y.mode);
    });
    res.candidates.resize(keep.size());
    for (std::size_t k = 0; k < keep.size(); ++k) {
        const Survivor& s = survivors[std::size_t(keep[k])];
        const PairGeom g = search.geom({s.i, s.j, s.mode});
        const std::vector<int> freeIdx(freePool.begin() + s.freeBegin,
                                       freePool.begin() + s.freeBegin + s.freeCount);
        GraspCandidate& c = res.candidates[k];
        fillCandidate(g, freeIdx, s.rep, P, c);
        c.samples = {s.i, s.j};
        c.id = int(k);
    }
    task.progress(1.0);
    res.seconds = since(tStart);
    return res;
}

} // namespace gf
