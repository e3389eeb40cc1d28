// The selection's collision check of a gripper body (core/grasp/Hand.h, GripperBody) against the
// mesh, shared by the finger grippers. The check is exact, not sampled: the swept volume of every
// part is a box, and each box is tested against every triangle near it with the separating-axis
// test (RayScene::overlapsBox, core/geometry/BoxQuery.h; docs/DESIGN.md 3.3):
//   approach sweep - every part at its open position comes in along +z (the approach) from far
//                    away: the part's box extended back along -z past the whole mesh;
//   closing sweep  - every finger moves from its open to its closed position: the finger's box
//                    extended along the motion from the open to the closed position.
// Every box is shrunk by `clearance` on each side, so a surface touching the body (the face a
// finger closes on) does not block it, and any surface that enters the body deeper than
// `clearance` does. A cylinder part is swept as its bounding box (conservative).
#pragma once

#include "core/common/Types.h"
#include "core/geometry/BoxQuery.h"
#include "core/grasp/Hand.h"

#include <vector>

namespace gf {

class RayScene;

namespace selection {

/// The boxes covering the approach and closing sweeps of `body` (gripper frame), each shrunk by
/// `clearance`; the approach boxes reach `behind` back along -z from each part's far face (pass
/// at least the mesh's extent plus the body's, so that they leave the mesh). The palm and the
/// fingers' closing boxes come first: they are the most likely to hit. Throws Error when a part
/// moves, or is approached, along no axis of its box.
std::vector<OrientedBox> sweepBoxes(const GripperBody& body, double clearance, double behind);

/// True when no box of `boxes`, placed by T_object_gripper, meets a triangle of the mesh.
bool sweepFree(const std::vector<OrientedBox>& boxes, const Isometry& T_object_gripper,
               const RayScene& scene);

} // namespace selection
} // namespace gf
