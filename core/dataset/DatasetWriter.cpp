#include "core/dataset/DatasetWriter.h"

#include "core/grippers/Gripper.h"
#include "core/metrics/Metric.h"
#include "core/options/Options.h"
#include "core/render/Camera.h"

#include <cmath>

namespace gf {

using nlohmann::json;

namespace {
constexpr double kPos = 1e-7;  // positions, metres
constexpr double kUnit = 1e-7; // unit vectors
constexpr double kPix = 1e-4;  // pixels
constexpr double kMat = 1e-9;  // pose matrices

/// 7 significant digits: enough for any metric, short to print.
double roundSignificant(double v) {
    if (v == 0 || !std::isfinite(v))
        return v;
    const double e = std::floor(std::log10(std::abs(v)));
    return roundTo(v, std::pow(10.0, e - 6));
}

json metricsJson(const std::map<std::string, double>& m) {
    json j = json::object();
    for (const auto& [k, v] : m)
        j[k] = std::isfinite(v) ? json(roundSignificant(v)) : json(nullptr);
    return j;
}

json vecList(const std::vector<Vec3>& v, double q) {
    json a = json::array();
    for (const auto& x : v)
        a.push_back(jsonVec(x, q));
    return a;
}
/// The geometry of a grasp, in whichever frame the vectors are given (object or camera).
void addGeometry(json& j, const std::vector<Vec3>& contacts, const std::vector<Vec3>& normals,
                 const Vec3& center, const Vec3& axis, const Vec3& approach) {
    j["contacts"] = vecList(contacts, kPos);
    j["normals"] = vecList(normals, kUnit);
    j["center"] = jsonVec(center, kPos);
    j["axis"] = jsonVec(axis, kUnit);
    j["approach"] = jsonVec(approach, kUnit);
}
} // namespace

double roundTo(double v, double quantum) {
    // Divide by the (exact) inverse power of ten rather than multiply by the quantum: the
    // result is then the double nearest to the decimal, which prints in its shortest form
    // ("0.0597702", not "0.059770199999999996").
    const double inv = std::round(1.0 / quantum);
    const double r = quantum < 1 && std::abs(inv * quantum - 1) < 1e-12
                         ? std::round(v * inv) / inv
                         : std::round(v / quantum) * quantum;
    return r == 0 ? 0.0 : r; // no "-0"
}

json jsonVec(const Vec3& v, double quantum) {
    return json::array({roundTo(v.x(), quantum), roundTo(v.y(), quantum), roundTo(v.z(), quantum)});
}

json objectRecord(const ObjectIdentity& who, const PreparedMesh& mesh, const SampleSet& samples,
                  const SelectionResult& sel) {
    const MeshReport& r = mesh.report;
    const MassProperties& m = mesh.mass;
    json o;
    o["id"] = who.id;
    o["name"] = who.name;
    o["source"] = who.source;
    o["sha256"] = who.sha256;
    o["scale"] = who.scale;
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
                 {"bbox_min", jsonVec(r.bboxMin, kPos)},
                 {"bbox_max", jsonVec(r.bboxMax, kPos)},
                 {"bbox_diagonal", roundTo(r.bboxDiagonal, kPos)},
                 {"warnings", r.warnings}};
    o["center_of_mass"] = jsonVec(m.com, kPos);
    o["com_method"] = m.comMethod;
    o["mass"] = roundSignificant(m.mass);
    json inertia = json::array();
    for (int i = 0; i < 3; ++i)
        inertia.push_back(
            json::array({roundSignificant(m.inertia(i, 0)), roundSignificant(m.inertia(i, 1)),
                         roundSignificant(m.inertia(i, 2))}));
    o["inertia"] = inertia;
    o["characteristic_length"] = roundTo(m.characteristicLength, kPos);
    o["sample_count"] = samples.samples.size();
    o["sampling"] = {{"method", samples.method},
                     {"min_spacing", roundTo(samples.minSpacing, kPos)},
                     {"mean_nearest", roundTo(samples.meanNearest, kPos)},
                     {"poisson_radius", roundTo(samples.poissonRadius, kPos)}};
    o["gripper"] = sel.gripper;
    json funnel = json::array();
    for (const auto& f : sel.funnel)
        funnel.push_back({{"filter", f.name}, {"in", f.in}, {"out", f.out}});
    o["funnel"] = funnel;
    o["survived_before_cap"] = sel.survivedBeforeCap;
    o["early_stopped"] = sel.earlyStopped;
    json cands = json::array();
    for (const auto& c : sel.candidates) {
        json cj;
        cj["id"] = c.id;
        addGeometry(cj, c.contacts, c.normals, c.center, c.axis, c.approach);
        if (!c.mode.empty()) {
            cj["width"] = roundTo(c.width, kPos);
            cj["mode"] = c.mode;
        }
        cj["free_approaches"] = c.freeApproaches;
        cj["metrics"] = metricsJson(c.metrics);
        if (!c.trials.empty()) {
            json trials = json::array();
            for (const TrialOutcome& t : c.trials)
                trials.push_back({{"gravity", jsonVec(t.gravity, kUnit)},
                                  {"success", t.success},
                                  {"result", t.result},
                                  {"translation", roundTo(t.translation, kPos)},
                                  {"rotation", roundTo(t.rotation, 1e-4)}});
            cj["trials"] = std::move(trials);
        }
        cj["status"] = c.status;
        cands.push_back(std::move(cj));
    }
    o["candidates"] = std::move(cands);
    return o;
}

