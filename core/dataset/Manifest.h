// OUT/dataset.json, the manifest (docs/DATASET.md, "Manifest"): format, version, generator,
// complete, the resolved config, metric catalogue, camera, gripper frame, label format, and per
// object a small summary (id, name, source, sha256, status counts, its label file with size and
// SHA-256, its image files), plus the failures. It is written from per-object summaries, streamed
// (no DOM), objects sorted by id, so it is the same for any --jobs and any input order.
#pragma once

#include "core/dataset/LabelFile.h"
#include "core/options/Config.h"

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

/// Write the manifest atomically (temporary name, fsync, rename). `objects` and `failures` must
/// be sorted by id. Throws WriteError.
void writeManifest(const std::filesystem::path& file, const Config& cfg,
                   const std::vector<ObjectSummary>& objects,
                   const std::vector<FailureRecord>& failures, bool complete, LabelFormat labels);

/// The manifest a run writes before it touches any object's files: no objects, complete:
/// false. A run then refreshes it as objects finish, so after a kill at any moment the manifest
/// lists only objects whose files are all in place (docs/DATASET.md, "Safety").
void writeEmptyManifest(const std::filesystem::path& file, const Config& cfg, LabelFormat labels);

} // namespace gf
