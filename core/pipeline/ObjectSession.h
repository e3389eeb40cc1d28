// The chain of pure stages for one object, cached: the stages of core/options/Stage.h,
//   prepare -> sample -> select -> evaluate (with the collision model, built from prepare)
//   prepare -> cameras -> render views -> label views (with the evaluated candidates)
// Each stage's output is kept under configHash(cfg, stage), the hash of every option tagged in
// Options.def with that stage or one upstream of it, so changing a rendering parameter never
// resamples and changing a selection threshold never reloads. The GUI keeps one session per object
// and asks for what it shows; the batch exporter asks for everything once. Thread-compatible: one
// thread at a time per session (the GUI works on a copy of the config in a worker).
#pragma once

#include "core/common/Task.h"
#include "core/geometry/RayScene.h"
#include "core/grasp/Candidate.h"
#include "core/mesh/Mesh.h"
#include "core/options/Config.h"
#include "core/options/Stage.h"
#include "core/physics/Physics.h"
#include "core/render/DepthRenderer.h"
#include "core/render/Visibility.h"
#include "core/sampling/Sampler.h"

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace gf {

/// Where an object comes from: a mesh file, or a built-in analytic shape.
struct ObjectSource {
    std::string name;           ///< display name (file stem; need not be unique)
    std::filesystem::path file; ///< empty for built-in shapes
    std::string builtin;        ///< "sphere", "cube", "cylinder" (demo shapes) or empty
    /// The dataset id (docs/DATASET.md, "Object ids"): unique, stable, file-safe; empty = the
    /// escaped name.
    std::string id = {};
    std::string sourceLabel() const; ///< file path, or "builtin:<shape>"
    std::string datasetId() const;   ///< id, or the escaped name when id is empty
};

/// The three demo shapes of the paper, in metres: sphere r 0.03, cube edge 0.05, cylinder
/// r 0.025 h 0.10.
std::vector<ObjectSource> demoObjects();
/// The mesh of a built-in shape; throws Error for an unknown name.
TriMesh builtinMesh(const std::string& shape);
/// What PreparedObject::sha256 of `src` will be: the SHA-256 of the file's bytes, or of the
/// generated mesh of a built-in shape; empty for a path that is not a regular file (reading a
/// FIFO would block; the load then names what it is).
std::string contentDigest(const ObjectSource& src);

/// Metres per mesh unit for mesh.units ("m", "cm", "mm", "in", or "auto": 1 when the largest
/// bounding-box extent of `raw` is at most 3 units, else 0.001). Throws ConfigError for another.
double meshUnitScale(const std::string& units, const TriMesh& raw);
/// Warnings for an object whose size (the prepared mesh, metres) is implausible for the gripper
/// of `cfg` or for any grasp: too big for the jaw or the fingers, narrower than the cup, smaller
/// than 5 mm or larger than 5 m across. Each names the size, the limit and the keys to check.
std::vector<std::string> sizeWarnings(const Config& cfg, const TriMesh& mesh, double scale);

struct PreparedObject {
    PreparedMesh mesh;
    std::string sha256;     ///< of the file bytes, or of the generated mesh for built-ins
    std::uint64_t seed = 0; ///< object seed: deriveSeed(sampling.seed, sha256 prefix)
    double scale = 1.0;     ///< the scale applied (mesh.units x mesh.scale, or mesh.fit_size)
    std::unique_ptr<RayScene> scene;
    double loadSeconds = 0, prepareSeconds = 0;
};

struct ViewResult {
    CameraPose pose;
    DepthImage clean;
    DepthImage noisy; ///< equals clean when render.noise is none
    std::vector<ViewGrasp> grasps;
    double renderSeconds = 0, labelSeconds = 0;
};

class ObjectSession {
public:
    explicit ObjectSession(ObjectSource source) : source_(std::move(source)) {}

    const ObjectSource& source() const { return source_; }

    /// The source's contentDigest, already computed by the caller (the batch exporter needs it
    /// before loading, for --resume): prepared() then uses it instead of reading the file a
    /// second time.
    void setContentDigest(std::string sha256) { knownDigest_ = std::move(sha256); }

    /// Each call recomputes its stage only when its options (or an upstream stage) changed.
    std::shared_ptr<const PreparedObject> prepared(const Config& cfg,
                                                   const TaskContext& task = noTask());
    std::shared_ptr<const SampleSet> samples(const Config& cfg, const TaskContext& task = noTask());
    /// Selection through the gripper's filters only, metrics not yet evaluated (the GUI draws
    /// these first: metrics can take several times longer than the filters).
    std::shared_ptr<const SelectionResult> filtered(const Config& cfg,
                                                    const TaskContext& task = noTask());
    /// Selection with every enabled metric evaluated on the kept candidates.
    std::shared_ptr<const SelectionResult> selection(const Config& cfg,
                                                     const TaskContext& task = noTask());
    /// The physics collision model (hull or HACD decomposition), built once per mesh and
    /// collision settings; selection() asks for it only when a physics metric is enabled.
    std::shared_ptr<const CollisionModel> collisionModel(const Config& cfg,
                                                         const TaskContext& task = noTask());
    /// The collision model already built for `cfg`'s collision settings, or null (never builds).
    std::shared_ptr<const CollisionModel> cachedCollisionModel(const Config& cfg) const;
    std::vector<CameraPose> cameraPoses(const Config& cfg, const TaskContext& task = noTask());
    /// One view (depth, noise, labels); views are cached individually.
    std::shared_ptr<const ViewResult> view(const Config& cfg, int index,
                                           const TaskContext& task = noTask());

    /// Forget the cached images and labels of one view (the batch exporter streams views and
    /// keeps none of them; the next view(index) renders it again).
    void dropView(int index);

    /// Record rejected pairs in selection() (GUI only; costs memory).
    void setKeepRejected(bool keep) { keepRejected_ = keep; }

    /// Seconds spent in the last computation of each stage (0 when served from cache).
    struct Timing {
        double load = 0, prepare = 0, sample = 0, select = 0, evaluate = 0;
        double collision = 0; ///< collision model (convex hull or decomposition)
    } timing;

    /// How often each stage was computed rather than served from the cache (render and label
    /// count once per view; export is not a session stage and stays 0).
    int computations(Stage stage) const { return computed_[std::size_t(stage)]; }

private:
    ObjectSource source_;
    std::string knownDigest_;
    bool keepRejected_ = false;
    std::array<int, kStageCount> computed_{};
    void count(Stage s) { ++computed_[std::size_t(s)]; }
    std::string prepHash_, sampleHash_, selectHash_, evalHash_, poseHash_;
    std::shared_ptr<PreparedObject> prepared_;
    std::shared_ptr<SampleSet> samples_;
    std::shared_ptr<SelectionResult> selected_;  ///< filters only
    std::shared_ptr<SelectionResult> evaluated_; ///< with metrics
    std::string collisionHash_;
    std::shared_ptr<const CollisionModel> collision_;
    std::vector<CameraPose> poses_;
    struct CachedView {
        std::string depthHash, labelHash;
        std::shared_ptr<ViewResult> result;
    };
    std::vector<CachedView> views_;
};

} // namespace gf
