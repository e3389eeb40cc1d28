// A fourth gripper that exists only in this file: a two-finger "pinch" that grips each sample and
// the point straight through the object behind it. Registered at run time by one call, it is
// selected by the shared driver, evaluated by every metric its contact model admits (the friction
// metrics, not the cup's), simulated in physics and exported through the real pipeline, with no
// other file of the project naming it. Known answers: on a sphere every pinch runs through the
// centre (width = diameter, force closure, zero lever), on the demo cylinder the 0.10 m cap-to-cap
// pinches are wider than the opening, and the sphere pinched through its centre holds in every
// gravity direction.
#include "core/common/Error.h"
#include "core/geometry/RayScene.h"
#include "core/grasp/Wrench.h"
#include "core/grippers/Gripper.h"
#include "core/grippers/internal/SelectionDriver.h"
#include "core/mesh/Primitives.h"
#include "core/metrics/Metric.h"
#include "core/options/Options.h"
#include "core/physics/Physics.h"
#include "core/pipeline/BatchExporter.h"
#include "core/pipeline/ObjectSession.h"

// TBB before Qt: Qt's `emit` macro breaks tbb/profiling.h.
#include <tbb/task_arena.h>

#include <nlohmann/json.hpp>

#include <QTemporaryDir>
#include <QtTest>

#include "support/CandidateIds.h"
#include "support/DatasetReader.h"
#include "support/Fixtures.h"
#include "support/JsonSchema.h"

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

using namespace gf;
using nlohmann::json;

namespace {

/// The pinch: parameterless (a test cannot add options), two fingertips.
class PinchGripper : public Gripper {
public:
    static constexpr double kOpening = 0.08; ///< m, widest pinch
    static constexpr double kFriction = 0.6;

    std::string name() const override { return "pinch"; }
    int contactCount() const override { return 2; }
    std::string description() const override {
        return "Pinch: two fingertips grip a sample and the surface straight behind it";
    }
    std::vector<FilterStats> filters() const override {
        return {{"through_search", "One ray along the inward normal of each sample", 0, 0, 0},
                {"opening", "The two contacts at most 0.08 m apart", 0, 0, 0},
                {"force_closure", "Both contacts in force closure at mu 0.6", 0, 0, 0}};
    }

    struct Proposal {
        int sample = 0;
        Vec3 p, n, q, m; ///< contacts and their outward normals
    };
    struct Search {
        using Proposal = PinchGripper::Proposal;
        const selection::SampleArrays& a;
        const RayScene& scene;
        bool generate(int i, std::vector<Proposal>& out) const {
            if (!a.valid[std::size_t(i)])
                return false;
            const Vec3 p = a.pos[std::size_t(i)], n = a.nrm[std::size_t(i)];
            const RayHit h = scene.intersect(p, -n, 1e-6, 1.0);
            if (!h.hit || !(h.normal.dot(-n) > 0))
                return false;
            out.push_back({i, p, n, p - n * h.t, h.normal});
            return true;
        }
        bool pass(int filter, Proposal& r) const {
            if (filter == 1)
                return (r.q - r.p).norm() <= kOpening;
            return twoContactForceClosure(r.p, -r.n, r.q, -r.m, kFriction);
        }
        selection::CandidateKey key(const Proposal& r) const { return {{r.sample, -1, -1}, 0}; }
        Vec3 capCenter(const Proposal& r) const { return 0.5 * (r.p + r.q); }
        Vec3 capAxis(const Proposal& r) const { return (r.q - r.p).normalized(); }
        void fill(const Proposal& r, GraspCandidate& c) const {
            c.contacts = {r.p, r.q};
            c.normals = {r.n, r.m};
            c.samples = {r.sample, -1};
            c.center = 0.5 * (r.p + r.q);
            c.axis = (r.q - r.p).normalized();
            c.approach = anyPerpendicular(c.axis);
            c.width = (r.q - r.p).norm();
            c.freeApproaches = {0};
        }
    };
    SelectionResult select(const SelectionInput& in, const TaskContext& task) const override {
        return selection::runSelection(*this, in, task, [&](const selection::SampleArrays& a) {
            return Search{a, in.scene};
        });
    }

