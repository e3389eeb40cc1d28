// The gripper's body in an export (docs/DATASET.md, "The gripper's body"): the manifest's gripper
// record describes its parts in the gripper frame and how the fingers sit at a candidate, and
// gripper/<type>.obj holds them as one triangle mesh, so users can draw a grasp with the exact
// boxes the selection swept and the physics simulated.
#pragma once

#include "core/dataset/Publish.h"
#include "core/options/Config.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace gf {

/// The mesh's path relative to the export folder ("gripper/parallel_jaw.obj"), or "" when the
/// export writes none (export.gripper_mesh off, or a gripper without a body model).
std::string gripperMeshPath(const Config& cfg);

/// The mesh's file record: gripperMeshPath with the size and SHA-256 of gripperObj (what
/// writeGripperMesh writes); an empty record when gripperMeshPath is "".
FileRecord gripperMeshRecord(const Config& cfg);

/// The manifest's description of the open hand's parts (role, shape, size, T_gripper_part, and for
/// a finger its contact, closing direction and pad point) with the mesh's file record (`mesh`:
/// path, size, sha256, like an object's `labels`); null when gripperMeshPath is "".
nlohmann::json gripperBodyRecord(const Config& cfg);

/// The OBJ text of the hand at its widest grasp (Gripper::openBody) in the gripper frame: one
/// object per part (named by its role), outward faces, positions rounded to 0.1 um. Deterministic.
std::string gripperObj(const Config& cfg);

/// Puts gripperObj at `outDir` / gripperMeshPath(cfg) (atomically; nothing when that is ""). Call
/// it before the run's first manifest: every manifest records the mesh's size and SHA-256, so no
/// manifest on disk may name a mesh that is missing or holds other bytes. A mesh that already holds
/// these bytes is left alone; when it must change, `manifest` (an earlier run's, which records the
/// old mesh) is removed first, since the caller replaces it with a new one right after.
void writeGripperMesh(const std::filesystem::path& outDir, const Config& cfg,
                      const std::filesystem::path& manifest);

} // namespace gf
