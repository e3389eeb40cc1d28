// Stage tags of Options.def drive ObjectSession's caches. Every option has a stage; changing any
// option recomputes exactly the stages downstream of its tag (nothing upstream), and what the
// session then serves equals a fresh computation with the changed config, so no tag is too late.
#include "core/grippers/ParallelJawGripper.h"
#include "core/mesh/Primitives.h"
#include "core/options/Options.h"
#include "core/physics/Physics.h"
#include "core/pipeline/ObjectSession.h"

#include <QtTest>

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

using namespace gf;
using nlohmann::json;

namespace {

/// A parallel jaw without a body model, as a plug-in gripper may be: its trials use cubic
/// fingertips of physics.finger_size (fingertipHand), the only grippers that option shapes.
class BodylessJaw : public ParallelJawGripper {
public:
    std::string name() const override { return "bodyless_jaw"; }
    GripperBody body(const GraspCandidate&, const Config&) const override { return {}; }
    GripperBody openBody(const Config&) const override { return {}; }
    PhysicsHand physicsHand(const GraspCandidate& c, const Config& cfg) const override {
        if (c.contacts.size() != 2)
            return PhysicsHand{{}, std::nullopt, friction(cfg)};
        const Vec3 d = (c.contacts[1] - c.contacts[0]).normalized();
        return fingertipHand(c, {d, -d}, cfg.physics.finger_size, friction(cfg));
    }
};

/// Exact text of the numbers (hex floats), so two digests are equal only for equal results.
struct Digest {
    std::ostringstream s;
    Digest& num(double v) {
        char buf[40];
        std::snprintf(buf, sizeof buf, "%a ", v);
        s << buf;
        return *this;
    }
    Digest& vec(const Vec3& v) { return num(v.x()).num(v.y()).num(v.z()); }
    Digest& text(const std::string& t) {
        s << t.size() << ':' << t << ' ';
        return *this;
    }
    std::string str() const { return s.str(); }
};

std::string digest(const PreparedObject& o) {
    Digest d;
    d.text(o.sha256).num(double(o.seed)).num(o.scale).vec(o.mesh.mass.com).num(o.mesh.mass.mass);
    for (const Vec3& v : o.mesh.mesh.vertices)
        d.vec(v);
    return d.str();
}

std::string digest(const SampleSet& s) {
    Digest d;
    d.text(s.method).num(s.minSpacing).num(s.poissonRadius);
    for (const auto& p : s.samples)
        d.vec(p.position).vec(p.normal).num(p.face).num(p.curvature);
    return d.str();
}

std::string digest(const SelectionResult& r) {
    Digest d;
    d.text(r.gripper).num(double(r.survivedBeforeCap)).num(r.earlyStopped);
    for (const auto& f : r.funnel)
        d.text(f.name).num(double(f.in)).num(double(f.out));
    for (const auto& c : r.candidates) {
        d.num(c.id).vec(c.center).vec(c.axis).vec(c.approach).num(c.width).text(c.mode);
        for (std::size_t k = 0; k < c.contacts.size(); ++k)
            d.vec(c.contacts[k]).vec(c.normals[k]);
        for (int a : c.freeApproaches)
            d.num(a);
        for (const auto& [name, v] : c.metrics)
            d.text(name).num(v);
        for (const auto& t : c.trials)
            d.vec(t.gravity).num(t.success).num(t.translation).num(t.rotation).text(t.result);
    }
    return d.str();
}

std::string digest(const CollisionModel& m) {
    Digest d;
    d.text(m.kind()).num(m.mass()).vec(m.com()).vec(m.principalInertia());
    for (const auto& p : m.pieces())
        for (const Vec3& v : p.vertices)
            d.vec(v);
    return d.str();
}

std::string digest(const std::vector<CameraPose>& poses) {
    Digest d;
    for (const auto& p : poses) {
        d.num(p.index).vec(p.target);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 4; ++j)
                d.num(p.T_world_camera.matrix()(i, j));
    }
    return d.str();
}

std::string depthDigest(const ViewResult& v) {
    Digest d;
    d.num(v.clean.width).num(v.clean.height);
    for (float z : v.clean.depth)
        d.num(z);
    for (float z : v.noisy.depth)
        d.num(z);
    return d.str();
}

std::string labelDigest(const ViewResult& v) {
    Digest d;
    for (const auto& g : v.grasps) {
        d.num(g.candidate).vec(g.center).vec(g.axis).vec(g.approach);
        for (std::size_t k = 0; k < g.contacts.size(); ++k)
            d.vec(g.contacts[k]).vec(g.normals[k]).num(g.pixels[k].x()).num(g.pixels[k].y());
        for (const auto& vis : g.visibility)
            d.num(vis.inFront).num(vis.inImage).num(vis.rayHit).num(vis.onDepth);
    }
    return d.str();
}

