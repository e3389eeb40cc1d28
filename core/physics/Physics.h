// The physics stage behind simulated_success (docs/DESIGN.md 3.4): a collision model of the object,
// built once per mesh and shared read-only by every trial, and the grasp trials themselves.
// Bullet stays inside core/physics/*.cpp; this header exposes only our types and Eigen.
#pragma once

#include "core/common/Task.h"
#include "core/common/Types.h"
#include "core/grasp/Candidate.h"
#include "core/grasp/Hand.h"
#include "core/mesh/Mesh.h"
#include "core/options/Config.h"

#include <memory>
#include <string>
#include <vector>

namespace gf {

/// The object as the physics engine sees it: one convex hull, or a convex decomposition (our
/// plane cuts of the decimated mesh, or Bullet's HACD), with the mass and inertia of the mesh
/// (docs/DESIGN.md 3.1; docs/PHYSICS.md, "The collision model"). Immutable once built; thread-safe
/// to share between trials.
class CollisionModel {
public:
    struct Piece {
        std::vector<Vec3> vertices; ///< object frame, hull vertices
        std::vector<Face> faces;    ///< hull triangles (for drawing)
    };

    /// Build from the prepared mesh per physics.collision ("auto" picks the hull for box-like
    /// meshes, the decomposition for the others). Decompositions are read from and written to
    /// the disk cache when physics.collision_cache is on; a cached model is bit-identical to a
    /// fresh one. Reports progress through `task` (collisionBuildPhase names the phase of a
    /// fraction) and polls its cancel flag (throws Cancelled). Throws Error when the mesh has no
    /// volume to simulate.
    static std::shared_ptr<const CollisionModel> build(const PreparedMesh& mesh, const Config& cfg,
                                                       const TaskContext& task = noTask());
    ~CollisionModel();

    const std::string& kind() const { return kind_; } ///< "hull", "decomposition" or "hacd"
    const std::vector<Piece>& pieces() const { return pieces_; }
    /// Box-like: closed, volumeRatio() >= 1 - convexity_tolerance and concavityDepth() within
    /// collision_convex_depth of the largest extent.
    bool convex() const { return convex_; }
    /// Volume of the mesh (m^3) as the collision model sees it: with its small holes closed
    /// (docs/PHYSICS.md); 0 for an open mesh.
    double volume() const { return volume_; }
    double volumeRatio() const { return volumeRatio_; } ///< volume() / hull volume (0 if open)
    /// How deep the surface's concavities are below its convex hull beyond scan noise (m): the
    /// 99th percentile of the depths inside the hull of points spread evenly over the surface,
    /// minus their median.
    double concavityDepth() const { return depth_; }
    /// Summed volume of the pieces / volume() (0 if open): 1 would be exact.
    double piecesVolumeRatio() const { return piecesVolumeRatio_; }
    /// Triangles of the decimated mesh the decomposition ran on (0: no decomposition ran).
    int decimatedTriangles() const { return decimatedTriangles_; }
    /// "loaded", "stored", "off", "not used (hull)" or "not stored: <why>".
    const std::string& cacheStatus() const { return cacheStatus_; }
    double seconds() const { return seconds_; } ///< build time (reported, not exported)
    double mass() const { return mass_; }
    Vec3 com() const { return com_; }
    /// Body frame of the simulation: origin at the centre of mass, axes the principal axes.
    const Isometry& bodyFrame() const { return bodyFrame_; }
    Vec3 principalInertia() const { return principalInertia_; }

    struct Impl; ///< the Bullet shape (core/physics only)
    const Impl& impl() const { return *impl_; }

private:
    CollisionModel() = default;
    std::string kind_, cacheStatus_;
    std::vector<Piece> pieces_;
    bool convex_ = false;
    double volume_ = 0, volumeRatio_ = 0, depth_ = 0, piecesVolumeRatio_ = 0, seconds_ = 0,
           mass_ = 0;
    int decimatedTriangles_ = 0;
    Vec3 com_ = Vec3::Zero(), principalInertia_ = Vec3::Ones();
    Isometry bodyFrame_ = Isometry::Identity();
    std::unique_ptr<Impl> impl_;
};

/// The phase of CollisionModel::build at a progress fraction it reported: "convexity test",
/// "decimation", "decomposition" or "collision shapes".
const char* collisionBuildPhase(double fraction);

/// Gravity directions of the trials (unit, object frame), per physics.gravity_directions.
std::vector<Vec3> gravityDirections(const Config& cfg);

/// One recorded frame of a trial, for replay.
struct TrialFrame {
    double time = 0;               ///< s since the trial started (settle included)
    Isometry object;               ///< object frame -> world (world = object frame at start)
    std::vector<Isometry> fingers; ///< each fingertip's pose (cube centre, x = closing axis)
    bool gravityOn = false;
};

/// One trial (one gravity direction) with, when asked for, its trajectory.
struct TrialRun {
    TrialOutcome outcome;
    std::vector<TrialFrame> frames; ///< empty unless recorded
};

/// Run the trial of `c` held by `hand` (its gripper's physicsHand) with gravity along `gravity`
/// (unit, object frame). Deterministic: the same inputs give the same outcome bit for bit,
/// whatever thread runs it. `task` is polled every few hundred steps (throws Cancelled). Throws
/// Error when the hand is empty (the candidate has no usable contacts).
TrialRun runTrial(const GraspCandidate& c, const PhysicsHand& hand, const Vec3& gravity,
                  const CollisionModel& model, const Config& cfg, int recordEvery = 0,
                  const TaskContext& task = noTask());

/// Every direction of `c` in sequence (one settle, then one world per direction).
std::vector<TrialRun> runTrials(const GraspCandidate& c, const PhysicsHand& hand,
                                const CollisionModel& model, const Config& cfg, int recordEvery = 0,
                                const TaskContext& task = noTask());

/// runTrial with the hand of the registered gripper named `gripper` (ConfigError when unknown).
TrialRun runTrial(const GraspCandidate& c, const Vec3& gravity, const CollisionModel& model,
                  const Config& cfg, const std::string& gripper, int recordEvery = 0,
                  const TaskContext& task = noTask());

/// runTrials with the hand of the registered gripper named `gripper` (ConfigError when unknown).
std::vector<TrialRun> runTrials(const GraspCandidate& c, const CollisionModel& model,
                                const Config& cfg, const std::string& gripper, int recordEvery = 0,
                                const TaskContext& task = noTask());

/// The friction coefficient of the trials: physics.friction, or the registered gripper's when it
/// is -1 (ConfigError for an unknown gripper).
double trialFriction(const Config& cfg, const std::string& gripper);

} // namespace gf
