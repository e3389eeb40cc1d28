#include "core/dataset/Records.h"
#include "core/dataset/GripperBodyFile.h"

#include "core/common/Error.h"
#include "core/grippers/Gripper.h"
#include "core/metrics/Metric.h"
#include "core/render/Camera.h"

#include <algorithm>
#include <cmath>

namespace gf {

using nlohmann::json;

double roundSignificant(double v) {
    if (v == 0 || !std::isfinite(v))
        return v;
    const double e = std::floor(std::log10(std::abs(v)));
    return roundTo(v, std::pow(10.0, e - 6));
}

double roundTo(double v, double q) {
    // Divide by the (exact) inverse power of ten rather than multiply by the quantum: the
    // result is then the double nearest to the decimal, which prints in its shortest form
    // ("0.0597702", not "0.059770199999999996").
    const double inv = std::round(1.0 / q);
    const double r =
        q < 1 && std::abs(inv * q - 1) < 1e-12 ? std::round(v * inv) / inv : std::round(v / q) * q;
    return r == 0 ? 0.0 : r; // no "-0"
}

json jsonVec(const Vec3& v, double q) {
    return json::array({roundTo(v.x(), q), roundTo(v.y(), q), roundTo(v.z(), q)});
}

json jsonMatrix(const Mat4& M) {
    json T = json::array();
    for (int i = 0; i < 4; ++i)
        T.push_back(
            json::array({roundTo(M(i, 0), quantum::kMatrix), roundTo(M(i, 1), quantum::kMatrix),
                         roundTo(M(i, 2), quantum::kMatrix), roundTo(M(i, 3), quantum::kMatrix)}));
    return T;
}

json objectRecord(double scale, const PreparedMesh& mesh, const SampleSet& samples,
                  const SelectionResult& sel) {
    using namespace quantum;
    const MeshReport& r = mesh.report;
    const MassProperties& m = mesh.mass;
    json o;
    o["scale"] = scale;
    o["mesh"] = {{"triangles", r.triangles},
                 {"vertices", r.vertices},
                 {"components", r.components},
                 {"closed", r.closed},
                 {"non_manifold_edges", r.nonManifoldEdges},
                 {"boundary_edges", r.boundaryEdges},
                 {"self_intersections", r.selfIntersections},
                 {"removed_degenerate_faces", r.removedDegenerate},
                 {"removed_duplicate_faces", r.removedDuplicate},
                 {"welded_vertices", r.weldedVertices},
                 {"reoriented", r.reoriented},
                 {"surface_area", roundSignificant(r.surfaceArea)},
                 {"volume", roundSignificant(r.volume)},
                 {"bbox_min", jsonVec(r.bboxMin, kPosition)},
                 {"bbox_max", jsonVec(r.bboxMax, kPosition)},
                 {"bbox_diagonal", roundTo(r.bboxDiagonal, kPosition)},
                 {"warnings", r.warnings}};
    // Only on meshes above the exact limit, so the records of every other mesh stay as they were.
    if (r.selfIntersectionsSampled > 0)
        o["mesh"]["self_intersections_sampled"] = roundSignificant(r.selfIntersectionsSampled);
    o["center_of_mass"] = jsonVec(m.com, kPosition);
    o["com_method"] = m.comMethod;
    o["mass"] = roundSignificant(m.mass);
    json inertia = json::array();
    for (int i = 0; i < 3; ++i)
        inertia.push_back(
            json::array({roundSignificant(m.inertia(i, 0)), roundSignificant(m.inertia(i, 1)),
                         roundSignificant(m.inertia(i, 2))}));
    o["inertia"] = inertia;
    o["characteristic_length"] = roundTo(m.characteristicLength, kPosition);
    o["sample_count"] = samples.samples.size();
    o["sampling"] = {{"method", samples.method},
                     {"min_spacing", roundTo(samples.minSpacing, kPosition)},
                     {"mean_nearest", roundTo(samples.meanNearest, kPosition)},
                     {"poisson_radius", roundTo(samples.poissonRadius, kPosition)}};
    o["gripper"] = sel.gripper;
    json funnel = json::array();
    for (const auto& f : sel.funnel)
        funnel.push_back({{"filter", f.name}, {"in", f.in}, {"out", f.out}});
    o["funnel"] = funnel;
    o["survived_before_cap"] = sel.survivedBeforeCap;
    o["early_stopped"] = sel.earlyStopped;
    return o;
}

json metricCatalogue(const Config& cfg) {
    json cat = json::array();
    for (const auto& metric : metricRegistry()) {
        const MetricInfo info = metric->info();
        const bool enabled = std::find(cfg.metrics.enabled.begin(), cfg.metrics.enabled.end(),
                                       info.name) != cfg.metrics.enabled.end();
        const bool applies = std::find(info.grippers.begin(), info.grippers.end(),
                                       cfg.gripper.type) != info.grippers.end();
        if (!enabled || !applies) // evaluateMetrics skips it: no value in any grasp
            continue;
        cat.push_back({{"name", info.name},
                       {"definition", info.definition},
                       {"range", json::array({info.min, std::isfinite(info.max) ? json(info.max)
                                                                                : json(nullptr)})},
                       {"higher_is_better", info.higherIsBetter},
                       {"unit", info.unit},
                       {"grippers", info.grippers}});
    }
    return cat;
}

json cameraRecord(const Config& cfg) {
    const CameraIntrinsics K = CameraIntrinsics::fromConfig(cfg.camera);
    const Mat3 k = K.K();
    json kj = json::array();
    for (int i = 0; i < 3; ++i)
        kj.push_back(json::array({k(i, 0), k(i, 1), k(i, 2)}));
    return {
        {"width", K.width},
        {"height", K.height},
        {"fx", K.fx},
        {"fy", K.fy},
        {"cx", K.cx},
        {"cy", K.cy},
        {"K", kj},
        {"near", K.near},
        {"far", K.far},
        {"depth_scale", cfg.export_.depth_scale},
        {"frame", "opencv: x right, y down, z forward; pixel (i, j) covers [i, i+1) x [j, j+1)"},
        {"depth", "z-depth in metres; 0 = no return"},
        {"T_world_camera", "maps camera coordinates to object (world) coordinates"}};
}

json gripperRecord(const Config& cfg) {
    const Gripper* gripper = findGripper(cfg.gripper.type);
    if (!gripper)
        throw Error("unknown gripper type \"" + cfg.gripper.type + "\" (no gripper frame)");
    const GripperFrameInfo f = gripper->frame();
    json g = {{"type", cfg.gripper.type},
              {"frame",
               {{"origin", f.origin},
                {"x", f.x},
                {"y", f.y},
                {"z", f.z},
                {"approach_sign", f.approach},
                {"handedness", "right-handed, orthonormal: y = z x x"},
                {"T_object_gripper", "maps gripper coordinates to object coordinates; columns "
                                     "x, y, z, origin"},
                {"T_camera_gripper", "T_world_camera^-1 * T_object_gripper (not stored)"}}},
              {"free_approaches", f.freeApproaches},
              {"graspnet", f.graspnet},
              {"acronym", f.acronym}};
    for (const auto& [name, value] : gripper->recordParameters(cfg)) {
        // Counts are written as integers.
        if (value == std::floor(value) && std::fabs(value) < 9007199254740992.0)
            g[name] = (long long)value;
        else
            g[name] = value;
    }
    if (json body = gripperBodyRecord(cfg); !body.is_null())
        g["body"] = std::move(body);
    return g;
}

} // namespace gf
