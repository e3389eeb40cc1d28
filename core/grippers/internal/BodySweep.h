// The selection's collision check of a gripper body (core/grasp/Hand.h, GripperBody) against the
// mesh, shared by the finger grippers. The check is sampled, not conservative: each part's swept
// volume is covered by a grid of Embree rays at most `spacing` apart (docs/DESIGN.md 3.3,
// docs/PERFORMANCE.md "Body sweeps"):
//   approach sweep - every part at its open position comes in along +z (the approach) from
//                    infinitely far: rays from a grid on the part's leading face (+z) run along
//                    -z without end, so they also catch an open part that starts inside material;
//   closing sweep  - every finger moves from its open to its closed position: rays from a grid on
//                    its trailing face at the open position run along the motion through to its
//                    leading face at the closed position.
// Every grid is inset by `clearance` from the part's faces and every closing ray stops
// `clearance` short of the closed face, so a surface touching the body (the face a finger closes
// on) does not block it, and a surface penetrating the body deeper than `clearance` does unless it
// slips between rays (an obstacle narrower than `spacing`).
#pragma once

#include "core/common/Types.h"
#include "core/grasp/Hand.h"

#include <vector>

namespace gf {

class RayScene;

namespace selection {

/// One ray of a body sweep in the gripper frame; `length` is infinite for approach rays.
struct SweepRay {
    Vec3 origin = Vec3::Zero(), dir = Vec3::UnitZ();
    double length = 0;
};

/// The rays sampling the approach and closing sweeps of `body` (gripper frame), coarse grid points
/// first (every part's corners and every fourth point, then every second, then the rest) so that
/// a blocked pose fails after few rays. `minAlong` is the least number of rays along a part's
/// longest lateral extent (the fingers' finger_rays). Throws Error when a finger moves along no
/// axis of its box (the sweep grids assume it does).
std::vector<SweepRay> sweepRays(const GripperBody& body, double spacing, double clearance,
                                int minAlong);

/// True when no ray of `rays`, placed by T_object_gripper, hits the mesh.
bool sweepFree(const std::vector<SweepRay>& rays, const Isometry& T_object_gripper,
               const RayScene& scene);

} // namespace selection
} // namespace gf