/// Everything a session serves for `cfg`, stage by stage (asking for every stage, the collision
/// model included, as the GUI does).
std::map<Stage, std::string> runAll(ObjectSession& s, const Config& cfg) {
    std::map<Stage, std::string> out;
    out[Stage::Prepare] = digest(*s.prepared(cfg));
    out[Stage::Sample] = digest(*s.samples(cfg));
    out[Stage::Select] = digest(*s.filtered(cfg));
    out[Stage::Collision] = digest(*s.collisionModel(cfg));
    out[Stage::Evaluate] = digest(*s.selection(cfg));
    out[Stage::Cameras] = digest(s.cameraPoses(cfg));
    std::string render, label;
    for (int v = 0; v < cfg.render.views; ++v) {
        const auto view = s.view(cfg, v);
        render += depthDigest(*view);
        label += labelDigest(*view);
    }
    out[Stage::Render] = render;
    out[Stage::Label] = label;
    return out;
}

/// A small, fast configuration in which `key` matters (its gripper, noise model, sampling
/// method or physics settings are the active ones).
Config baseFor(const std::string& key) {
    Config c;
    c.sampling.count = 80;
    c.selection.max_candidates = 3;
    c.selection.early_stop = 0; // the funnel counts every pair: each threshold shows in it
    c.render.views = 2;
    c.render.radius_min = 0.3;
    c.render.radius_max = 0.35;
    c.camera.width = 48;
    c.camera.height = 40;
    c.camera.fx = c.camera.fy = 120;
    c.metrics.robust_force_closure.samples = key.rfind("metrics.", 0) == 0 ? 16 : 4;
    c.metrics.robust_force_closure.normal_sigma = 20;
    c.metrics.enabled = {"force_closure",        "min_friction", "epsilon",
                         "robust_force_closure", "com_distance", "seal_quality",
                         "wrench_resistance"};
    auto starts = [&key](const char* p) { return key.rfind(p, 0) == 0; };
    if (starts("gripper.vacuum."))
        c.gripper.type = "vacuum";
    if (starts("gripper.three_finger."))
        c.gripper.type = "three_finger";
    if (starts("sampling.curvature."))
        c.sampling.method = "curvature";
    if (key == "render.gaussian_sigma")
        c.render.noise = "gaussian";
    if (starts("render.kinect."))
        c.render.noise = "kinect";
    if (starts("physics.") && key != "physics.density") {
        c.metrics.enabled.push_back("simulated_success");
        c.selection.max_candidates = 1;
        c.physics.hold_time = 0.1;
        c.physics.time_step = 0.002;
        // The paper's trial (20 N, no shake): there the grip drifts through the whole settle
        // phase, so settle_time shows; at the defaults the grip calms before it ends.
        c.physics.grip_force = 20.0;
        c.physics.shake_time = 0.0;
    }
    // The built-in grippers simulate their bodies' finger boxes; the cubic fingertips of
    // physics.finger_size are those of a gripper without a body.
    if (key == "physics.finger_size")
        c.gripper.type = "bodyless_jaw";
    // The three-finger hand's boxes shape only its trials (its selection checks finger lines).
    if (key == "gripper.three_finger.finger_width" ||
        key == "gripper.three_finger.finger_thickness" ||
        key == "gripper.three_finger.finger_reach") {
        c.metrics.enabled.push_back("simulated_success");
        c.selection.max_candidates = 1;
        c.physics.hold_time = 0.1;
        c.physics.time_step = 0.002;
    }
    // The jaw's finger boxes move by millimetres where they meet the L-shape: 80 samples give
    // no pair at those boundaries (the exact sweep keeps few pairs on its square faces), 1000 do.
    if (key == "gripper.parallel_jaw.finger_thickness" ||
        key == "gripper.parallel_jaw.finger_width" || key == "gripper.parallel_jaw.finger_reach")
        c.sampling.count = 1000;
    if (key == "physics.direction_count")
        c.physics.gravity_directions = "fibonacci";
    // The shake's shape matters only when there is a shake.
    if (key.rfind("physics.shake_", 0) == 0 && key != "physics.shake_time")
        c.physics.shake_time = 0.5;
    if (starts("physics.hacd_"))
        c.physics.collision = "hacd";
    // The box-like test needs both its volume and its depth rule to hold: each of the two
    // options is changed with the other rule out of the way.
    if (key == "physics.convexity_tolerance")
        c.physics.collision_convex_depth = 1.0;
    if (key == "physics.collision_convex_depth")
        c.physics.convexity_tolerance = 1.0;
    return c;
}

