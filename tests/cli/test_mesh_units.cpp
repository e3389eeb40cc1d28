// Per-object units (mesh.units): the unit factors, auto's rule on analytic boxes at metre and
// millimetre scale, its combination with mesh.scale and mesh.fit_size, the size warnings for
// each gripper, and a mixed folder exported headless (auto: both objects graspable; the default:
// a warning naming the millimetre object).
#include "core/common/Error.h"
#include "core/mesh/Primitives.h"
#include "core/options/Options.h"
#include "core/pipeline/ObjectSession.h"
#include "support/CliRun.h"

#include <nlohmann/json.hpp>

#include <QFile>
#include <QTemporaryDir>
#include <QtTest>

using nlohmann::json;

namespace {

json loadJson(const QString& path) {
    QFile f(path);
    f.open(QIODevice::ReadOnly);
    return json::parse(f.readAll().toStdString());
}

gf::TriMesh scaled(gf::TriMesh m, double s) {
    for (auto& v : m.vertices)
        v *= s;
    return m;
}

bool anyContains(const std::vector<std::string>& v, const std::string& s) {
    for (const auto& x : v)
        if (x.find(s) != std::string::npos)
            return true;
    return false;
}

} // namespace

class TestMeshUnits : public QObject {
    Q_OBJECT
    QTemporaryDir tmp_;

private slots:
    void unitFactors() {
        const gf::TriMesh box = gf::primitives::box(0.04, 0.05, 0.06);
        QCOMPARE(gf::meshUnitScale("m", box), 1.0);
        QCOMPARE(gf::meshUnitScale("cm", box), 0.01);
        QCOMPARE(gf::meshUnitScale("mm", box), 0.001);
        QCOMPARE(gf::meshUnitScale("in", box), 0.0254);
        QVERIFY_THROWS_EXCEPTION(gf::ConfigError, gf::meshUnitScale("furlong", box));
        // auto: the largest extent decides; 3 units is still metres, anything above is mm.
        QCOMPARE(gf::meshUnitScale("auto", box), 1.0);
        QCOMPARE(gf::meshUnitScale("auto", scaled(box, 1000.0)), 0.001);
        QCOMPARE(gf::meshUnitScale("auto", gf::primitives::box(1, 2, 3.0)), 1.0);
        QCOMPARE(gf::meshUnitScale("auto", gf::primitives::box(1, 2, 3.01)), 0.001);
        QCOMPARE(gf::meshUnitScale("auto", gf::TriMesh{}), 1.0);
    }

    void autoPreparesMetresAndMillimetresAlike() {
        QVERIFY(tmp_.isValid());
        const gf::TriMesh box = gf::primitives::box(0.04, 0.05, 0.06, 2);
        const QString m = tmp_.path() + "/metres.obj", mm = tmp_.path() + "/millimetres.obj";
        gftest::writeObj(m.toStdString(), box);
        gftest::writeObj(mm.toStdString(), box, 1000.0);
        gf::Config cfg;
        cfg.mesh.units = "auto";
        const gf::TaskContext task;
        gf::ObjectSession a({"metres", m.toStdString(), ""}), b({"mm", mm.toStdString(), ""});
        const auto pa = a.prepared(cfg, task), pb = b.prepared(cfg, task);
        QCOMPARE(pa->scale, 1.0);
        QCOMPARE(pb->scale, 0.001);
        const gf::Vec3 ea = pa->mesh.mesh.bboxMax() - pa->mesh.mesh.bboxMin();
        const gf::Vec3 eb = pb->mesh.mesh.bboxMax() - pb->mesh.mesh.bboxMin();
        QVERIFY2((ea - gf::Vec3(0.04, 0.05, 0.06)).norm() < 1e-6,
                 qPrintable(QString("%1 %2 %3").arg(ea.x()).arg(ea.y()).arg(ea.z())));
        QVERIFY((eb - ea).norm() < 1e-6);
        QVERIFY(gf::sizeWarnings(cfg, pb->mesh.mesh, pb->scale).empty());
        // mesh.scale multiplies after the unit; mesh.fit_size replaces both.
        cfg.mesh.scale = 2.0;
        gf::ObjectSession c({"mm", mm.toStdString(), ""});
        QCOMPARE(c.prepared(cfg, task)->scale, 0.002);
        cfg.mesh.fit_size = 0.12;
        gf::ObjectSession d({"mm", mm.toStdString(), ""});
        QVERIFY(std::abs(d.prepared(cfg, task)->scale - 0.12 / 60.0) < 1e-12);
        // The unit is part of the prepare stage's key: a cached session reloads when it changes.
        gf::Config c2;
        c2.mesh.units = "m";
        gf::Config c3 = c2;
        c3.mesh.units = "mm";
        QVERIFY(gf::configHash(c2, gf::Stage::Prepare) != gf::configHash(c3, gf::Stage::Prepare));
    }

