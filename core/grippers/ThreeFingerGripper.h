// Three-finger gripper, g = (p1, p2, p3) plus an approach axis (docs/DESIGN.md 3.3; the paper
// leaves it open, this is our definition). Fingers close radially in the plane of the three
// contacts, like a Robotiq 3F or a Barrett hand; the approach axis is that plane's normal, from
// either side.
//
// Candidate generation (filter triple_search), bounded and linear in the sample count: for each
// sample p1 (seeded order, chunked, deterministic early stop as the parallel jaw), one ray along
// the inward normal -n1 finds the opposite side q; the grasp centre guess is c = (p1 + q) / 2.
// For plane_count planes through the line p1 q (evenly spread over 180 degrees), two rays from c
// at +-120 degrees from c -> p1 within the plane give p2 and p3 with their face normals, and two
// more at +-90 degrees (a "T", the grasp a box admits). So each sample costs 1 + 4 plane_count
// rays and yields at most 2 plane_count triples: never N^3 triples (nor N^2 pairs). Filters, in
// order:
//   triangle_geometry  circumradius <= max_aperture, smallest angle >= min_contact_angle
//   inward_normals     each inward normal -n_i within the friction cone (atan mu) of the in-plane
//                      direction from p_i to the centroid, and within max_normal_plane_angle of
//                      the contact plane
//   approach_collision at least one of the two approach directions (+a, -a; a = the contact plane
//                      normal) lets the three fingers (finger_length long, opened to max_aperture
//                      around the centroid) come in along the axis and close radially onto the
//                      contacts, and the palm (finger_length behind the contacts) clear the mesh;
//                      the finger lines, not body()'s boxes: rigid flat pads closing radially
//                      meet a box's faces obliquely and would need pads that turn to the surface
//                      (docs/PHYSICS.md); body() is what the physics simulates and the GUI draws
//   force_closure      three frictional point contacts (hard fingers, mu, cones linearized with 8
//                      edges): the origin strictly inside the convex hull of the contact wrenches
//                      (torques / characteristic length), decided by wrenchForceClosure (small
//                      LPs, no hull; exact up to kForceClosureTolerance, Wrench.h)
// Candidate: contacts {p1, p2, p3}, samples {i, -1, -1} (p2, p3 are ray hits, not samples),
// center = centroid, axis = a (unit normal of the contact plane, (p2-p1) x (p3-p1)), approach =
// the first free direction (+a: index 0, -a: index 1), freeApproaches = the free indices.
#pragma once

#include "core/grippers/Gripper.h"

#include <array>

namespace gf {

/// Unit direction from the contacts' centroid to contact `p` within the contact plane (normal
/// `axis`): the way a finger opens, so it closes along the opposite. `len` receives the in-plane
/// distance. The one definition the collision filter, the drawing and the physics trial share.
inline Vec3 fingerOutward(const Vec3& p, const Vec3& centroid, const Vec3& axis,
                          double* len = nullptr) {
    Vec3 d = p - centroid;
    d -= axis * axis.dot(d); // in the contact plane (it is, up to round-off)
    const double l = d.norm();
    if (len)
        *len = l;
    return l > 0 ? Vec3(d / l) : anyPerpendicular(axis);
}

/// The skeleton of a closed three-finger hand (the finger boxes, palm and wrist are body()):
/// finger k's centre line runs from contact k back along -approach for finger_length to its
/// base; it closed onto the contact along -outward[k], the unit direction from the centroid to
/// the contact within the contact plane; the palm centre lies finger_length behind the centroid.
/// valid = false unless the candidate has three contacts.
struct ThreeFingerHand {
    bool valid = false;
    std::array<Vec3, 3> tip{}, base{}, outward{};
    Vec3 approach = Vec3::UnitZ(), palm = Vec3::Zero(), centroid = Vec3::Zero();
    double fingerLength = 0;
    double openRadius = 0; ///< max_aperture: the fingers start this far from the centroid
};

inline ThreeFingerHand threeFingerHand(const GraspCandidate& c, const Config& cfg) {
    ThreeFingerHand h;
    if (c.contacts.size() != 3)
        return h;
    h.valid = true;
    h.fingerLength = cfg.gripper.three_finger.finger_length;
    h.openRadius = cfg.gripper.three_finger.max_aperture;
    h.centroid = (c.contacts[0] + c.contacts[1] + c.contacts[2]) / 3.0;
    const Vec3 axis = c.axis.norm() > 0 ? Vec3(c.axis.normalized()) : Vec3::UnitZ();
    h.approach = c.approach.norm() > 0 ? Vec3(c.approach.normalized()) : axis;
    h.palm = h.centroid - h.approach * h.fingerLength;
    for (std::size_t k = 0; k < 3; ++k) {
        h.outward[k] = fingerOutward(c.contacts[k], h.centroid, axis);
        h.tip[k] = c.contacts[k];
        h.base[k] = c.contacts[k] - h.approach * h.fingerLength;
    }
    return h;
}

class ThreeFingerGripper : public Gripper {
public:
    std::string name() const override { return "three_finger"; }
    int contactCount() const override { return 3; }
    std::string description() const override;
    std::vector<FilterStats> filters() const override;
    SelectionResult select(const SelectionInput& in, const TaskContext& task) const override;
    ContactModel contactModel() const override { return {ContactKind::Fingers, 3}; }
    double friction(const Config& cfg) const override; ///< gripper.three_finger.friction
    /// Three fingertips closing along -fingerOutward towards the centroid.
    PhysicsHand physicsHand(const GraspCandidate& c, const Config& cfg) const override;
    /// Three finger boxes on the contacts (stroke from max_aperture), a palm disk and the wrist.
    GripperBody body(const GraspCandidate& c, const Config& cfg) const override;
    /// An equilateral grasp of half the aperture.
    GripperBody openBody(const Config& cfg) const override;
    /// Origin at the centroid, z along the approach, x along the first finger's fingerOutward.
    Isometry pose(const GraspCandidate& c) const override;
    GripperFrameInfo frame() const override;
    std::vector<std::pair<std::string, double>> recordParameters(const Config& cfg) const override;
    std::string summary(const GraspCandidate& c, const Config& cfg,
                        const RayScene* scene) const override;

    /// Run the filters after triple_search on an explicit triple (contacts with outward
    /// normals). Returns the first failing filter's index (into filters()) or -1; fills `out`
    /// (samples {-1, -1, -1}) when the triple survives. The mesh gives the COM and torque
    /// length of the force-closure test.
    int classifyTriple(const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& n,
                       const RayScene& scene, const PreparedMesh& mesh, const Config& cfg,
                       GraspCandidate* out) const;
};

} // namespace gf
