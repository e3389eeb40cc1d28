// The dataset document (docs/DESIGN.md 3.6): one dataset.json for the whole export, built from
// per-object records. Numbers are rounded to what they can mean (0.1 um for positions, 1e-7 for
// unit vectors, 1e-4 px for pixels, 7 significant digits for metrics), which keeps the file small
// and fast to write and read; the rounding is part of the format, so output stays byte-identical.
#pragma once

#include "core/grasp/Candidate.h"
#include "core/mesh/Mesh.h"
#include "core/options/Config.h"
#include "core/render/Camera.h"
#include "core/render/Visibility.h"
#include "core/sampling/Sampler.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace gf {

inline constexpr const char* kDatasetFormat = "graspforge-dataset";
inline constexpr const char* kDatasetVersion = "1.0";

/// Files written for one view, relative to the output folder (empty = not written).
struct ViewFiles {
    std::string png, exr, points, cleanPng, cleanExr;
};

/// Who an object is in the dataset.
struct ObjectIdentity {
    int id = 0;
    std::string name;   ///< unique in the dataset
    std::string source; ///< file path or "builtin:<shape>"
    std::string sha256; ///< of the file bytes (or of the generated mesh)
    double scale = 1.0; ///< the scale applied on load
};

/// The record of one object: report, mass properties, sampling, funnel, all candidates in the
/// object frame.
nlohmann::json objectRecord(const ObjectIdentity& who, const PreparedMesh& mesh,
                            const SampleSet& samples, const SelectionResult& sel);

/// The record of one image: files, pose, and the visible grasps in the camera frame.
nlohmann::json imageRecord(int objectId, const std::string& objectName, const Config& cfg,
                           const CameraPose& pose, const std::vector<ViewGrasp>& grasps,
                           const ViewFiles& files, const SelectionResult& sel);

/// The metric catalogue (name, definition, range, higher_is_better, unit, grippers).
nlohmann::json metricCatalogue(const Config& cfg);
/// Camera intrinsics block with depth_scale and frame convention.
nlohmann::json cameraRecord(const Config& cfg);

/// The whole document. `failures` are {"object", "source", "error"} entries.
nlohmann::json datasetDocument(const Config& cfg, const nlohmann::json& objects,
                               const nlohmann::json& images, const nlohmann::json& failures,
                               bool complete);

/// Serialize with export.json_indent; a trailing newline.
std::string serializeDataset(const nlohmann::json& doc, int indent);

/// Rounding helpers used by every record.
double roundTo(double v, double quantum);
nlohmann::json jsonVec(const Vec3& v, double quantum);

} // namespace gf