/// The object on which `key` has a visible effect: angle thresholds need curved surfaces, the
/// collision model a non-convex shape, expand grasps a hole.
ObjectSource objectFor(const std::string& key, const QString& dir) {
    auto starts = [&key](const char* p) { return key.rfind(p, 0) == 0; };
    if (key == "gripper.parallel_jaw.modes")
        return {"plate", (dir + "/plate.obj").toStdString(), ""};
    if (starts("physics.collision") || key == "physics.convexity_tolerance" ||
        starts("physics.hacd_"))
        return {"ell", (dir + "/ell.obj").toStdString(), ""};
    // The jaw's finger boxes matter where the body meets the mesh beside the contacts: the
    // L-shape's inner corner (no finger box ever touches a sphere).
    if (key == "gripper.parallel_jaw.finger_width" || key == "gripper.parallel_jaw.finger_reach")
        return {"ell", (dir + "/ell.obj").toStdString(), ""};
    // The open fingers' thickness matters where a neighbour stands beside the opened hand: two
    // blocks 1 cm apart, 4 cm apart at their centres.
    if (key == "gripper.parallel_jaw.finger_thickness")
        return {"blocks", (dir + "/blocks.obj").toStdString(), ""};
    if (starts("gripper.parallel_jaw.") || starts("gripper.three_finger."))
        return {"sphere", {}, "sphere"};
    if (starts("gripper.vacuum."))
        return {"cylinder", {}, "cylinder"};
    return {"cube", {}, "cube"};
}

void writeObj(const QString& path, const TriMesh& m) {
    std::ofstream out(path.toStdString());
    for (const Vec3& v : m.vertices)
        out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
    for (const Face& f : m.faces)
        out << "f " << f[0] + 1 << " " << f[1] + 1 << " " << f[2] + 1 << "\n";
}

/// Another valid value of `spec` than the one in `c`, one that changes what the option does.
json changedValue(const OptionSpec& spec, const Config& c) {
    static const std::map<std::string, json> special = {
        {"mesh.fit_size", 0.06},
        {"mesh.scale", 1.2},
        {"gripper.parallel_jaw.min_width", 0.01},
        {"camera.cx", 20.0},
        {"camera.cy", 17.0},
        {"physics.friction", 0.8},
        {"selection.max_candidates", 5},
        // Stop after 3 survivors (max_candidates 3): fewer pairs reach the funnel's end than
        // the 30 that an early_stop of 10 would wait for on the cube.
        {"selection.early_stop", 1.0},
        // Fingers 2.5 cm thick: a pair across one block opens the hand to 7 cm, its pad at the
        // gap's middle, 2 cm from the other block: only a finger thicker than 2 cm reaches it.
        {"gripper.parallel_jaw.finger_thickness", 0.025},
        {"gripper.parallel_jaw.max_width", 0.05},
        {"gripper.parallel_jaw.friction", 0.1},
        {"gripper.parallel_jaw.max_normal_angle", 5.0},
        {"gripper.three_finger.max_aperture", 0.025},
        {"gripper.three_finger.max_normal_plane_angle", 5.0},
        {"physics.convexity_tolerance", 0.5},
        {"gripper.vacuum.compliance", 0.001},
        {"gripper.vacuum.max_plane_deviation", 0.0002},
        {"gripper.vacuum.max_normal_angle", 1.0},
        {"gripper.three_finger.min_contact_angle", 59.0},
        {"gripper.three_finger.friction", 0.05},
        {"render.min_elevation", 0.0},
        {"physics.hacd_hull_vertices", 12},
        {"physics.collision", "hull"},
        {"physics.collision_convex_depth", 1.0},
        {"physics.collision_max_pieces", 1},
        {"physics.max_translation", 0.0},
        {"physics.max_rotation", 0.0},
        {"camera.near", 0.33},
        {"camera.far", 0.31},
        {"render.visibility_tolerance", 0.0},
        {"render.depth_tolerance", 0.0},
        {"render.kinect.shift_sigma", 2.0},
        {"render.kinect.edge_threshold", 0.002},
        {"metrics.robust_force_closure.samples", 9},
        {"metrics.robust_force_closure.position_sigma", 0.02},
        {"metrics.robust_force_closure.friction_sigma", 1.0},
    };
    if (const auto it = special.find(spec.key); it != special.end())
        return it->second;
    const json v = spec.get(c);
    switch (spec.kind) {
    case OptionKind::Integer: {
        const long long x = v.get<long long>();
        return x + 1 <= (long long)spec.max ? x + 1 : x - 1;
    }
    case OptionKind::Number: {
        const double x = v.get<double>();
        if (x == 0)
            return spec.min + 0.01 * (spec.max - spec.min);
        return x * 1.25 <= spec.max ? x * 1.25 : x * 0.8;
    }
    case OptionKind::Bool:
        return !v.get<bool>();
    case OptionKind::Enum: {
        const auto s = v.get<std::string>();
        const auto at = std::find(spec.choices.begin(), spec.choices.end(), s);
        return spec.choices[std::size_t(at - spec.choices.begin() + 1) % spec.choices.size()];
    }
    case OptionKind::List: {
        auto list = v.get<std::vector<std::string>>();
        for (const auto& ch : spec.choices)
            if (std::find(list.begin(), list.end(), ch) == list.end()) {
                list.push_back(ch);
                return list;
            }
        list.pop_back();
        return list;
    }
    }
    return v;
}

