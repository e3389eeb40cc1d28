// The selection driver shared by every gripper (docs/DESIGN.md 3.3, ARCHITECTURE.md
// "Determinism"). A gripper supplies only what differs: its candidate generator and its filters
// (a Search, below); runSelection does the rest, the same way for all of them: the sample arrays,
// a seeded visiting order of the samples, chunks of kChunkSamples samples processed in parallel in
// batches of 1, 2, 4, ... kMaxBatchChunks chunks (sizes independent of the thread count), every
// filter run stage by stage over a chunk's remaining proposals (so the funnel counts and times
// each filter), results merged in chunk order, the early-stop test only between batches, the
// farthest-point cap, the canonical order and the content-derived candidate ids. The result never
// depends on the number of threads. Internal to core/grippers and tests (no third-party types;
// TBB stays in SelectionDriver.cpp).
#pragma once

#include "core/common/Task.h"
#include "core/common/Types.h"
#include "core/grasp/Candidate.h"
#include "core/grippers/Gripper.h"
#include "core/mesh/Mesh.h"
#include "core/options/Config.h"
#include "core/sampling/Sampler.h"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace gf::selection {

constexpr int kChunkSamples = 64;
constexpr int kMaxBatchChunks = 32;
/// keepRejected records at most this many rejections (GUI only; memory stays bounded).
constexpr std::size_t kMaxRejections = 200000;

using Clock = std::chrono::steady_clock;
inline double since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// 0..n-1 in a seeded pseudo-random order (Fisher-Yates with gf::Rng seeded by
/// deriveSeed(seed, stream)): early stopping then samples the whole surface evenly instead of the
/// first faces of the mesh.
std::vector<int> seededOrder(std::size_t n, std::uint64_t seed, const char* stream);

/// Sample positions and unit normals for the grippers' searches. `valid` is false for samples
/// with non-finite coordinates or a zero normal; their position is set to the origin so spatial
/// indexes stay finite, and they never form a candidate.
struct SampleArrays {
    std::vector<Vec3> pos, nrm;
    std::vector<char> valid;
};
SampleArrays sampleArrays(const SampleSet& samples);

/// ceil(selection.early_stop x selection.max_candidates), or -1 when there is no early stop.
long long earlyStopTarget(const Config& cfg);

/// Run the batch loop over `nChunks` chunks. For each batch of chunks [c0, c1):
/// beginBatch(c1 - c0) (allocate per-slot outputs), then process(chunk, slot) for every chunk of
/// the batch in parallel (slot = chunk - c0; each call writes only its slot), then
/// merge(slot) for every slot in chunk order, which returns the running number of survivors.
/// Stops after the batch in which the survivors reach `target` (when target > 0). Reports
/// progress 0.95 x chunks done / nChunks; cancellation throws (TaskContext::checkCancel).
/// Returns true when it stopped before the last chunk (early stop).
bool runChunkBatches(std::size_t nChunks, long long target, const TaskContext& task,
                     const std::function<void(std::size_t)>& beginBatch,
                     const std::function<void(std::size_t chunk, std::size_t slot)>& process,
                     const std::function<long long(std::size_t slot)>& merge);

/// The cap length: mesh.mass.characteristicLength, or half the bounding-box diagonal.
double capLength(const PreparedMesh& mesh);

/// Indices of the survivors to keep: a farthest-point subset of max_candidates over centres and
/// axes when there are more survivors than that (max_candidates > 0), else all of them. In
/// selection order (runSelection sorts them into the canonical order).
std::vector<int> capSurvivors(const std::vector<Vec3>& centers, const std::vector<Vec3>& axes,
                              int maxCandidates, const PreparedMesh& mesh);

/// Per-chunk funnel counts of a gripper with `filters` filters, and its recorded rejections.
struct ChunkFunnel {
    std::vector<long long> in, out;
    std::vector<double> sec;
    std::vector<Rejection> rejected;
    explicit ChunkFunnel(int filters = 0)
        : in(std::size_t(filters), 0), out(std::size_t(filters), 0),
          sec(std::size_t(filters), 0.0) {}
    void reject(bool keep, int filter, int s0, int s1 = -1, int s2 = -1) {
        if (!keep || rejected.size() >= kMaxRejections)
            return;
        Rejection r;
        r.samples[0] = s0;
        r.samples[1] = s1;
        r.samples[2] = s2;
        r.filter = filter;
        rejected.push_back(r);
    }
};

