// The 6-DoF pose of a grasp: the gripper frame of each gripper type, placed on a candidate by
// Gripper::pose() and described by Gripper::frame() (docs/DATASET.md, "Gripper frames"). Every
// frame has its origin at the tool centre point (TCP, between the fingertips or at the cup's lip),
// +z along the approach (the direction in which the gripper moves onto the object, so +z points
// from the gripper into the object) and x, y named per type below; the frames are right-handed and
// orthonormal.
//
//   parallel_jaw  origin: the midpoint of the two contacts (the fingertips' centre when closed on
//                 them); x: the grasp axis, contact 1 -> contact 2 (the jaws close along -x at
//                 contact 2 and +x at contact 1); z: the approach; y = z x x (along the finger
//                 pads' breadth).
//   vacuum        origin: the contact (the centre of the cup's lip on the surface); z: the
//                 approach = -n (into the surface); x: anyPerpendicular(z) (the cup is round, any
//                 x will do; this one is deterministic); y = z x x.
//   three_finger  origin: the centroid of the three contacts; z: the approach (+-normal of the
//                 contact plane); x: the in-plane direction from the centroid to contact 1
//                 (finger 1 closes along -x); y = z x x.
//
// T_object_gripper maps gripper coordinates to object coordinates: its columns are x, y, z and
// the origin. The camera pose of a grasp follows as T_camera_gripper = T_world_camera^-1 *
// T_object_gripper, the object frame being the world frame.
#pragma once

#include "core/common/Types.h"
#include "core/grasp/Candidate.h"

#include <string>
#include <vector>

namespace gf {

/// The start of every frame's z sentence: z is the approach.
inline constexpr const char* kZIsApproach =
    "the approach: the direction in which the gripper moves onto the object (from the gripper "
    "into the object)";

/// What a user needs to read the frame of one gripper type (exported in the manifest); each
/// gripper gives its own (Gripper::frame()).
struct GripperFrameInfo {
    std::string origin, x, y, z; ///< one sentence each
    /// The approach sign (the same for every gripper).
    std::string approach = "+z points from the gripper towards the object; the gripper's body "
                           "lies on the -z side of the origin";
    std::string freeApproaches; ///< what the indices of free_approaches refer to
    std::string graspnet;       ///< how to convert to GraspNet-1Billion's gripper frame
    std::string acronym;        ///< how to convert to ACRONYM's (Franka hand) gripper frame
    /// How the parts of openBody() sit at a candidate (the export's gripper mesh, docs/DATASET.md
    /// "The gripper's body"); empty for a gripper without a body.
    std::string body;
};

/// The right-handed frame with its origin at `origin`, z exactly along `z` and x the part of
/// `xHint` orthogonal to z (anyPerpendicular(z) when there is none).
Isometry frameFromZ(const Vec3& origin, const Vec3& z, const Vec3& xHint);

/// The unit approach direction `index` of the parallel jaw's approach circle around `axis`
/// (approach_count directions): cos(t) e1 + sin(t) e2, t = 2 pi index / count, with
/// e1 = anyPerpendicular(axis) and e2 = axis x e1. The three-finger gripper's indices are
/// 0 = +plane normal, 1 = -plane normal; the vacuum gripper's only index 0 is its approach.
Vec3 parallelJawApproach(const Vec3& axis, int index, int count);

} // namespace gf