/// Options whose change does not show on the small test objects: the collision sweeps never hit
/// a convex object, the built-in shapes are oriented already, every antipodal pair on the sphere
/// is about as wide as the sphere, its inward normals lie in every contact plane through its
/// centre, the hold of a locked grip does not move it, and an L-shape decomposes into the same
/// two boxes for any HACD setting and any plane-cut budget, has fewer triangles than any
/// decimation target, boxes of 8 vertices, and a cached model is bit-identical to a fresh one.
/// The mesh loader's limits decide whether a load succeeds, never what it produces (and the
/// built-in shapes are not loaded at all).
const std::set<std::string>& noVisibleEffect() {
    static const std::set<std::string> keys = {
        "mesh.orient",
        "mesh.load_timeout",
        "mesh.load_memory",
        "gripper.parallel_jaw.min_width",
        "gripper.parallel_jaw.jaw_depth",
        "gripper.parallel_jaw.clearance",
        "gripper.vacuum.ring_samples",
        "gripper.vacuum.approach_length",
        "gripper.vacuum.clearance",
        "gripper.three_finger.max_normal_plane_angle",
        "gripper.three_finger.finger_length",
        "gripper.three_finger.finger_rays",
        "gripper.three_finger.clearance",
        "physics.hold_time",
        "physics.hacd_concavity",
        "physics.hacd_hull_vertices",
        "physics.collision_decimate",
        "physics.collision_piece_vertices",
        "physics.collision_volume_excess",
        "physics.collision_concavity",
        "physics.collision_cache",
    };
    return keys;
}

std::string stageList(StageMask m) {
    std::string out;
    for (int s = 0; s < kStageCount; ++s)
        if (m & stageBit(Stage(s)))
            out += std::string(out.empty() ? "" : "|") + stageName(Stage(s));
    return out;
}

} // namespace

class TestStageTags : public QObject {
    Q_OBJECT

    QTemporaryDir tmp_;

private slots:
    void initTestCase() {
        QVERIFY(tmp_.isValid());
        registerGripper([] { return std::make_unique<BodylessJaw>(); });
        writeObj(tmp_.path() + "/ell.obj", primitives::lShape(0.06, 0.02, 0.03));
        writeObj(tmp_.path() + "/plate.obj", primitives::plateWithHole(0.08, 0.02, 0.03));
        // Two 3 cm cubes, centres 7 cm apart along x (a 4 cm gap).
        TriMesh blocks;
        for (double cx : {-0.035, 0.035}) {
            const TriMesh b = primitives::box(0.03, 0.03, 0.03);
            const int base = int(blocks.vertices.size());
            for (const Vec3& v : b.vertices)
                blocks.vertices.push_back(v + Vec3(cx, 0, 0));
            for (const Face& f : b.faces)
                blocks.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
        }
        writeObj(tmp_.path() + "/blocks.obj", blocks);
    }

    void everyOptionHasAStage() {
        for (const auto& o : optionTable()) {
            QVERIFY2(o.stages != 0, qPrintable(QString::fromStdString(
                                        o.key + ": no stage (or an unknown stage name) in "
                                                "Options.def")));
            QVERIFY2(o.stages < (1u << kStageCount), o.key.c_str());
        }
    }