    ContactModel contactModel() const override { return {ContactKind::Fingers, 2}; }
    double friction(const Config&) const override { return kFriction; }
    PhysicsHand physicsHand(const GraspCandidate& c, const Config& cfg) const override {
        std::vector<Vec3> closing;
        if (c.contacts.size() == 2)
            closing = {c.axis, -c.axis};
        return fingertipHand(c, closing, cfg.physics.finger_size, kFriction);
    }
    Isometry pose(const GraspCandidate& c) const override {
        return frameFromZ(c.center, c.approach, c.axis);
    }
    GripperFrameInfo frame() const override {
        GripperFrameInfo f;
        f.origin = "between the two contacts";
        f.x = "contact 1 -> contact 2";
        f.y = "z x x";
        f.z = kZIsApproach;
        f.freeApproaches = "index 0: the approach";
        f.graspnet = f.acronym = "as the parallel jaw's";
        return f;
    }
    std::string summary(const GraspCandidate& c, const Config&, const RayScene*) const override {
        return "pinch " + std::to_string(c.width) + " m wide";
    }
};

Config pinchConfig() {
    Config cfg;
    cfg.gripper.type = "pinch";
    cfg.selection.max_candidates = 40;
    return cfg;
}

SelectionResult selectOn(const gftest::Object& o, const Config& cfg) {
    const SelectionInput in{*o.mesh, *o.scene, o.samples, cfg, 11, false};
    return findGripper("pinch")->select(in, noTask());
}

double lineDistance(const Vec3& p, const Vec3& c, const Vec3& axis) {
    const Vec3 d = p - c;
    return (d - axis * axis.dot(d)).norm();
}

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

} // namespace

class TestPinch : public QObject {
    Q_OBJECT

private slots:
    void initTestCase() {
        // The one registration line.
        registerGripper([] { return std::make_unique<PinchGripper>(); });
    }

    void registeredEverywhere() {
        QVERIFY(findGripper("pinch"));
        QCOMPARE(gripperTypes().back(), std::string("pinch"));
        QCOMPARE(makeGripper("pinch")->contactCount(), 2);
        // gripper.type accepts it: validation, schema and forms list it.
        const OptionSpec* type = findOption("gripper.type");
        QVERIFY(std::find(type->choices.begin(), type->choices.end(), "pinch") !=
                type->choices.end());
        QCOMPARE(configFromJson(json::parse(R"({"gripper": {"type": "pinch"}})")).gripper.type,
                 std::string("pinch"));
        const auto schemaEnum =
            configSchema()["properties"]["gripper"]["properties"]["type"]["enum"];
        QVERIFY(std::find(schemaEnum.begin(), schemaEnum.end(), "pinch") != schemaEnum.end());
        try {
            configFromJson(json::parse(R"({"gripper": {"type": "pinhc"}})"));
            QFAIL("a misspelt gripper was accepted");
        } catch (const ConfigError& e) {
            QVERIFY2(std::string(e.what()).find("did you mean \"pinch\"") != std::string::npos,
                     e.what());
        }
        // The registry refuses a second pinch and names that are no identifiers.
        QVERIFY_THROWS_EXCEPTION(Error,
                                 registerGripper([] { return std::make_unique<PinchGripper>(); }));
        struct Badly : PinchGripper {
            std::string name() const override { return "Bad Name"; }
        };
        QVERIFY_THROWS_EXCEPTION(Error, registerGripper([] { return std::make_unique<Badly>(); }));
        QVERIFY(!findGripper("Bad Name"));
        QVERIFY_THROWS_EXCEPTION(ConfigError, addOptionChoice("gripper.no_such_key", "x"));
        QVERIFY_THROWS_EXCEPTION(ConfigError, addOptionChoice("sampling.count", "x"));
    }

    void metricsFollowTheContactModel() {
        // The catalogue's gripper lists come from the registry: the pinch has frictional
        // fingers with two contacts, so it gets the friction metrics and not the cup's.
        auto grippers = [](const char* metric) { return findMetric(metric)->info().grippers; };
        for (const char* m : {"force_closure", "min_friction", "epsilon", "robust_force_closure",
                              "com_distance", "simulated_success"}) {
            const auto g = grippers(m);
            QVERIFY2(std::find(g.begin(), g.end(), "pinch") != g.end(), m);
        }
        for (const char* m : {"seal_quality", "wrench_resistance"}) {
            const auto g = grippers(m);
            QVERIFY2(std::find(g.begin(), g.end(), "pinch") == g.end(), m);
        }
        QCOMPARE(grippers("min_friction"), (std::vector<std::string>{"parallel_jaw", "pinch"}));
        QCOMPARE(grippers("seal_quality"), (std::vector<std::string>{"vacuum"}));
    }

