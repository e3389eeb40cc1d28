// The single-file JSON of the paper's format (docs/DATASET.md, "Single-file JSON"): one document
// with every object (candidates in the object frame) and every image (its visible grasps in the
// camera frame, derived from T_world_camera), written from a dataset's manifest and label files
// one object at a time, never as one DOM.
#pragma once

#include <filesystem>

namespace gf {

struct SingleJsonStats {
    long long objects = 0, images = 0, grasps = 0;
};

/// Write DEST/dataset.json for the dataset in `datasetDir`; image paths in it are relative to
/// `destDir`. Throws IoError (unreadable dataset, a label file that does not match the manifest)
/// or WriteError. `destDir` must not be `datasetDir` (its dataset.json is the manifest).
SingleJsonStats writeSingleJson(const std::filesystem::path& datasetDir,
                                const std::filesystem::path& destDir, int indent = -1);

} // namespace gf
