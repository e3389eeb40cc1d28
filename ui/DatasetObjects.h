// An exported dataset shown in the inspector without recomputing anything (docs/DATASET.md,
// "Review"): each object's candidates, funnel, camera poses and visible-in-N-views come from its
// label file; its mesh is found from its `source` by the core's MeshLocator (relative to the
// dataset, then as written, then in the mesh folder the user named; "builtin:<shape>"
// regenerated) and checked against the recorded SHA-256; its depth images are read from the
// dataset's PNG files. A missing or changed mesh is said plainly and leaves the table and the
// depth view working.
#pragma once

#include "core/dataset/MeshLocator.h"
#include "core/dataset/Review.h"
#include "core/options/Config.h"
#include "core/pipeline/ObjectSession.h"

#include <QString>

#include <filesystem>

#include <map>
#include <memory>
#include <vector>

namespace gf::ui {

/// The dataset's export config (its manifest's resolved config over the defaults).
Config datasetConfig(const ReviewDataset& ds);

/// What the views show of object `o` before anything is loaded: source, selection (candidates
/// with their saved statuses, funnel), camera poses, visible-in-N-views.
struct DatasetObject {
    ObjectSource source;
    std::shared_ptr<const SelectionResult> selection;
    std::vector<CameraPose> poses;
    std::vector<int> visibleViews;
};
/// `geometry`: with the candidates' contacts and the camera poses, read from the whole label
/// file (ReviewDataset::fullLabels); else only what the table and the review need, at once.
DatasetObject datasetObject(const ReviewDataset& ds, int o, bool geometry = true);

/// What loading object `o` needs, copied out of the dataset (the review may change it meanwhile).
struct DatasetObjectFiles {
    std::filesystem::path root;
    std::filesystem::path meshDir; ///< the user's mesh folder (empty: none)
    std::string id, source, sha256;
    std::vector<LabelView> views;
    std::vector<CandidateId> ids; ///< by row
};
DatasetObjectFiles datasetObjectFiles(const ReviewDataset& ds, int o,
                                      const std::filesystem::path& meshDir = {});
/// Every object's source and recorded SHA-256 (for locateMeshes on a worker).
std::vector<MeshRecord> datasetMeshRecords(const ReviewDataset& ds);

/// The mesh and depth images of an object (worker thread): `meshProblem` says why there is no
/// mesh (not found where looked, or its content differs from the recorded SHA-256).
struct LoadedDatasetObject {
    std::shared_ptr<const PreparedObject> prepared;
    MeshLookup mesh; ///< where the mesh was looked for and what was found
    QString meshProblem;
    std::map<int, std::shared_ptr<const ViewResult>> views;
    QString viewProblem;
};
LoadedDatasetObject loadDatasetObject(const DatasetObjectFiles& f, const Config& cfg);

} // namespace gf::ui
