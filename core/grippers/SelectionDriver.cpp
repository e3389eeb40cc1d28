#include "internal/SelectionDriver.h"

#include "core/common/Rng.h"
#include "internal/CandidateCap.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <unordered_set>

namespace gf::selection {

std::vector<int> seededOrder(std::size_t n, std::uint64_t seed, const char* stream) {
    std::vector<int> order(n);
    for (std::size_t i = 0; i < n; ++i)
        order[i] = int(i);
    Rng rng(deriveSeed(seed, stream));
    for (std::size_t i = n; i > 1; --i)
        std::swap(order[i - 1], order[std::size_t(rng.below(i))]);
    return order;
}

long long earlyStopTarget(const Config& cfg) {
    const int maxCand = cfg.selection.max_candidates;
    const double earlyStop = cfg.selection.early_stop;
    return (maxCand > 0 && earlyStop > 0) ? (long long)std::ceil(earlyStop * double(maxCand)) : -1;
}

bool runChunkBatches(std::size_t nChunks, long long target, const TaskContext& task,
                     const std::function<void(std::size_t)>& beginBatch,
                     const std::function<void(std::size_t chunk, std::size_t slot)>& process,
                     const std::function<long long(std::size_t slot)>& merge) {
    std::size_t chunk = 0;
    int batchChunks = 1;
    while (chunk < nChunks) {
        task.checkCancel();
        const std::size_t c0 = chunk, c1 = std::min(nChunks, chunk + std::size_t(batchChunks));
        beginBatch(c1 - c0);
        tbb::parallel_for(c0, c1, [&](std::size_t c) {
            if (task.cancelled())
                return;
            process(c, c - c0);
        });
        task.checkCancel();
        long long survivors = 0;
        for (std::size_t s = 0; s < c1 - c0; ++s) // chunk order: deterministic
            survivors = merge(s);
        chunk = c1;
        batchChunks = std::min(kMaxBatchChunks, batchChunks * 2);
        task.progress(0.95 * double(chunk) / double(nChunks));
        if (target > 0 && survivors >= target)
            return chunk < nChunks;
    }
    return false;
}

double capLength(const PreparedMesh& mesh) {
    double L = mesh.mass.characteristicLength;
    if (!(L > 0))
        L = 0.5 * mesh.mesh.bboxDiagonal();
    return L;
}

std::vector<int> capSurvivors(const std::vector<Vec3>& centers, const std::vector<Vec3>& axes,
                              int maxCandidates, const PreparedMesh& mesh) {
    if (maxCandidates > 0 && (long long)centers.size() > maxCandidates)
        return farthestPointSubset(centers, axes, maxCandidates, capLength(mesh));
    std::vector<int> keep(centers.size());
    for (std::size_t k = 0; k < keep.size(); ++k)
        keep[k] = int(k);
    return keep;
}

void mergeFunnel(SelectionResult& res, const ChunkFunnel& f) {
    for (std::size_t k = 0; k < f.in.size() && k < res.funnel.size(); ++k) {
        res.funnel[k].in += f.in[k];
        res.funnel[k].out += f.out[k];
        res.funnel[k].seconds += f.sec[k];
    }
    for (const Rejection& r : f.rejected) {
        if (res.rejected.size() >= kMaxRejections)
            break;
        res.rejected.push_back(r);
    }
}

SampleArrays sampleArrays(const SampleSet& samples) {
    const std::size_t n = samples.samples.size();
    SampleArrays a;
    a.pos.resize(n);
    a.nrm.resize(n);
    a.valid.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const SurfaceSample& s = samples.samples[i];
        const double len = s.normal.norm();
        a.valid[i] = s.position.allFinite() && s.normal.allFinite() && len > 0.5;
        a.pos[i] = a.valid[i] ? s.position : Vec3::Zero();
        a.nrm[i] = a.valid[i] ? Vec3(s.normal / len) : Vec3::UnitZ();
    }
    return a;
}

CandidateId candidateId(const std::string& gripper, const CandidateKey& key, int attempt) {
    // deriveSeed is SplitMix64 over the chained inputs: a deterministic 64-bit mix whose low 53
    // bits are as uniform as the rest. Sample indices are offset by one so -1 (no sample) is 0.
    std::uint64_t h = deriveSeed(0, gripper);
    for (int s : key.samples)
        h = deriveSeed(h, std::uint64_t(std::int64_t(s) + 1));
    h = deriveSeed(h, std::uint64_t(std::uint32_t(key.variant)));
    h = deriveSeed(h, std::uint64_t(attempt));
    return CandidateId(h & std::uint64_t(kMaxCandidateId));
}

std::vector<CandidateId>
assignCandidateIds(const std::vector<CandidateKey>& keys,
                   const std::function<CandidateId(const CandidateKey&, int)>& idOf) {
    std::vector<CandidateId> ids;
    ids.reserve(keys.size());
    std::unordered_set<CandidateId> taken;
    taken.reserve(keys.size() * 2);
    for (const CandidateKey& k : keys) {
        CandidateId id = idOf(k, 0);
        for (int attempt = 1; !taken.insert(id).second; ++attempt)
            id = idOf(k, attempt);
        ids.push_back(id);
    }
    return ids;
}

} // namespace gf::selection
