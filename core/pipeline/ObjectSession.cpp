#include "core/pipeline/ObjectSession.h"

#include "core/common/Error.h"
#include "core/common/Rng.h"
#include "core/common/Sha256.h"
#include "core/dataset/Names.h"
#include "core/grippers/Gripper.h"
#include "core/mesh/Primitives.h"
#include "core/metrics/Metric.h"
#include "core/options/Options.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace gf {
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Content hash of a generated mesh: its vertex and face arrays, byte for byte.
std::string meshDigest(const TriMesh& m) {
    std::string bytes;
    bytes.append(reinterpret_cast<const char*>(m.vertices.data()),
                 m.vertices.size() * sizeof(Vec3));
    bytes.append(reinterpret_cast<const char*>(m.faces.data()), m.faces.size() * sizeof(Face));
    return sha256Hex(bytes);
}

} // namespace

std::string ObjectSource::sourceLabel() const {
    return builtin.empty() ? file.string() : "builtin:" + builtin;
}

std::string ObjectSource::datasetId() const {
    return id.empty() ? escapeIdSegment(name.empty() ? std::string("object") : name) : id;
}

std::vector<ObjectSource> demoObjects() {
    return {{"sphere", {}, "sphere"}, {"cube", {}, "cube"}, {"cylinder", {}, "cylinder"}};
}

TriMesh builtinMesh(const std::string& shape) {
    if (shape == "sphere")
        return primitives::sphere(0.03, 4);
    if (shape == "cube")
        return primitives::box(0.05, 0.05, 0.05, 8);
    if (shape == "cylinder")
        return primitives::cylinder(0.025, 0.10, 96, 8);
    throw Error("unknown built-in shape \"" + shape + "\" (expected sphere, cube or cylinder)");
}

std::string contentDigest(const ObjectSource& src) {
    if (!src.builtin.empty())
        return meshDigest(builtinMesh(src.builtin));
    std::error_code ec;
    if (!std::filesystem::is_regular_file(src.file, ec))
        return "";
    return sha256File(src.file);
}

double meshUnitScale(const std::string& units, const TriMesh& raw) {
    if (units == "m")
        return 1.0;
    if (units == "cm")
        return 0.01;
    if (units == "mm")
        return 0.001;
    if (units == "in")
        return 0.0254;
    if (units != "auto")
        throw ConfigError("config: mesh.units must be m, cm, mm, in or auto, got \"" + units +
                          "\"");
    // Graspable objects are 1 cm to 1 m across: a file whose coordinates span more than 3 units
    // is in millimetres (the unit of CAD exports and of YCB-style scans), else in metres.
    // Centimetre files are ambiguous with both and need mesh.units = cm.
    if (raw.vertices.empty())
        return 1.0;
    const double extent = (raw.bboxMax() - raw.bboxMin()).maxCoeff();
    return std::isfinite(extent) && extent > 3.0 ? 0.001 : 1.0;
}

std::vector<std::string> sizeWarnings(const Config& cfg, const TriMesh& mesh, double scale) {
    std::vector<std::string> out;
    if (mesh.vertices.empty())
        return out;
    Vec3 e = mesh.bboxMax() - mesh.bboxMin();
    std::sort(e.data(), e.data() + 3);
    auto m = [](double v) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.3g m", v);
        return std::string(buf);
    };
    char sc[32];
    std::snprintf(sc, sizeof sc, "%.3g", scale);
    const std::string hint = " (scale " + std::string(sc) + "; check mesh.units and mesh.scale)";
    const std::string& type = cfg.gripper.type;
    if (e[2] < 0.005)
        out.push_back("implausibly small for a grasp: " + m(e[2]) + " across" + hint);
    else if (e[2] > 5.0)
        out.push_back("implausibly large for a grasp: " + m(e[2]) + " across" + hint);
    if (type == "parallel_jaw" && e[0] > cfg.gripper.parallel_jaw.max_width)
        out.push_back("too big for the jaw: smallest bounding-box extent " + m(e[0]) +
                      " > gripper.parallel_jaw.max_width " + m(cfg.gripper.parallel_jaw.max_width) +
                      hint);
    else if (type == "three_finger" && e[0] > 2 * cfg.gripper.three_finger.max_aperture)
        out.push_back("too big for the fingers: smallest bounding-box extent " + m(e[0]) +
                      " > 2 x gripper.three_finger.max_aperture " +
                      m(2 * cfg.gripper.three_finger.max_aperture) + hint);
    else if (type == "vacuum" && e[1] < 2 * cfg.gripper.vacuum.cup_radius)
        out.push_back("narrower than the cup: " + m(e[1]) +
                      " across < 2 x gripper.vacuum.cup_radius " +
                      m(2 * cfg.gripper.vacuum.cup_radius) + hint);
    return out;
}