    void stageGraphIsOrdered() {
        // Every stage reads only earlier stages (the enum is a topological order), and the
        // downstream sets are what docs/ARCHITECTURE.md draws.
        for (int s = 0; s < kStageCount; ++s)
            QVERIFY(stageInputs(Stage(s)) < stageBit(Stage(s)));
        QCOMPARE(stageList(stageDownstream(stageBit(Stage::Select))),
                 std::string("select|evaluate|label|export"));
        QCOMPARE(stageList(stageDownstream(stageBit(Stage::Collision))),
                 std::string("collision|evaluate|label|export"));
        QCOMPARE(stageList(stageDownstream(stageBit(Stage::Cameras))),
                 std::string("cameras|render|label|export"));
        QCOMPARE(stageList(stageDownstream(stageBit(Stage::Prepare))),
                 std::string("prepare|sample|select|collision|evaluate|cameras|render|label|"
                             "export"));
        QCOMPARE(stageList(stageUpstream(Stage::Label)),
                 std::string("prepare|sample|select|collision|evaluate|cameras|render|label"));
        Stage st{};
        QVERIFY(parseStage("collision", st) && st == Stage::Collision);
        QVERIFY(!parseStage("rendering", st));
    }

    void stageHashCoversExactlyItsUpstreamOptions() {
        // The export stage sees every option: its hash is the whole-config hash of the resume
        // key; the prepare stage sees only prepare-tagged options.
        QCOMPARE(stageOptions(Stage::Export).size(), optionTable().size());
        QCOMPARE(configHash(Config(), Stage::Export), configHash(Config()));
        for (const OptionSpec* o : stageOptions(Stage::Prepare))
            QCOMPARE(o->stages, stageBit(Stage::Prepare));
        Config a, b;
        b.render.visibility = "all";
        QCOMPARE(configHash(a, Stage::Render), configHash(b, Stage::Render));
        QVERIFY(configHash(a, Stage::Label) != configHash(b, Stage::Label));
    }

    void changingAnyOptionRecomputesExactlyItsStages() {
        int checked = 0;
        for (const auto& spec : optionTable()) {
            const QByteArray key = QByteArray::fromStdString(spec.key);
            const Config base = baseFor(spec.key);
            const ObjectSource object = objectFor(spec.key, tmp_.path());
            Config changed = base;
            const json value = changedValue(spec, base);
            validateOption(spec, value);
            spec.set(changed, value);
            QVERIFY2(!(changed == base), key.constData());

            ObjectSession cached(object);
            runAll(cached, base);
            std::array<int, kStageCount> before{};
            for (int s = 0; s < kStageCount; ++s)
                before[std::size_t(s)] = cached.computations(Stage(s));
            std::map<Stage, std::string> served;
            try {
                served = runAll(cached, changed);
            } catch (const std::exception& e) {
                QFAIL(qPrintable(
                    QString("%1 (tag %2): the cached session failed: %3")
                        .arg(key.constData(), stageList(spec.stages).c_str(), e.what())));
            }

            // Exactly the tagged stages and those downstream of them ran again.
            const StageMask expect = stageDownstream(spec.stages);
            for (int s = 0; s < kStageCount; ++s) {
                const Stage st = Stage(s);
                if (st == Stage::Export)
                    continue; // written by the exporter, not cached by the session
                const bool ran = cached.computations(st) > before[std::size_t(s)];
                const bool should = (expect & stageBit(st)) != 0;
                QVERIFY2(ran == should,
                         qPrintable(QString("%1 (tag %2): stage %3 %4")
                                        .arg(key.constData(), stageList(spec.stages).c_str(),
                                             stageName(st),
                                             should ? "was not recomputed" : "was recomputed")));
            }
            // What the cache serves equals a fresh session's result for the changed config.
            ObjectSession fresh(object);
            const auto truth = runAll(fresh, changed);
            // The tag is not too early either: the change shows in the tagged stage's output.
            ObjectSession reference(object);
            const auto old = runAll(reference, base);
            for (int s = 0; s < kStageCount; ++s)
                if ((spec.stages & stageBit(Stage(s))) && Stage(s) != Stage::Export &&
                    !noVisibleEffect().count(spec.key))
                    QVERIFY2(old.at(Stage(s)) != truth.at(Stage(s)),
                             qPrintable(QString("%1 (tag %2): changing it does not change stage "
                                                "%3; is the tag too early?")
                                            .arg(key.constData(), stageList(spec.stages).c_str(),
                                                 stageName(Stage(s)))));
            for (const auto& [st, d] : truth)
                QVERIFY2(served.at(st) == d,
                         qPrintable(QString("%1 (tag %2): stage %3 served a stale result")
                                        .arg(key.constData(), stageList(spec.stages).c_str(),
                                             stageName(st))));
            ++checked;
        }
        QCOMPARE(checked, int(optionTable().size()));
    }
};

QTEST_APPLESS_MAIN(TestStageTags)
#include "test_stage_tags.moc"
