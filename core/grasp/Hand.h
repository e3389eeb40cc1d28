// How a gripper holds an object, as plain data: what the metrics need to decide whether they apply
// (the contact model) and the hand the physics trial simulates (fingertips or a suction cup). The
// grippers produce these descriptions; the metrics and the physics consume them without knowing
// any gripper by name.
#pragma once

#include "core/common/Types.h"
#include "core/grasp/Candidate.h"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace gf {

/// Fingers press on the object and hold it by friction; a suction cup seals on the surface and
/// holds it by vacuum.
enum class ContactKind { Fingers, Suction };

/// What a gripper is, for the metrics: its contact kind and the number of contacts per grasp.
struct ContactModel {
    ContactKind kind = ContactKind::Fingers;
    int contacts = 2;
};

/// The strength of a suction cup (the wrench_resistance metric and the physics attachment).
struct SuctionCup {
    double radius = 0; ///< m, the lip's radius
    double force = 0;  ///< N, the holding force along the cup axis
    /// N m: the largest torque about the contact the seal resists (force x radius).
    double torqueLimit() const { return force * radius; }
};

/// The shape of one rigid part of a gripper's body.
enum class BodyShape {
    Box,     ///< edges size.x, size.y, size.z along the part frame's axes, centred at its origin
    Cylinder ///< radius size.x, height size.z along the part frame's z axis, centred at its origin
};

/// One rigid part of a gripper's body, in the gripper frame (Gripper::pose(): origin at the TCP,
/// z along the approach) and at the end of the closing stroke (the grasp pose). A finger moves
/// over the stroke from `pose` translated by `open` (the open hand) to `pose`; a part with
/// open = 0 (palm, wrist, cup) does not move. A finger's x axis is its closing direction (the
/// physics slides it along x).
struct BodyPart {
    std::string role; ///< "finger0", "palm", "wrist", "cup_lip", "shaft", ...
    BodyShape shape = BodyShape::Box;
    Isometry pose = Isometry::Identity();
    Vec3 size = Vec3::Zero();
    Vec3 open = Vec3::Zero(); ///< from the closed to the open position, gripper frame
    int contact = -1;         ///< the contact a finger closes onto; -1 for other parts
    Vec3 pad = Vec3::Zero();  ///< a finger's point on its contact at the closed position
    bool finger() const { return contact >= 0; }
    /// The part frame at fraction s of the closing stroke (0 = open, 1 = closed).
    Isometry at(double s) const;
};

/// A gripper's body at a candidate, as every stage uses it: the selection sweeps it against the
/// mesh, the physics simulates its finger parts, the inspector draws it and the export writes it
/// as a mesh. Empty for a gripper without a body model.
struct GripperBody {
    std::vector<BodyPart> parts;
    bool empty() const { return parts.empty(); }
};

/// Plain triangles (the export's gripper mesh, the drawing).
struct BodyMesh {
    std::vector<Vec3> vertices;
    std::vector<std::array<int, 3>> faces; ///< outward (counter-clockwise seen from outside)
};

/// The body's parts at fraction s of the stroke (1 = closed) as one triangle mesh in the gripper
/// frame; cylinders get `segments` sides.
BodyMesh bodyMesh(const GripperBody& body, double s = 1.0, int segments = 32);

/// True when the gripper-frame point `p` lies inside part `part` at stroke s, shrunk by `margin`
/// on every side (the independent check of the selection's sweep).
bool insidePart(const BodyPart& part, const Vec3& p, double s = 1.0, double margin = 0.0);

/// One fingertip of the simulated hand: a box of edges `extent` that starts at `start` (its x axis
/// is the closing direction, its z axis lies along the approach where it can) and slides along x,
/// at most `travel` beyond its start.
struct PhysicsFingertip {
    Isometry start = Isometry::Identity();
    Vec3 extent = Vec3::Constant(0.01);
    double travel = 0;
    Vec3 closing() const { return start.linear().col(0); }
};

/// A suction cup's attachment: fixed to the object at `contact` until the pull along `normal`
/// exceeds the cup's force, the shear exceeds friction x force, or the torque about the contact
/// exceeds the cup's torque limit.
struct PhysicsCup {
    Isometry attach = Isometry::Identity(); ///< at the contact, x axis = -normal (into the object)
    Vec3 contact = Vec3::Zero();
    Vec3 normal = Vec3::UnitZ(); ///< unit outward surface normal (the cup axis)
    SuctionCup cup;
};

/// The hand a physics trial simulates: fingertips (closing with force-bounded motors, the first
/// one locked once the grip settles) or one suction cup. Empty (no fingertip, no cup) when the
/// candidate has no usable contacts.
struct PhysicsHand {
    std::vector<PhysicsFingertip> fingers;
    std::optional<PhysicsCup> cup;
    /// The gripper's friction coefficient (pads, or the cup lip's for shear); physics.friction
    /// replaces it when set.
    double friction = 0.5;
    bool empty() const { return fingers.empty() && !cup; }
};

/// A right-handed frame at `origin` whose x axis is the unit `x` and whose z axis is `zHint` made
/// perpendicular to x (any perpendicular when zHint is parallel to x).
Isometry frameWithX(const Vec3& x, const Vec3& zHint, const Vec3& origin);

/// The fingertip hand of a finger candidate: fingertip k starts a 1 mm gap outside contact k
/// (centred size/2 + gap back along closing[k]), oriented by frameWithX(closing[k], approach), and
/// may travel gap + 2 x (largest contact distance from the centre) + size. Empty when the
/// candidate's contacts, normals and closing directions do not match in number.
PhysicsHand fingertipHand(const GraspCandidate& c, const std::vector<Vec3>& closing, double size,
                          double friction);

/// The fingertip hand of a finger candidate from its body: every finger part of `body` (gripper
/// frame; `T_object_gripper` places it) becomes a fingertip of the part's box, starting a 1 mm gap
/// back along its closing direction from its closed pose, with the travel of fingertipHand.
/// Empty when the body has no finger parts or the candidate's contacts and normals do not match.
PhysicsHand bodyHand(const GraspCandidate& c, const GripperBody& body,
                     const Isometry& T_object_gripper, double friction);

/// The suction hand of a one-contact candidate: the cup attached at contacts[0] with x along
/// -normals[0] and z along the approach where it can. Empty without a contact.
PhysicsHand suctionHand(const GraspCandidate& c, const SuctionCup& cup, double lipFriction);

} // namespace gf