std::shared_ptr<const PreparedObject> ObjectSession::prepared(const Config& cfg,
                                                              const TaskContext& task) {
    const std::string h = configHash(cfg, Stage::Prepare);
    if (prepared_ && h == prepHash_)
        return prepared_;
    task.checkCancel();
    auto obj = std::make_shared<PreparedObject>();
    const auto t0 = std::chrono::steady_clock::now();
    TriMesh raw;
    if (!source_.builtin.empty()) {
        raw = builtinMesh(source_.builtin);
        obj->sha256 = knownDigest_.empty() ? meshDigest(raw) : knownDigest_;
    } else {
        // Load first: loadMesh refuses what is not a regular file (a FIFO would block the hash)
        // and runs assimp's formats in the isolated loader under the mesh.load_* limits.
        LoadOptions lo;
        lo.timeoutSeconds = cfg.mesh.load_timeout;
        lo.memoryBytes = cfg.mesh.load_memory * 1024.0 * 1024.0 * 1024.0;
        raw = loadMesh(source_.file, lo, task);
        obj->sha256 = knownDigest_.empty() ? sha256File(source_.file) : knownDigest_;
    }
    obj->loadSeconds = secondsSince(t0);
    const auto t1 = std::chrono::steady_clock::now();
    PrepareOptions po;
    po.scale = meshUnitScale(cfg.mesh.units, raw) * cfg.mesh.scale;
    if (cfg.mesh.fit_size > 0 && !raw.vertices.empty()) {
        const double extent = (raw.bboxMax() - raw.bboxMin()).maxCoeff();
        if (!(extent > 0) || !std::isfinite(extent))
            throw MeshError(source_.name + ": cannot fit a mesh of zero or undefined extent");
        po.scale = cfg.mesh.fit_size / extent;
    }
    po.orient = cfg.mesh.orient;
    po.density = cfg.physics.density;
    obj->scale = po.scale;
    obj->mesh = prepareMesh(std::move(raw), po, source_.name);
    obj->scene = std::make_unique<RayScene>(obj->mesh.mesh);
    obj->prepareSeconds = secondsSince(t1);
    // Per-object seeds derive from the global seed and the content hash, never from the
    // object's position in the input list: a sharded run equals a single run.
    obj->seed = deriveSeed(std::uint64_t(cfg.sampling.seed), digestPrefix(obj->sha256));
    timing = {};
    timing.load = obj->loadSeconds;
    timing.prepare = obj->prepareSeconds;
    prepared_ = std::move(obj);
    prepHash_ = h;
    count(Stage::Prepare);
    samples_.reset();
    selected_.reset();
    evaluated_.reset();
    poses_.clear();
    views_.clear();
    return prepared_;
}

std::shared_ptr<const SampleSet> ObjectSession::samples(const Config& cfg,
                                                        const TaskContext& task) {
    auto obj = prepared(cfg, task);
    const std::string h = configHash(cfg, Stage::Sample);
    if (samples_ && h == sampleHash_)
        return samples_;
    task.checkCancel();
    const auto t0 = std::chrono::steady_clock::now();
    samples_ = std::make_shared<SampleSet>(
        sampleSurface(obj->mesh, cfg.sampling, deriveSeed(obj->seed, "sampling"), task));
    timing.sample = secondsSince(t0);
    sampleHash_ = h;
    count(Stage::Sample);
    selected_.reset();
    evaluated_.reset();
    return samples_;
}

std::shared_ptr<const SelectionResult> ObjectSession::filtered(const Config& cfg,
                                                               const TaskContext& task) {
    auto obj = prepared(cfg, task);
    auto samp = samples(cfg, task);
    const std::string hs = configHash(cfg, Stage::Select) + (keepRejected_ ? "+r" : "");
    if (selected_ && hs == selectHash_)
        return selected_;
    task.checkCancel();
    auto gripper = makeGripper(cfg.gripper.type);
    if (!gripper)
        throw ConfigError("config: unknown gripper.type \"" + cfg.gripper.type + "\"");
    const auto t0 = std::chrono::steady_clock::now();
    SelectionInput in{obj->mesh,    *obj->scene, *samp, cfg, deriveSeed(obj->seed, "selection"),
                      keepRejected_};
    selected_ = std::make_shared<SelectionResult>(gripper->select(in, task));
    timing.select = secondsSince(t0);
    selectHash_ = hs;
    count(Stage::Select);
    evaluated_.reset();
    return selected_;
}