    void sphereIsPinchedThroughItsCentre() {
        const gftest::Object o = gftest::makeObject(primitives::sphere(0.03, 4), 1500, 3);
        Config cfg = pinchConfig();
        cfg.selection.early_stop = 0; // every sample visited: the funnel starts with all of them
        const SelectionResult r = selectOn(o, cfg);
        QCOMPARE(r.gripper, std::string("pinch"));
        QCOMPARE(int(r.funnel.size()), 3);
        QCOMPARE(r.funnel[0].in, 1500LL);
        for (int k = 0; k + 1 < 3; ++k)
            QCOMPARE(r.funnel[std::size_t(k)].out, r.funnel[std::size_t(k) + 1].in);
        QCOMPARE(r.funnel[2].out, r.survivedBeforeCap);
        QCOMPARE(int(r.candidates.size()), 40); // the cap
        gftest::checkIdsAndOrder(r);
        for (const GraspCandidate& c : r.candidates) {
            QCOMPARE(c.id, selection::candidateId("pinch", {{c.samples[0], -1, -1}, 0}));
            QVERIFY(std::abs(c.width - 0.06) < 1e-3);
            // Through the centre up to the facets: a sample's normal is its flat face's, whose
            // line misses the centre by at most the face's size (about 2 mm at this subdivision).
            const double miss = lineDistance(Vec3::Zero(), c.center, c.axis);
            QVERIFY2(miss < 2.5e-3, qPrintable(QString::number(miss)));
        }
        // Metrics: exactly those whose requirement admits two frictional contacts.
        std::vector<GraspCandidate> cands = r.candidates;
        evaluateMetrics(cands, "pinch", MetricContext{*o.mesh, *o.scene, cfg, 5});
        for (const GraspCandidate& c : cands) {
            std::set<std::string> names;
            for (const auto& [k, v] : c.metrics)
                names.insert(k);
            QCOMPARE(names, (std::set<std::string>{"com_distance", "epsilon", "force_closure",
                                                   "min_friction", "robust_force_closure"}));
            QCOMPARE(c.metrics.at("force_closure"), 1.0);
            QVERIFY(c.metrics.at("min_friction") < 0.05);
            QVERIFY2(c.metrics.at("com_distance") < 2.5e-3,
                     qPrintable(QString::number(c.metrics.at("com_distance"))));
            QVERIFY(c.metrics.at("epsilon") > 0);
        }
        // The same with one and two threads.
        tbb::task_arena one(1);
        SelectionResult single;
        one.execute([&] { single = selectOn(o, cfg); });
        QCOMPARE(single.candidates.size(), r.candidates.size());
        for (std::size_t i = 0; i < r.candidates.size(); ++i) {
            QCOMPARE(single.candidates[i].id, r.candidates[i].id);
            QVERIFY(single.candidates[i].contacts == r.candidates[i].contacts);
        }
    }

    void cylinderCapsAreTooWide() {
        const gftest::Object o = gftest::makeObject(builtinMesh("cylinder"), 2000, 4);
        Config cfg = pinchConfig();
        cfg.selection.max_candidates = 0; // every survivor
        const SelectionResult r = selectOn(o, cfg);
        QVERIFY(r.funnel[1].in > r.funnel[1].out); // cap-to-cap pinches (0.10 m) fail
        for (const GraspCandidate& c : r.candidates) {
            QVERIFY(c.width <= PinchGripper::kOpening);
            QVERIFY(std::abs(c.axis.z()) < 0.2); // only across the side
        }
    }

    void sphereHoldsInPhysics() {
        Config cfg = pinchConfig();
        const gftest::Object o = gftest::makeObject(primitives::sphere(0.03, 4), 0);
        const auto model = CollisionModel::build(*o.mesh, cfg);
        GraspCandidate c;
        c.id = 1;
        c.contacts = {Vec3(-0.03, 0, 0), Vec3(0.03, 0, 0)};
        c.normals = {Vec3(-1, 0, 0), Vec3(1, 0, 0)};
        c.samples = {-1, -1};
        c.center = Vec3::Zero();
        c.axis = Vec3::UnitX();
        c.approach = Vec3::UnitZ();
        c.width = 0.06;
        const PhysicsHand hand = findGripper("pinch")->physicsHand(c, cfg);
        QCOMPARE(int(hand.fingers.size()), 2);
        QVERIFY((hand.fingers[0].closing() - Vec3::UnitX()).norm() < 1e-12);
        QCOMPARE(hand.friction, PinchGripper::kFriction);
        const auto runs = runTrials(c, *model, cfg, "pinch");
        QCOMPARE(int(runs.size()), 6);
        for (const TrialRun& run : runs)
            QVERIFY2(run.outcome.success, run.outcome.result.c_str());
        // A contact-less candidate has no hand: the trial refuses it.
        GraspCandidate none = c;
        none.contacts.clear();
        none.normals.clear();
        QVERIFY(findGripper("pinch")->physicsHand(none, cfg).empty());
        QVERIFY_THROWS_EXCEPTION(Error, runTrials(none, *model, cfg, "pinch"));
    }

