// The gripper's body in an export (docs/DATASET.md, "The gripper's body"): the manifest's gripper
// record describes its parts in the gripper frame and how the fingers sit at a candidate, and
// gripper/<type>.obj holds them as one triangle mesh, so users can draw a grasp with the exact
// boxes the selection swept and the physics simulated.
#pragma once

#include "core/options/Config.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace gf {

/// The mesh's path relative to the export folder ("gripper/parallel_jaw.obj"), or "" when the
/// export writes none (export.gripper_mesh off, or a gripper without a body model).
std::string gripperMeshPath(const Config& cfg);

/// The manifest's description of the open hand's parts (role, shape, size, T_gripper_part, and for
/// a finger its contact, closing direction and pad point) with the mesh's path; null when
/// gripperMeshPath is "".
nlohmann::json gripperBodyRecord(const Config& cfg);

/// The OBJ text of the hand at its widest grasp (Gripper::openBody) in the gripper frame: one object per part (named by its role),
/// outward faces, positions rounded to 0.1 um. Deterministic.
std::string gripperObj(const Config& cfg);

/// Writes gripperObj atomically to `outDir` / gripperMeshPath(cfg); nothing when that is "".
void writeGripperMesh(const std::filesystem::path& outDir, const Config& cfg);

} // namespace gf