/// Add a chunk's counts, times and (bounded) rejections to the result's funnel, in chunk order.
void mergeFunnel(SelectionResult& res, const ChunkFunnel& f);

/// What names a grasp: the sample indices of its contacts (-1 for a contact that is no sample,
/// e.g. a ray hit) and the gripper's variant (the parallel jaw's mode, the three-finger plane and
/// spread). Keys order candidates canonically (lexicographic) and give their ids.
struct CandidateKey {
    int samples[3] = {-1, -1, -1};
    int variant = 0;
    friend bool operator<(const CandidateKey& a, const CandidateKey& b) {
        return std::tie(a.samples[0], a.samples[1], a.samples[2], a.variant) <
               std::tie(b.samples[0], b.samples[1], b.samples[2], b.variant);
    }
    friend bool operator==(const CandidateKey& a, const CandidateKey& b) {
        return !(a < b) && !(b < a);
    }
};

/// The id of `key` for gripper `gripper`: deriveSeed chained over the gripper's name, the three
/// sample indices, the variant and `attempt`, reduced to 53 bits. Depends on nothing else (not
/// on the other candidates, the thread count or the list position).
CandidateId candidateId(const std::string& gripper, const CandidateKey& key, int attempt = 0);

/// The ids of distinct `keys` in canonical (ascending) order: idOf(key, 0), except that a key
/// whose id an earlier key already holds (a 53-bit hash collision: about 5 in 10^11 for a
/// thousand candidates) takes idOf(key, 1), idOf(key, 2), ... until one is free. Deterministic:
/// it depends on the keys only. runSelection passes candidateId of the gripper.
std::vector<CandidateId>
assignCandidateIds(const std::vector<CandidateKey>& keys,
                   const std::function<CandidateId(const CandidateKey&, int)>& idOf);

