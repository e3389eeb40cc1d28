// The small records of the dataset (docs/DATASET.md): one object's report (mesh, mass properties,
// sampling, funnel), the metric catalogue, the camera and the gripper frame. Numbers are rounded
// to what they can mean (0.1 um for positions, 1e-7 for unit vectors, 1e-4 px for pixels, 1e-9
// for pose matrices, 7 significant digits for metrics); the rounding is part of the format, so
// output stays byte-identical and the JSON and HDF5 label files hold the same values.
#pragma once

#include "core/common/Types.h"
#include "core/grasp/Candidate.h"
#include "core/mesh/Mesh.h"
#include "core/options/Config.h"
#include "core/sampling/Sampler.h"

#include <nlohmann/json.hpp>

#include <string>

namespace gf {

inline constexpr const char* kDatasetFormat = "graspforge-dataset";
inline constexpr const char* kLabelsFormat = "graspforge-labels";
inline constexpr const char* kSingleJsonFormat = "graspforge-dataset-single";
inline constexpr const char* kDatasetVersion = "2.1";

namespace quantum {
inline constexpr double kPosition = 1e-7; ///< metres
inline constexpr double kUnit = 1e-7;     ///< unit vectors
inline constexpr double kPixel = 1e-4;    ///< pixel coordinates
inline constexpr double kMatrix = 1e-9;   ///< pose matrices
inline constexpr double kDegree = 1e-4;   ///< trial rotations
} // namespace quantum

/// Files written for one view, relative to the output folder (empty = not written).
struct ViewFiles {
    std::string png, exr, points, cleanPng, cleanExr;
    /// The primary depth image: the PNG, else the EXR.
    const std::string& primary() const { return png.empty() ? exr : png; }
};

/// The report of one object: mesh, mass properties, sampling statistics, funnel.
nlohmann::json objectRecord(double scale, const PreparedMesh& mesh, const SampleSet& samples,
                            const SelectionResult& sel);

/// The metric catalogue (name, definition, range, higher_is_better, unit, grippers).
nlohmann::json metricCatalogue(const Config& cfg);
/// Camera intrinsics block with depth_scale and frame convention.
nlohmann::json cameraRecord(const Config& cfg);
/// The frame definition of a gripper type (GripperFrame.h) and its parameters that shape it.
nlohmann::json gripperRecord(const Config& cfg);

double roundTo(double v, double quantum);
/// 7 significant digits (metrics, mass, areas); NaN and infinities pass unchanged.
double roundSignificant(double v);
nlohmann::json jsonVec(const Vec3& v, double quantum);
nlohmann::json jsonMatrix(const Mat4& m);

} // namespace gf
