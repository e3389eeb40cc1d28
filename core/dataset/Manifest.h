// OUT/dataset.json, the manifest (docs/DATASET.md, "Manifest"): format, version, generator,
// complete, the resolved config, metric catalogue, camera, gripper frame, label format, and per
// object a small summary (id, name, source, sha256, status counts, its label file with size and
// SHA-256, its image files), plus the failures. It is written from per-object summaries, streamed
// (no DOM), objects sorted by id, so it is the same for any --jobs and any input order.
#pragma once

#include "core/dataset/LabelFile.h"
#include "core/options/Config.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace gf {

/// What the manifest keeps of one exported object.
struct ObjectSummary {
    std::string id, name, source, sha256;
    LabelCounts counts;
    FileRecord label;                ///< labels/<id>.json|.h5 with size and SHA-256
    std::vector<std::string> images; ///< every file the label references, in its order
};

struct FailureRecord {
    std::string id, name, source, error;
};

struct ManifestTotals {
    long long objects = 0, failed = 0, candidates = 0, images = 0, viewGrasps = 0;
};

/// What a shard's manifest records beyond a dataset's (docs/CLUSTER.md, "Shards"): which shard
/// of how many, the whole input list it was cut from (count and digest, so that shards of
/// different inputs are told apart), the ids it owns (so that objects neither exported nor failed
/// are named), and the arguments that rerun it. A single run has none; a merge drops it.
struct ShardRecord {
    int index = 0, count = 1;
    long long inputs = 0;             ///< objects in the whole sorted input list
    std::string inputsSha256;         ///< shardInputsDigest() of the whole list's ids
    std::vector<std::string> ids;     ///< the ids of this shard, sorted
    std::vector<std::string> command; ///< graspforge arguments that rerun it (no --jobs)
};

/// SHA-256 of the sorted ids, each followed by a newline.
std::string shardInputsDigest(const std::vector<std::string>& sortedIds);

/// Everything in a manifest before the totals, as values: a run builds it from its config
/// (manifestHeader), a merge takes it from its shards' manifests, so a merged manifest is the
/// same bytes as a single run's.
struct ManifestHeader {
    std::string generatorVersion;
    LabelFormat labels = LabelFormat::Json;
    int indent = -1; ///< export.json_indent
    nlohmann::json config, metrics, camera, grippers;
};

ManifestHeader manifestHeader(const Config& cfg, LabelFormat labels);

/// Write the manifest atomically (temporary name, fsync, rename). `objects` and `failures` must
/// be sorted by id. Throws WriteError.
void writeManifest(const std::filesystem::path& file, const ManifestHeader& header,
                   const std::vector<ObjectSummary>& objects,
                   const std::vector<FailureRecord>& failures, bool complete,
                   const ShardRecord* shard = nullptr);
void writeManifest(const std::filesystem::path& file, const Config& cfg,
                   const std::vector<ObjectSummary>& objects,
                   const std::vector<FailureRecord>& failures, bool complete, LabelFormat labels,
                   const ShardRecord* shard = nullptr);

/// The manifest a run writes before it touches any object's files: no objects, complete:
/// false. A run then refreshes it as objects finish, so after a kill at any moment the manifest
/// lists only objects whose files are all in place (docs/DATASET.md, "Safety").
void writeEmptyManifest(const std::filesystem::path& file, const Config& cfg, LabelFormat labels,
                        const ShardRecord* shard = nullptr);

} // namespace gf