std::shared_ptr<const SelectionResult> ObjectSession::selection(const Config& cfg,
                                                                const TaskContext& task) {
    auto obj = prepared(cfg, task);
    auto sel = filtered(cfg, task);
    const std::string he = configHash(cfg, Stage::Evaluate) + (keepRejected_ ? "+r" : "");
    if (evaluated_ && he == evalHash_)
        return evaluated_;
    task.checkCancel();
    auto result = std::make_shared<SelectionResult>(*sel);
    MetricContext ctx{obj->mesh, *obj->scene, cfg, deriveSeed(obj->seed, "metrics")};
    std::shared_ptr<const CollisionModel> physics;
    if (needsPhysics(cfg, cfg.gripper.type)) {
        physics = collisionModel(cfg, task);
        ctx.physics = physics.get();
    }
    const auto t1 = std::chrono::steady_clock::now();
    evaluateMetrics(result->candidates, cfg.gripper.type, ctx, task);
    timing.evaluate = secondsSince(t1);
    evaluated_ = std::move(result);
    evalHash_ = he;
    count(Stage::Evaluate);
    return evaluated_;
}

std::shared_ptr<const CollisionModel> ObjectSession::collisionModel(const Config& cfg,
                                                                    const TaskContext& task) {
    auto obj = prepared(cfg, task);
    const std::string h = configHash(cfg, Stage::Collision);
    if (collision_ && h == collisionHash_)
        return collision_;
    task.checkCancel();
    try {
        collision_ = CollisionModel::build(obj->mesh, cfg, task);
    } catch (const Cancelled&) {
        throw;
    } catch (const Error& e) {
        throw Error(source_.name + ": " + e.what());
    }
    collisionHash_ = h;
    count(Stage::Collision);
    timing.collision = collision_->seconds();
    return collision_;
}

std::shared_ptr<const CollisionModel> ObjectSession::cachedCollisionModel(const Config& cfg) const {
    return collision_ && configHash(cfg, Stage::Collision) == collisionHash_ ? collision_ : nullptr;
}

std::vector<CameraPose> ObjectSession::cameraPoses(const Config& cfg, const TaskContext& task) {
    auto obj = prepared(cfg, task);
    const std::string h = configHash(cfg, Stage::Cameras);
    if (h != poseHash_ || poses_.empty()) {
        poses_ =
            sampleCameraPoses(obj->mesh.mass.com, cfg.render, deriveSeed(obj->seed, "cameras"));
        poseHash_ = h;
        count(Stage::Cameras);
    }
    return poses_;
}

void ObjectSession::dropView(int index) {
    if (index >= 0 && std::size_t(index) < views_.size())
        views_[std::size_t(index)] = {};
}

std::shared_ptr<const ViewResult> ObjectSession::view(const Config& cfg, int index,
                                                      const TaskContext& task) {
    auto obj = prepared(cfg, task);
    const auto poses = cameraPoses(cfg, task);
    if (index < 0 || index >= int(poses.size()))
        throw Error(source_.name + ": view " + std::to_string(index) + " does not exist (" +
                    std::to_string(poses.size()) + " views)");
    auto sel = selection(cfg, task);
    if (views_.size() != poses.size())
        views_.assign(poses.size(), {});
    CachedView& cv = views_[std::size_t(index)];
    // A view keeps its depth images while only label options or the candidates change.
    const std::string hd = configHash(cfg, Stage::Render);
    const std::string hl = configHash(cfg, Stage::Label) + (keepRejected_ ? "+r" : "");
    if (cv.result && cv.depthHash == hd && cv.labelHash == hl)
        return cv.result;
    task.checkCancel();
    const CameraIntrinsics K = CameraIntrinsics::fromConfig(cfg.camera);
    auto v = std::make_shared<ViewResult>();
    if (cv.result && cv.depthHash == hd) {
        // Only the candidates changed: keep the images, relabel.
        v->pose = cv.result->pose;
        v->clean = cv.result->clean;
        v->noisy = cv.result->noisy;
        v->renderSeconds = 0;
    } else {
        const auto t0 = std::chrono::steady_clock::now();
        v->pose = poses[std::size_t(index)];
        v->clean = DepthRenderer(*obj->scene).render(K, v->pose);
        v->noisy =
            cfg.render.noise == "none"
                ? v->clean
                : applyNoise(v->clean, cfg.render, K,
                             deriveSeed(deriveSeed(obj->seed, "noise"), std::uint64_t(index)));
        v->renderSeconds = secondsSince(t0);
        count(Stage::Render);
    }
    const auto t1 = std::chrono::steady_clock::now();
    v->grasps = labelView(sel->candidates, *obj->scene, K, v->pose, v->noisy, cfg.render);
    v->labelSeconds = secondsSince(t1);
    count(Stage::Label);
    cv = {hd, hl, v};
    return v;
}

} // namespace gf