    void sizeWarningsForEachGripper() {
        gf::Config cfg; // parallel jaw, max_width 0.07
        const gf::TriMesh ok = gf::primitives::box(0.04, 0.05, 0.06);
        QVERIFY(gf::sizeWarnings(cfg, ok, 1.0).empty());
        // A millimetre file read as metres: 40 m across.
        const auto big = gf::sizeWarnings(cfg, scaled(ok, 1000.0), 1.0);
        QVERIFY(anyContains(big, "implausibly large for a grasp: 60 m across (scale 1; check "
                                 "mesh.units and mesh.scale)"));
        QVERIFY(anyContains(big, "too big for the jaw: smallest bounding-box extent 40 m > "
                                 "gripper.parallel_jaw.max_width 0.07 m"));
        // A metre file read as millimetres: 60 micrometres.
        const auto small = gf::sizeWarnings(cfg, scaled(ok, 0.001), 0.001);
        QCOMPARE(small.size(), std::size_t(1));
        QVERIFY(anyContains(small, "implausibly small for a grasp: 6e-05 m across (scale 0.001"));
        cfg.gripper.type = "vacuum"; // cup_radius 0.01: a 0.015 m wide stick has no room
        QVERIFY(anyContains(gf::sizeWarnings(cfg, gf::primitives::box(0.012, 0.015, 0.1), 1),
                            "narrower than the cup: 0.015 m across < 2 x gripper.vacuum.cup_radius "
                            "0.02 m"));
        QVERIFY(gf::sizeWarnings(cfg, ok, 1.0).empty());
        cfg.gripper.type = "three_finger"; // max_aperture 0.06
        QVERIFY(anyContains(gf::sizeWarnings(cfg, gf::primitives::box(0.13, 0.2, 0.2), 1),
                            "too big for the fingers: smallest bounding-box extent 0.13 m > 2 x "
                            "gripper.three_finger.max_aperture 0.12 m"));
        QVERIFY(gf::sizeWarnings(cfg, ok, 1.0).empty());
    }

    void mixedFolderHeadless() {
        const QString in = tmp_.path() + "/mixed";
        QDir().mkpath(in);
        gftest::writeObj((in + "/good.obj").toStdString(),
                         gf::primitives::box(0.04, 0.05, 0.06, 2));
        gftest::writeObj((in + "/millimetres.obj").toStdString(),
                         gf::primitives::box(0.04, 0.05, 0.06, 2), 1000.0);
        const QString cfg = gftest::writeConfig(tmp_.path());
        // auto: both boxes are 4 x 5 x 6 cm, both graspable, no warning.
        gftest::Run r = gftest::runApp({"--headless", "--config", cfg, "--input", in, "--output",
                                        tmp_.path() + "/auto", "--set", "mesh.units=auto"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(!r.err.contains("warning"), qPrintable(r.err));
        const json m = loadJson(tmp_.path() + "/auto/dataset.json");
        QCOMPARE(m["config"]["mesh"]["units"].get<std::string>(), std::string("auto"));
        std::map<std::string, double> scale;
        for (const auto& o : m["objects"]) {
            QVERIFY(o["candidates"].get<int>() > 0);
            const json L =
                loadJson(tmp_.path() + "/auto/" + QString::fromStdString(o["labels"]["path"]));
            scale[o["id"]] = L["object"]["scale"];
        }
        QCOMPARE(scale["good"], 1.0);
        QCOMPARE(scale["millimetres"], 0.001);
        // The default (metres): the millimetre box is named with its size and the keys to check.
        r = gftest::runApp({"--headless", "--config", cfg, "--input", in, "--output",
                            tmp_.path() + "/metres", "--quiet"});
        QCOMPARE(r.code, 0);
        QVERIFY2(r.err.contains("warning: millimetres: too big for the jaw: smallest bounding-box "
                                "extent 40 m > gripper.parallel_jaw.max_width 0.07 m (scale 1; "
                                "check mesh.units and mesh.scale)"),
                 qPrintable(r.err));
        QVERIFY(!r.err.contains("warning: good:"));
        // A bad unit is a config error naming the choices.
        r = gftest::runApp({"--headless", "--config", cfg, "--input", in, "--output",
                            tmp_.path() + "/bad", "--set", "mesh.units=furlong"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("mesh.units"), qPrintable(r.err));
    }
};

QTEST_GUILESS_MAIN(TestMeshUnits)
#include "test_mesh_units.moc"
