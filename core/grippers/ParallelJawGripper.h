// Parallel-jaw gripper, g = (p1, p2) (docs/DESIGN.md 3.3). Filters, cheapest first:
//   pair_search        pairs within max_width whose axis lies in the first contact's cone
//   width              min_width <= |p1p2| <= max_width
//   normal_opposition  angle(n1, -n2) <= max_normal_angle, both axis angles <= max_axis_angle,
//                      and the mode (squeeze / expand) matches the normals' directions
//   force_closure      both axis angles <= atan(mu) (Nguyen 1988, two frictional point contacts)
//   approach_collision at least one of approach_count directions lets the body (finger boxes,
//                      palm, wrist: body()) come in along the approach and the fingers sweep from
//                      the max-width opening to the contacts without entering the mesh deeper
//                      than clearance (sampled rays, internal/BodySweep.h)
#pragma once

#include "core/grippers/Gripper.h"

namespace gf {

class ParallelJawGripper : public Gripper {
public:
    std::string name() const override { return "parallel_jaw"; }
    int contactCount() const override { return 2; }
    std::string description() const override;
    std::vector<FilterStats> filters() const override;
    SelectionResult select(const SelectionInput& in, const TaskContext& task) const override;
    ContactModel contactModel() const override { return {ContactKind::Fingers, 2}; }
    double friction(const Config& cfg) const override; ///< gripper.parallel_jaw.friction
    /// Two fingertips closing along the axis (towards each other in squeeze mode, apart in
    /// expand mode).
    PhysicsHand physicsHand(const GraspCandidate& c, const Config& cfg) const override;
    /// Two finger boxes (finger_thickness x finger_width x jaw_depth), the palm and the wrist;
    /// the fingers' stroke from the max-width opening (squeeze) or the centre (expand).
    GripperBody body(const GraspCandidate& c, const Config& cfg) const override;
    /// The open hand (fingers at max_width).
    GripperBody openBody(const Config& cfg) const override;
    /// Origin at the centre, x along the axis p1 -> p2, z along the approach.
    Isometry pose(const GraspCandidate& c) const override;
    GripperFrameInfo frame() const override;
    std::vector<std::pair<std::string, double>> recordParameters(const Config& cfg) const override;
    /// width (m) and mode.
    std::vector<CandidateColumn> columns() const override;
    double columnValue(const GraspCandidate& c, const std::string& column) const override;
    std::string columnText(const GraspCandidate& c, const std::string& column) const override;
    std::string summary(const GraspCandidate& c, const Config& cfg,
                        const RayScene* scene) const override;

    /// Run the filter chain on one explicit pair (contacts with outward normals). Returns the
    /// index of the first filter that rejects it (into filters()), or -1 when it survives; fills
    /// `out` (axis, width, mode, free approaches, representative approach) when it survives.
    /// The pair-search filter checks only the distance here.
    int classifyPair(const Vec3& p1, const Vec3& n1, const Vec3& p2, const Vec3& n2,
                     const RayScene& scene, const Config& cfg, GraspCandidate* out) const;
};

} // namespace gf