    void exportsThroughThePipeline() {
        Config cfg = pinchConfig();
        cfg.metrics.enabled.push_back("simulated_success");
        cfg.selection.max_candidates = 6;
        cfg.render.views = 2;
        cfg.camera.width = 160;
        cfg.camera.height = 120;
        cfg.camera.fx = cfg.camera.fy = 150;
        const std::vector<ObjectSource> objects = demoObjects();

        // One session first: selection and evaluation as the inspector runs them.
        ObjectSession session(objects[0]);
        const auto sel = session.selection(cfg);
        QCOMPARE(sel->gripper, std::string("pinch"));
        QVERIFY(!sel->candidates.empty());
        for (const GraspCandidate& c : sel->candidates) {
            QVERIFY(c.metrics.count("simulated_success"));
            QCOMPARE(int(c.trials.size()), 6);
        }

        QTemporaryDir a, b;
        auto exportTo = [&](const QTemporaryDir& dir) {
            ExportOptions opts;
            opts.output = dir.path().toStdString();
            opts.jobs = 2;
            return runExport(cfg, objects, opts);
        };
        const ExportSummary sum = exportTo(a);
        QCOMPARE(sum.failed, 0);
        QCOMPARE(sum.done, 3);
        QVERIFY(sum.grasps > 0);
        const std::string text = slurp(sum.dataset.string());
        const json doc = json::parse(text);
        gftest::SchemaChecker schema(json::parse(slurp(GF_SOURCE_DIR "/docs/dataset.schema.json")));
        const auto problems = schema.check(doc);
        QVERIFY2(problems.empty(), problems.empty() ? "" : problems.front().c_str());
        QCOMPARE(doc["config"]["gripper"]["type"].get<std::string>(), std::string("pinch"));
        std::map<std::string, std::vector<std::string>> catalogue;
        for (const auto& m : doc["metrics"])
            catalogue[m["name"]] = m["grippers"].get<std::vector<std::string>>();
        QCOMPARE(int(catalogue.size()), 6); // the five defaults for fingers + simulated_success
        QVERIFY(!catalogue.count("seal_quality"));
        for (const auto& [name, grippers] : catalogue)
            QVERIFY2(std::find(grippers.begin(), grippers.end(), "pinch") != grippers.end(),
                     name.c_str());
        std::vector<std::string> labelFiles;
        for (const auto& o : doc["objects"]) {
            labelFiles.push_back(o["labels"]["path"]);
            const gftest::Labels L = gftest::readLabelFile(
                a.filePath(QString::fromStdString(labelFiles.back())).toStdString());
            QCOMPARE(L.gripper, std::string("pinch"));
            QCOMPARE(int(L.object["funnel"].size()), 3);
            QVERIFY(!L.candidates.empty());
            std::set<long long> ids;
            for (const auto& c : L.candidates) {
                QCOMPARE(int(c.contacts.size()), 2);
                QCOMPARE(c.trials, 6);
                QVERIFY(c.id >= 0 && c.id <= kMaxCandidateId);
                QVERIFY(ids.insert(c.id).second);
                // The pose is the pinch's own frame: z the approach, x along the axis.
                const gftest::Mat4 T = c.T_object_gripper;
                QVERIFY((T.block<3, 1>(0, 2) - c.approach).norm() < 1e-3);
            }
            for (const auto& v : L.views)
                for (const auto& g : v.grasps)
                    QVERIFY(g.candidate >= 0 && std::size_t(g.candidate) < L.candidates.size());
        }
        // A second export with the same inputs: the same files, ids included.
        const ExportSummary again = exportTo(b);
        QCOMPARE(again.failed, 0);
        QCOMPARE(slurp(again.dataset.string()), text);
        for (const std::string& f : labelFiles)
            QCOMPARE(slurp(b.filePath(QString::fromStdString(f)).toStdString()),
                     slurp(a.filePath(QString::fromStdString(f)).toStdString()));
    }
};

QTEST_APPLESS_MAIN(TestPinch)
#include "test_pinch.moc"
