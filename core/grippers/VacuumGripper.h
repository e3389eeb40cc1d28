// Vacuum (suction-cup) gripper, g = (p1) (docs/DESIGN.md 3.3). The cup comes in along -n and seals
// on a ring of radius cup_radius around p1. Filters, cheapest first:
//   contact_ring       ring_samples points on the circle of cup_radius around p1 in its tangent
//                      plane, lifted by `compliance` along n; a ray from each along -n must hit
//                      the surface (a face oriented like n) within 2 x compliance: a miss is a
//                      hole or an edge under the lip, so no seal
//   plane_fit          least-squares plane through the ring hits; every ring hit and the surface
//                      point under the cup centre lie within max_plane_deviation of it (on a
//                      sphere of radius R the centre lies the sagitta R - sqrt(R^2 - r^2) ~ r^2/2R
//                      above the ring plane)
//   normal_angle       angle(fitted plane normal, n) <= max_normal_angle
//   approach_collision the cup and its shaft (a cylinder of cup_radius along +n for
//                      approach_length) are free of the mesh: rays along +n from every ring hit
//                      and from the centre, started `clearance` above the surface
// Candidate: contacts {p1}, normals {n}, center p1, axis n (the cup axis), approach -n,
// freeApproaches {0} (one approach direction), no width or mode.
#pragma once

#include "core/grippers/Gripper.h"

namespace gf {

/// Everything the filters measured for one cup placement (also drawn by the GUI: ring hits and
/// the fitted plane; and used by the seal_quality metric).
struct CupAnalysis {
    int failedFilter = -1;       ///< index into VacuumGripper::filters(); -1 = the cup seals
    std::vector<Vec3> ringStart; ///< ring ray origins (lifted ring points), ring_samples of them
    std::vector<Vec3> ringHits;  ///< hit per ring ray (the ray's far end for a miss)
    std::vector<char> ringHit;   ///< per ring ray: hit within 2 x compliance
    std::vector<double> ringDistance; ///< hit distance along -n from the origin (compliance on a
                                      ///< flat face); infinity for a miss
    int ringMisses = 0;
    Vec3 centerHit = Vec3::Zero(); ///< surface under the cup centre (p1 when the ray misses)
    Vec3 planePoint = Vec3::Zero(), planeNormal = Vec3::UnitZ(); ///< fitted plane (normal . n >= 0)
    double maxDeviation = 0;        ///< max distance from the plane (ring hits and centre hit)
    double meanSquaredResidual = 0; ///< mean squared distance of the ring hits from the plane
    double normalAngle = 0;         ///< degrees, fitted plane normal vs n
    bool fitted = false; ///< the plane was fitted (>= 3 ring hits; all of them past contact_ring)
};

/// A candidate's cup as the GUI draws it: the filters' measurements (analyzeCup with full = true,
/// i.e. the same ring, plane and approach code as contact_ring, plane_fit, normal_angle and
/// approach_collision) plus where the seated lip and the tested shaft are.
struct CupPose {
    CupAnalysis analysis;
    Vec3 contact = Vec3::Zero();   ///< p1
    Vec3 axis = Vec3::UnitZ();     ///< cup axis: the unit contact normal n (pointing away from the
                                   ///< surface; the cup comes in along -axis)
    Vec3 lipCenter = Vec3::Zero(); ///< where the axis meets the fitted plane (p1 when no plane was
                                   ///< fitted): the centre of the seated lip
    double lipRadius = 0;          ///< gripper.vacuum.cup_radius
    double shaftLength = 0;        ///< gripper.vacuum.approach_length (the cylinder tested free)
};

class VacuumGripper : public Gripper {
public:
    std::string name() const override { return "vacuum"; }
    int contactCount() const override { return 1; }
    std::string description() const override;
    std::vector<FilterStats> filters() const override;
    SelectionResult select(const SelectionInput& in, const TaskContext& task) const override;
    ContactModel contactModel() const override { return {ContactKind::Suction, 1}; }
    /// The lip's friction (0.5): the shear limit of the seal in the physics trials.
    double friction(const Config& cfg) const override;
    /// gripper.vacuum.cup_radius and suction_force.
    std::optional<SuctionCup> suctionCup(const Config& cfg) const override;
    /// The ring of analyzeCup (full) at contacts[0].
    std::optional<SealMeasurement> seal(const GraspCandidate& c, const RayScene& scene,
                                        const Config& cfg) const override;
    /// The cup attached at contacts[0], breaking at suction_force (pull), lip friction x
    /// suction_force (shear) and suction_force x cup_radius (torque).
    PhysicsHand physicsHand(const GraspCandidate& c, const Config& cfg) const override;
    /// The cup (cup_lip: a cylinder of cup_radius, 0.8 x cup_radius tall) and its shaft (0.3 x
    /// cup_radius, up to approach_length); the same at every candidate.
    GripperBody body(const GraspCandidate& c, const Config& cfg) const override;
    GripperBody openBody(const Config& cfg) const override;
    /// Origin at the contact, z along the approach (-n).
    Isometry pose(const GraspCandidate& c) const override;
    GripperFrameInfo frame() const override;
    std::vector<std::pair<std::string, double>> recordParameters(const Config& cfg) const override;
    /// The cup's radius and, with a scene, its ring hits, plane deviation and tilt.
    std::string summary(const GraspCandidate& c, const Config& cfg,
                        const RayScene* scene) const override;

    /// Run the filter chain on a cup at `p` with outward normal `n` (normalized here). Fills
    /// `out` (a candidate with samples {-1}) when it survives. Returns the first failing filter's
    /// index or -1.
    int classifyContact(const Vec3& p, const Vec3& n, const RayScene& scene, const Config& cfg,
                        GraspCandidate* out) const;

    /// The measurements of the filters for a cup at (p, n). With `full`, the plane is fitted
    /// and the approach tested even when an earlier filter fails (as far as the data allow);
    /// otherwise it stops at the first failing filter. Throws ConfigError for bad parameters.
    static CupAnalysis analyzeCup(const Vec3& p, const Vec3& n, const RayScene& scene,
                                  const Config& cfg, bool full = false);

    /// The full cup analysis of a one-contact candidate (contacts[0], normals[0]) and its drawn
    /// pose. A candidate without a contact gives failedFilter 0 and no ring. Throws ConfigError
    /// for bad parameters. 2 x ring_samples + 2 rays: well under a millisecond.
    static CupPose cupPose(const GraspCandidate& c, const RayScene& scene, const Config& cfg);
};

} // namespace gf