/// A gripper's candidate search: what differs between grippers. runSelection calls, for a
/// Search `s` with a movable `Search::Proposal` (one grasp hypothesis):
///   bool s.generate(int sample, std::vector<Proposal>& out)
///       funnel filter 0: append the proposals of one sample (samples come in the seeded order,
///       invalid ones included: the search decides). false records the sample as rejected by
///       filter 0 (a generator that pairs samples never rejects one: it returns true).
///   bool s.pass(int filter, Proposal& p)
///       funnel filter 1, 2, ... (the gripper's filters() order); may record what it measured
///       on p (free approaches, say).
///   CandidateKey s.key(const Proposal& p)         its identity (rejections record its samples)
///   Vec3 s.capCenter(const Proposal& p), s.capAxis(const Proposal& p)   for the diversity cap
///   void s.fill(const Proposal& p, GraspCandidate& c)   the candidate, all but its id
/// and, optionally,
///   void s.shrink(Proposal& p)   for each proposal that passed every filter: drop what fill()
///       does not need (survivors are kept until the cap; the cup's ring analysis is not)
/// The methods run concurrently on different chunks: they must not modify the Search.
///
/// runSelection: the gripper's selection with its search. `makeSearch(arrays)` builds the Search
/// from the sample arrays (reading and checking the gripper's options first). Result: funnel =
/// gripper.filters() with counts and times, the survivors' count before the cap, the kept
/// candidates in canonical (key) order with content-derived ids, the rejections when
/// in.keepRejected.
template <class MakeSearch>
SelectionResult runSelection(const Gripper& gripper, const SelectionInput& in,
                             const TaskContext& task, MakeSearch&& makeSearch) {
    const auto tStart = Clock::now();
    SelectionResult res;
    res.gripper = gripper.name();
    res.funnel = gripper.filters();
    const int nFilters = int(res.funnel.size());

    const SampleArrays arrays = sampleArrays(in.samples);
    const auto search = makeSearch(static_cast<const SampleArrays&>(arrays));
    using Proposal = typename std::decay_t<decltype(search)>::Proposal;
    const std::size_t N = arrays.pos.size();
    const std::vector<int> order = seededOrder(N, in.seed, (res.gripper + ".order").c_str());

    struct ChunkOut {
        ChunkFunnel funnel;
        std::vector<Proposal> survivors;
    };
    std::vector<Proposal> survivors;
    std::vector<ChunkOut> outs;
    const std::size_t chunk = std::size_t(kChunkSamples);

    // One chunk: generate, then each filter over the chunk's remaining proposals.
    auto process = [&](std::size_t b, std::size_t e, ChunkOut& co) {
        ChunkFunnel& f = co.funnel;
        f = ChunkFunnel(nFilters);
        std::vector<Proposal>& props = co.survivors;
        auto t0 = Clock::now();
        f.in[0] += (long long)(e - b);
        for (std::size_t k = b; k < e; ++k) {
            const int i = order[k];
            if (!search.generate(i, props))
                f.reject(in.keepRejected, 0, i);
        }
        f.out[0] += (long long)props.size();
        f.sec[0] += since(t0);
        for (int filter = 1; filter < nFilters; ++filter) {
            const auto t = Clock::now();
            f.in[std::size_t(filter)] += (long long)props.size();
            std::size_t keep = 0;
            for (std::size_t k = 0; k < props.size(); ++k) {
                if (search.pass(filter, props[k])) {
                    if (keep != k)
                        props[keep] = std::move(props[k]);
                    ++keep;
                } else if (in.keepRejected) {
                    const CandidateKey key = search.key(props[k]);
                    f.reject(true, filter, key.samples[0], key.samples[1], key.samples[2]);
                }
            }
            props.erase(props.begin() + std::ptrdiff_t(keep), props.end());
            f.out[std::size_t(filter)] += (long long)keep;
            f.sec[std::size_t(filter)] += since(t);
        }
        if constexpr (requires(Proposal & p) { search.shrink(p); })
            for (Proposal& p : props)
                search.shrink(p);
    };

    res.earlyStopped = runChunkBatches((N + chunk - 1) / chunk, earlyStopTarget(in.config), task,
                                       [&](std::size_t k) {
                                           outs.clear();
                                           outs.resize(k);
                                       },
                                       [&](std::size_t c, std::size_t slot) {
                                           const std::size_t b = c * chunk;
                                           process(b, std::min(N, b + chunk), outs[slot]);
                                       },
                                       [&](std::size_t slot) {
                                           mergeFunnel(res, outs[slot].funnel);
                                           for (Proposal& p : outs[slot].survivors)
                                               survivors.push_back(std::move(p));
                                           outs[slot].survivors.clear();
                                           return (long long)survivors.size();
                                       });
    res.survivedBeforeCap = (long long)survivors.size();

    // The cap over centres and axes, then the canonical order and the ids.
    std::vector<Vec3> centers(survivors.size()), axes(survivors.size());
    for (std::size_t k = 0; k < survivors.size(); ++k) {
        centers[k] = search.capCenter(survivors[k]);
        axes[k] = search.capAxis(survivors[k]);
    }
    std::vector<int> keep =
        capSurvivors(centers, axes, in.config.selection.max_candidates, in.mesh);
    std::vector<CandidateKey> keys(survivors.size());
    for (int k : keep)
        keys[std::size_t(k)] = search.key(survivors[std::size_t(k)]);
    std::sort(keep.begin(), keep.end(),
              [&](int a, int b) { return keys[std::size_t(a)] < keys[std::size_t(b)]; });
    std::vector<CandidateKey> keptKeys;
    keptKeys.reserve(keep.size());
    for (int k : keep)
        keptKeys.push_back(keys[std::size_t(k)]);
    const std::vector<CandidateId> ids =
        assignCandidateIds(keptKeys, [&](const CandidateKey& k, int attempt) {
            return candidateId(res.gripper, k, attempt);
        });
    res.candidates.resize(keep.size());
    for (std::size_t k = 0; k < keep.size(); ++k) {
        GraspCandidate& c = res.candidates[k];
        search.fill(survivors[std::size_t(keep[k])], c);
        c.id = ids[k];
    }
    task.progress(1.0);
    res.seconds = since(tStart);
    return res;
}

} // namespace gf::selection