json imageRecord(int objectId, const std::string& objectName, const Config& cfg,
                 const CameraPose& pose, const std::vector<ViewGrasp>& viewGrasps,
                 const ViewFiles& files, const SelectionResult& sel) {
    json im;
    im["file"] = files.png.empty() ? files.exr : files.png;
    if (!files.png.empty())
        im["png"] = files.png;
    if (!files.exr.empty())
        im["exr"] = files.exr;
    if (!files.points.empty())
        im["points"] = files.points;
    if (!files.cleanPng.empty())
        im["clean_png"] = files.cleanPng;
    if (!files.cleanExr.empty())
        im["clean_exr"] = files.cleanExr;
    im["object_id"] = objectId;
    im["object"] = objectName;
    im["view"] = pose.index;
    json T = json::array();
    const Mat4 M = pose.T_world_camera.matrix();
    for (int i = 0; i < 4; ++i)
        T.push_back(json::array({roundTo(M(i, 0), kMat), roundTo(M(i, 1), kMat),
                                 roundTo(M(i, 2), kMat), roundTo(M(i, 3), kMat)}));
    im["T_world_camera"] = T;
    im["noise"] = cfg.render.noise;
    json grasps = json::array();
    for (const auto& g : viewGrasps) {
        const GraspCandidate& c = sel.candidates[std::size_t(g.index)];
        json gj;
        gj["candidate"] = g.candidate;
        addGeometry(gj, g.contacts, g.normals, g.center, g.axis, g.approach);
        json px = json::array(), vis = json::array();
        for (std::size_t k = 0; k < g.pixels.size(); ++k) {
            px.push_back(
                json::array({roundTo(g.pixels[k].x(), kPix), roundTo(g.pixels[k].y(), kPix)}));
            vis.push_back(g.visibility[k].visible());
        }
        gj["pixels"] = px;
        gj["visible"] = vis;
        if (!c.mode.empty())
            gj["width"] = roundTo(c.width, kPos);
        gj["metrics"] = metricsJson(c.metrics);
        grasps.push_back(std::move(gj));
    }
    im["grasps"] = std::move(grasps);
    return im;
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
        {"depth", "z-depth in metres; 0 = no return"}};
}

json datasetDocument(const Config& cfg, const json& objects, const json& images,
                     const json& failures, bool complete) {
    json doc;
    doc["format"] = kDatasetFormat;
    doc["version"] = kDatasetVersion;
    doc["generator"] = {{"name", "graspforge"}, {"version", GRASPFORGE_VERSION}};
    doc["complete"] = complete;
    doc["config"] = configToJson(resolvedConfig(cfg));
    doc["metrics"] = metricCatalogue(cfg);
    doc["camera"] = cameraRecord(cfg);
    doc["objects"] = objects;
    doc["images"] = images;
    doc["failures"] = failures;
    return doc;
}

std::string serializeDataset(const json& doc, int indent) {
    return doc.dump(indent < 0 ? -1 : indent) + "\n";
}

} // namespace gf
