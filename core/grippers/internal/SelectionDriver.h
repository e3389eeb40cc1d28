// The deterministic search driver shared by the gripper plug-ins (docs/DESIGN.md 3.3,
// ARCHITECTURE.md "Determinism"): a seeded visiting order of the samples, chunks of kChunkSamples
// samples processed in parallel in batches of 1, 2, 4, ... kMaxBatchChunks chunks (sizes
// independent of the thread count), results merged in chunk order, the early-stop test only between
// batches, then the farthest-point cap. The result never depends on the number of threads. Internal
// to core/grippers (no third-party types; TBB stays in SelectionDriver.cpp).
#pragma once

#include "core/common/Task.h"
#include "core/common/Types.h"
#include "core/grasp/Candidate.h"
#include "core/mesh/Mesh.h"
#include "core/options/Config.h"
#include "core/sampling/Sampler.h"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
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
/// selection order (callers sort them into their own canonical order).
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

/// The driver loop of a gripper whose chunk result is a `funnel` (ChunkFunnel) and a list of
/// `survivors`: runs process(begin, end, out) over the chunks of samples [0, n) in batches
/// (runChunkBatches), merges funnels into `res` and survivors in chunk order, stops early per
/// selection.early_stop. Sets res.earlyStopped and res.survivedBeforeCap.
template <class ChunkOut, class Process>
auto collectSurvivors(std::size_t n, const Config& cfg, const TaskContext& task,
                      SelectionResult& res, Process&& process) {
    decltype(ChunkOut{}.survivors) survivors;
    std::vector<ChunkOut> outs;
    const std::size_t chunk = std::size_t(kChunkSamples);
    res.earlyStopped =
        runChunkBatches((n + chunk - 1) / chunk, earlyStopTarget(cfg), task,
                        [&](std::size_t k) { outs.assign(k, ChunkOut{}); },
                        [&](std::size_t c, std::size_t slot) {
                            const std::size_t b = c * chunk;
                            process(b, std::min(n, b + chunk), outs[slot]);
                        },
                        [&](std::size_t slot) {
                            mergeFunnel(res, outs[slot].funnel);
                            survivors.insert(survivors.end(), outs[slot].survivors.begin(),
                                             outs[slot].survivors.end());
                            return (long long)survivors.size();
                        });
    res.survivedBeforeCap = (long long)survivors.size();
    return survivors;
}

} // namespace gf::selection
