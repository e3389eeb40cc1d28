// A gripper is a plug-in that owns everything specific to one hand: the selection stage's candidate
// search (its generator and filters, run by the shared driver in internal/SelectionDriver.h), what
// it is for the metrics (its contact model and friction, or its suction cup), the hand the physics
// trial simulates, its frame, its description and the extra columns and status text the inspector
// shows. Nothing outside a gripper's own files names it: the stages ask the registry. A new
// gripper is one class plus one line in GripperRegistry.cpp, or a registerGripper() call.
#pragma once

#include "core/common/Task.h"
#include "core/grasp/Candidate.h"
#include "core/grasp/Hand.h"
#include "core/grippers/GripperFrame.h"
#include "core/mesh/Mesh.h"
#include "core/options/Config.h"
#include "core/sampling/Sampler.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace gf {

class RayScene;

struct SelectionInput {
    const PreparedMesh& mesh;
    const RayScene& scene;
    const SampleSet& samples;
    const Config& config;
    std::uint64_t seed = 0;    ///< per-object selection seed (search order, cap ties)
    bool keepRejected = false; ///< record SelectionResult::rejected (GUI)
};

/// A per-gripper column of the candidate table (plain data; the inspector draws it).
struct CandidateColumn {
    std::string name;    ///< key, e.g. "width" (also a colour-by choice when numeric)
    std::string header;  ///< e.g. "width (m)"
    std::string tooltip; ///< one line
    bool text = false;   ///< shown as text (columnText); its columnValue is the sort key
};

/// The seal a suction cup makes at a candidate, as the gripper's filters measured it (the
/// seal_quality metric's input).
struct SealMeasurement {
    bool sealed = false;              ///< every ring ray hit and a plane was fitted
    std::vector<double> ringDistance; ///< per ring ray: hit distance along -n from its origin
    double compliance = 0;            ///< the distance on a flat face
    double meanSquaredResidual = 0;   ///< of the ring hits from their least-squares plane
    double maxPlaneDeviation = 0;     ///< the tolerance of that plane fit
};

class Gripper {
public:
    virtual ~Gripper() = default;
    virtual std::string name() const = 0; ///< the gripper.type value
    virtual int contactCount() const = 0; ///< 1, 2 or 3
    /// One line: what the hand is (the inspector's tooltip, docs).
    virtual std::string description() const = 0;
    /// Filter names in the order they run, with one-line descriptions.
    virtual std::vector<FilterStats> filters() const = 0;
    /// The kept candidates in canonical order (normally selection::runSelection with the
    /// gripper's generator and filters: the driver owns order, chunks, early stop, cap and ids).
    virtual SelectionResult select(const SelectionInput& in, const TaskContext& task) const = 0;

    /// What the gripper is for the metrics: a metric applies when its requirement accepts this.
    virtual ContactModel contactModel() const = 0;
    /// The friction coefficient of the pads (or the cup lip's): the mu the metrics evaluate at
    /// and the trials' default.
    virtual double friction(const Config& cfg) const = 0;
    /// The suction cup's strength; nothing for fingers.
    virtual std::optional<SuctionCup> suctionCup(const Config&) const { return std::nullopt; }
    /// The seal of a suction candidate (ring rays against `scene`); nothing for fingers.
    virtual std::optional<SealMeasurement> seal(const GraspCandidate&, const RayScene&,
                                                const Config&) const {
        return std::nullopt;
    }
    /// The hand the physics trial simulates for `c` (empty when `c` has no usable contacts). A
    /// gripper with a body simulates its finger parts (bodyHand(c, body(c, cfg), pose(c), mu)).
    virtual PhysicsHand physicsHand(const GraspCandidate& c, const Config& cfg) const = 0;
    /// The gripper's body at `c` in the gripper frame (pose(c) places it): its parts at the grasp
    /// pose and how the fingers move over the closing stroke. The selection sweeps it against the
    /// mesh, the physics simulates its fingers, the inspector draws it and the export writes it as
    /// a mesh. Empty (the default) for a gripper without a body model.
    virtual GripperBody body(const GraspCandidate&, const Config&) const { return {}; }
    /// The body of the open hand independent of a candidate (the export's gripper mesh: fingers
    /// at the widest opening); empty by default.
    virtual GripperBody openBody(const Config&) const { return {}; }
    /// T_object_gripper: the gripper's frame at candidate `c` in the object frame (origin at the
    /// TCP, z along the approach; x as frame() says), exported with every candidate.
    virtual Isometry pose(const GraspCandidate& c) const = 0;
    /// The frame pose() places, in words (the manifest's gripper record, docs/DATASET.md).
    virtual GripperFrameInfo frame() const = 0;
    /// The sizes and counts the manifest's gripper record lists besides the frame, for users who
    /// draw the gripper or read free_approaches (e.g. approach_count, max_width, finger_length).
    virtual std::vector<std::pair<std::string, double>> recordParameters(const Config&) const {
        return {};
    }

    /// Extra columns of the candidate table besides id, metrics and views (none by default).
    virtual std::vector<CandidateColumn> columns() const { return {}; }
    /// A column's value (NaN when it has none); for text columns, the sort key.
    virtual double columnValue(const GraspCandidate& c, const std::string& column) const;
    /// A text column's text (empty for numeric columns).
    virtual std::string columnText(const GraspCandidate&, const std::string&) const { return {}; }
    /// The status line for a selected candidate, without its id and metrics (e.g. "width
    /// 0.0300 m (jaw max 0.07 m, depth 0.05 m), squeeze"). `scene` may be null; a gripper that
    /// needs it (the cup's ring) then says less.
    virtual std::string summary(const GraspCandidate& c, const Config& cfg,
                                const RayScene* scene) const = 0;
};

/// The registered gripper named `type`; nullptr when there is none. Registered grippers are
/// immutable and live until the process ends, so the pointer may be kept.
const Gripper* findGripper(const std::string& type);
/// A fresh instance of the gripper named `type`; nullptr when the type is unknown.
std::unique_ptr<Gripper> makeGripper(const std::string& type);
/// Registered names: the built-in grippers in GripperRegistry.cpp's order, then those added by
/// registerGripper() in the order they were added.
std::vector<std::string> gripperTypes();

/// Register a gripper at run time (a plug-in, or a test's own gripper). `make` returns a fresh
/// instance; its name() becomes a valid gripper.type choice (the option's choices, schema and
/// forms list it from then on). Call it before configs are read or stages run (it is
/// thread-safe, but a config parsed earlier did not know the name). Throws Error when the name
/// is empty, not an identifier ([a-z0-9_]) or already registered.
void registerGripper(std::function<std::unique_ptr<Gripper>()> make);

/// Deterministic farthest-point subset of `n` candidates (over centres and axes; `length`
/// scales the axis term). Returns indices in selection order; ties break by index.
std::vector<int> farthestPointSubset(const std::vector<GraspCandidate>& candidates, int n,
                                     double length);

} // namespace gf
