#include "core/grippers/GripperFrame.h"

#include "core/common/Error.h"
#include "core/grippers/ThreeFingerGripper.h"

#include <cmath>

namespace gf {
namespace {

/// Right-handed frame from a z direction and a preferred x direction (made orthogonal to z).
Isometry frameFrom(const Vec3& origin, const Vec3& zIn, const Vec3& xIn) {
    const Vec3 z = zIn.norm() > 0 ? Vec3(zIn.normalized()) : Vec3::UnitZ();
    Vec3 x = xIn - z * z.dot(xIn);
    x = x.norm() > 1e-12 ? Vec3(x.normalized()) : anyPerpendicular(z);
    const Vec3 y = z.cross(x);
    Isometry T = Isometry::Identity();
    T.linear().col(0) = x;
    T.linear().col(1) = y;
    T.linear().col(2) = z;
    T.translation() = origin;
    return T;
}

} // namespace

Isometry gripperPose(const std::string& type, const GraspCandidate& c) {
    if (type == "parallel_jaw") {
        // The approach is perpendicular to the axis by construction; frameFrom keeps z exact
        // and re-orthogonalizes x against round-off.
        return frameFrom(c.center, c.approach, c.axis);
    }
    if (type == "vacuum") {
        const Vec3 z = c.approach.norm() > 0 ? Vec3(c.approach.normalized()) : Vec3::UnitZ();
        const Vec3 origin = c.contacts.empty() ? c.center : c.contacts[0];
        return frameFrom(origin, z, anyPerpendicular(z));
    }
    if (type == "three_finger") {
        const Vec3 axis = c.axis.norm() > 0 ? Vec3(c.axis.normalized()) : Vec3::UnitZ();
        const Vec3 x = c.contacts.empty() ? anyPerpendicular(axis)
                                          : fingerOutward(c.contacts[0], c.center, axis);
        return frameFrom(c.center, c.approach, x);
    }
    throw Error("unknown gripper type \"" + type + "\" (no gripper frame)");
}

Vec3 parallelJawApproach(const Vec3& axis, int index, int count) {
    const Vec3 u = axis.normalized();
    const Vec3 e1 = anyPerpendicular(u);
    const Vec3 e2 = u.cross(e1);
    const double t = 2.0 * kPi * double(index) / double(count > 0 ? count : 1);
    return std::cos(t) * e1 + std::sin(t) * e2;
}

GripperFrameInfo gripperFrameInfo(const std::string& type) {
    GripperFrameInfo f;
    f.type = type;
    const std::string zCommon =
        "the approach: the direction in which the gripper moves onto the object (from the "
        "gripper into the object)";
    f.approach = "+z points from the gripper towards the object; the gripper's body lies on the "
                 "-z side of the origin";
    if (type == "parallel_jaw") {
        f.origin = "the tool centre point: the midpoint of the two contacts, where the closed "
                   "fingertips meet the object";
        f.x = "the grasp axis, unit vector from contact 1 to contact 2 (the jaws close along it)";
        f.y = "z x x, along the breadth of the finger pads";
        f.z = zCommon;
        f.freeApproaches =
            "indices k of approach_count directions a_k = cos(t) e1 + sin(t) e2, t = 2 pi k / "
            "approach_count, around the grasp axis u (object frame), with e1 = "
            "anyPerpendicular(u) = normalize(u x r), r the first of the object-frame axes x, y, z "
            "whose component |u_i| < 0.57, and e2 = u x e1; the candidate's approach is one of "
            "them";
        f.graspnet = "GraspNet-1Billion: its x is the approach (our z), its y the jaw closing "
                     "axis (our x), its z our y: R_graspnet = R_ours * [[0,1,0],[0,0,1],[1,0,0]]; "
                     "its translation is the grasp point between the fingers, the fingertips "
                     "reaching its `depth` beyond it along the approach: t_graspnet = origin - "
                     "depth * z";
        f.acronym = "ACRONYM (Franka hand): the same axes (x closing, z approach), origin at the "
                    "hand's wrist frame behind the fingers: T_acronym = T_object_gripper * "
                    "Translation(0, 0, -d), d = 0.1034 m (the Franka hand's fingertip centre) "
                    "for its grasps";
    } else if (type == "vacuum") {
        f.origin = "the contact: the centre of the cup's lip on the surface";
        f.x = "anyPerpendicular(z) = normalize(z x r), r the first of the object-frame axes x, y, "
              "z whose component |z_i| < 0.57 (the cup is round: any x is as good)";
        f.y = "z x x";
        f.z = zCommon + "; equals -n, the inward surface normal at the contact";
        f.freeApproaches = "index 0 only: the approach itself";
        f.graspnet = "GraspNet-1Billion has no suction frame; SuctionNet-1Billion's suction "
                     "direction is our -z (the outward normal) at the same point";
        f.acronym = "ACRONYM has no suction frame";
    } else if (type == "three_finger") {
        f.origin = "the centroid of the three contacts";
        f.x = "the in-plane unit direction from the centroid to contact 1 (finger 1 closes "
              "along -x)";
        f.y = "z x x";
        f.z = zCommon + "; the normal of the contact plane, +-normalize((p2 - p1) x (p3 - p1))";
        f.freeApproaches = "index 0: along +normalize((p2 - p1) x (p3 - p1)); index 1: along its "
                           "negative; the candidate's approach is the first free one";
        f.graspnet = "GraspNet-1Billion has no three-finger frame; its two-finger axes map as for "
                     "the parallel jaw (x_g = our z)";
        f.acronym = "ACRONYM has no three-finger frame; its axes follow the same rule (z "
                    "approach)";
    } else {
        throw Error("unknown gripper type \"" + type + "\" (no gripper frame)");
    }
    return f;
}

} // namespace gf
