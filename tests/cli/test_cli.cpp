// End-to-end tests of the graspforge binary: the headless export on the demo shapes and on the
// assimp test models, the manifest and label files validated against their schemas
// (docs/dataset.schema.json, docs/labels.schema.json), determinism across --jobs, every error
// path of the command line, resume after a kill.
#include "core/dataset/ImageIO.h"
#include "core/mesh/Primitives.h"
#include "support/DatasetReader.h"
#include "support/JsonSchema.h"

#include <nlohmann/json.hpp>

#include <QtTest>

#include <csignal>
#include <fstream>
#include <set>
#include <sstream>

using nlohmann::json;

namespace {

struct Run {
    int code = -1;
    QString out, err;
};

Run runApp(const QStringList& args, int timeoutMs = 300000) {
    QProcess p;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    // The headless path must need no display at all.
    env.remove("DISPLAY");
    env.remove("WAYLAND_DISPLAY");
    env.remove("QT_QPA_PLATFORM");
    p.setProcessEnvironment(env);
    p.start(GF_APP_PATH, args);
    if (!p.waitForFinished(timeoutMs)) {
        p.kill();
        p.waitForFinished();
    }
    Run r;
    r.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    r.out = QString::fromUtf8(p.readAllStandardOutput());
    r.err = QString::fromUtf8(p.readAllStandardError());
    return r;
}

std::string slurp(const QString& path) {
    std::ifstream in(path.toStdString(), std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

json loadJson(const QString& path) {
    return json::parse(slurp(path));
}

void writeText(const QString& path, const std::string& text) {
    std::ofstream(path.toStdString(), std::ios::binary) << text;
}

void writeObj(const QString& path, const gf::TriMesh& m, double scale = 1.0) {
    std::ostringstream s;
    for (const auto& v : m.vertices)
        s << "v " << v.x() * scale << " " << v.y() * scale << " " << v.z() * scale << "\n";
    for (const auto& f : m.faces)
        s << "f " << f[0] + 1 << " " << f[1] + 1 << " " << f[2] + 1 << "\n";
    writeText(path, s.str());
}

/// A quick config: fewer samples and views keep each export around a second.
QString quickConfig(const QString& dir, const json& extra = json::object()) {
    json j = {{"sampling", {{"count", 300}}}, {"render", {{"views", 3}}}};
    j.merge_patch(extra);
    const QString path = dir + "/job.json";
    writeText(path, j.dump(2));
    return path;
}

QStringList filesUnder(const QString& dir) {
    QStringList out;
    QDirIterator it(dir, QDir::Files, QDirIterator::Subdirectories);
    while (it.hasNext()) {
        const QString f = it.next();
        if (!f.contains("/.graspforge/") && !f.endsWith("report.json"))
            out << QDir(dir).relativeFilePath(f);
    }
    out.sort();
    return out;
}

gftest::Labels labelsOf(const QString& out, const json& object) {
    return gftest::readLabelFile((out + "/").toStdString() +
                                 object["labels"]["path"].get<std::string>());
}

std::vector<std::string> schemaProblems(const json& doc, const char* schemaFile) {
    gftest::SchemaChecker schema(json::parse(slurp(QString(GF_SOURCE_DIR "/docs/") + schemaFile)));
    return schema.check(doc);
}

} // namespace

class TestCli : public QObject {
    Q_OBJECT

    QTemporaryDir tmp_;

private slots:
    void demoExportIsValidAndComplete() {
        const QString out = tmp_.path() + "/demo";
        const Run r = runApp({"--headless", "--config", quickConfig(tmp_.path()), "--output", out});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.err.contains("3 of 3 objects exported"), qPrintable(r.err));
        QVERIFY2(r.err.contains("ETA"), qPrintable(r.err)); // progress says what is left
        const json ds = loadJson(out + "/dataset.json");
        const auto problems = schemaProblems(ds, "dataset.schema.json");
        QVERIFY2(problems.empty(), problems.empty() ? "" : problems.front().c_str());
        QCOMPARE(ds["format"].get<std::string>(), std::string("graspforge-dataset"));
        QCOMPARE(ds["version"].get<std::string>(), std::string("2.1"));
        QCOMPARE(ds["objects"].size(), std::size_t(3));
        QCOMPARE(ds["complete"].get<bool>(), true);
        QCOMPARE(ds["config"]["sampling"]["count"].get<int>(), 300);
        QVERIFY(ds["grippers"].contains("parallel_jaw"));
        // The manifest holds no grasps: it stays small.
        QVERIFY(!ds.contains("images"));
        QVERIFY(slurp(out + "/dataset.json").size() < 20000);
        std::set<std::string> names;
        int images = 0;
        const double scale = ds["camera"]["depth_scale"].get<double>();
        QCOMPARE(scale, 0.0001);
        for (const auto& o : ds["objects"]) {
            names.insert(o["name"].get<std::string>());
            QCOMPARE(o["id"], o["name"]); // builtin shapes: the id is the name
            QVERIFY(o["candidates"].get<int>() > 0);
            const json lj = loadJson(out + "/" + QString::fromStdString(o["labels"]["path"]));
            const auto lp = schemaProblems(lj, "labels.schema.json");
            QVERIFY2(lp.empty(), lp.empty() ? "" : lp.front().c_str());
            const gftest::Labels L = labelsOf(out, o);
            QCOMPARE(int(L.candidates.size()), o["candidates"].get<int>());
            QCOMPARE(L.object["funnel"].size(), std::size_t(5));
            QCOMPARE(L.object["com_method"].get<std::string>(), std::string("volume"));
            // The funnel chains: what leaves one filter enters the next.
            for (std::size_t k = 1; k < L.object["funnel"].size(); ++k)
                QCOMPARE(L.object["funnel"][k]["in"].get<long long>(),
                         L.object["funnel"][k - 1]["out"].get<long long>());
            QCOMPARE(int(L.views.size()), 3);
            // Every image file exists, is 16-bit and has the camera's size.
            for (const auto& v : L.views) {
                ++images;
                int w = 0, h = 0;
                const auto px =
                    gf::decodePng16(slurp(out + "/" + QString::fromStdString(v.png)), w, h);
                QCOMPARE(w, 640);
                QCOMPARE(h, 480);
                QVERIFY(std::any_of(px.begin(), px.end(), [](std::uint16_t x) { return x > 0; }));
                // The object lies 0.35-0.6 m away: every return is in that range (± size).
                for (auto x : px)
                    if (x)
                        QVERIFY(x * scale > 0.25 && x * scale < 0.7);
            }
        }
        QCOMPARE(images, 9);
        QCOMPARE(names, (std::set<std::string>{"sphere", "cube", "cylinder"}));
        // Metric catalogue documents every enabled metric.
        QCOMPARE(ds["metrics"].size(), std::size_t(5));
        QVERIFY(gftest::verifyDataset(out.toStdString()).empty());
        QVERIFY(QFile::exists(out + "/report.json"));
        // report.json accounts for the wall time: the phases add up to the export's wall time,
        // the start-up before it is known (from /proc), and the stage sums are the objects'.
        const json rep = loadJson(out + "/report.json");
        const json& w = rep["wall"];
        const double phases =
            w["setup"].get<double>() + w["objects"].get<double>() + w["finish"].get<double>();
        QVERIFY(w["setup"].get<double>() >= 0 && w["finish"].get<double>() >= 0);
        QVERIFY(w["objects"].get<double>() > 0);
        QVERIFY2(phases <= w["export"].get<double>() + 1e-9 &&
                     phases > 0.99 * w["export"].get<double>() - 1e-3,
                 qPrintable(QString::fromStdString(w.dump())));
        QCOMPARE(w["export"].get<double>(), rep["wall_seconds"].get<double>());
        QVERIFY(w["startup"].get<double>() >= 0);
        double total = 0, render = 0;
        for (const auto& o : rep["objects"]) {
            total += o["seconds"]["total"].get<double>();
            render += o["seconds"]["render"].get<double>();
        }
        QCOMPARE(rep["objects"].size(), std::size_t(3));
        QVERIFY(std::abs(w["stage_sums"]["total"].get<double>() - total) < 1e-9);
        QVERIFY(std::abs(w["stage_sums"]["render"].get<double>() - render) < 1e-9);
    }

    void deterministicAcrossJobs() {
        const QString a = tmp_.path() + "/j1", b = tmp_.path() + "/j2";
        const QString cfg = quickConfig(tmp_.path(), {{"render", {{"noise", "kinect"}}}});
        QCOMPARE(
            runApp({"--headless", "--config", cfg, "--output", a, "--jobs", "1", "--quiet"}).code,
            0);
        QCOMPARE(
            runApp({"--headless", "--config", cfg, "--output", b, "--jobs", "2", "--quiet"}).code,
            0);
        const QStringList fa = filesUnder(a), fb = filesUnder(b);
        QCOMPARE(fa, fb);
        QVERIFY(fa.size() >= 10);
        for (const QString& f : fa)
            QVERIFY2(slurp(a + "/" + f) == slurp(b + "/" + f), qPrintable(f));
    }

    void physicsTrialsAreDeterministicAndExported() {
        // simulated_success through the command line: the same bytes for --jobs 1 and 2, the
        // ratio matches the exported per-direction trials, and report.json times the collision
        // model.
        const QString a = tmp_.path() + "/p1", b = tmp_.path() + "/p2";
        const QString cfg = quickConfig(
            tmp_.path(), {{"render", {{"views", 1}}},
                          {"selection", {{"max_candidates", 15}}},
                          {"metrics", {{"enabled", {"epsilon", "simulated_success"}}}}});
        QCOMPARE(
            runApp({"--headless", "--config", cfg, "--output", a, "--jobs", "1", "--quiet"}).code,
            0);
        QCOMPARE(
            runApp({"--headless", "--config", cfg, "--output", b, "--jobs", "2", "--quiet"}).code,
            0);
        QVERIFY(slurp(a + "/dataset.json") == slurp(b + "/dataset.json"));
        const json d = loadJson(b + "/dataset.json");
        const auto problems = schemaProblems(d, "dataset.schema.json");
        QVERIFY2(problems.empty(), problems.empty() ? "" : problems.front().c_str());
        int candidates = 0;
        for (const auto& o : d["objects"]) {
            QVERIFY(slurp(a + "/" + QString::fromStdString(o["labels"]["path"])) ==
                    slurp(b + "/" + QString::fromStdString(o["labels"]["path"])));
            const auto lp =
                schemaProblems(loadJson(b + "/" + QString::fromStdString(o["labels"]["path"])),
                               "labels.schema.json");
            QVERIFY2(lp.empty(), lp.empty() ? "" : lp.front().c_str());
            for (const auto& c : labelsOf(b, o).candidates) {
                ++candidates;
                QCOMPARE(c.trials, 6);
                int held = 0;
                for (bool t : c.trialSuccess)
                    held += t ? 1 : 0;
                QVERIFY(std::abs(c.metrics.at("simulated_success") - held / 6.0) <
                        1e-6); // metrics are exported to 7 significant digits
            }
        }
        QCOMPARE(candidates, 45);
        bool catalogued = false;
        for (const auto& m : d["metrics"])
            catalogued = catalogued || m["name"] == "simulated_success";
        QVERIFY(catalogued);
        const json r = loadJson(b + "/report.json");
        QVERIFY(r["objects"][0]["seconds"].contains("collision"));
    }

    void seedChangesOutput() {
        const QString a = tmp_.path() + "/s1", b = tmp_.path() + "/s2";
        const QString cfg = quickConfig(tmp_.path());
        QCOMPARE(
            runApp({"--headless", "--config", cfg, "--output", a, "--seed", "1", "--quiet"}).code,
            0);
        QCOMPARE(
            runApp({"--headless", "--config", cfg, "--output", b, "--seed", "2", "--quiet"}).code,
            0);
        QVERIFY(slurp(a + "/labels/cube.json") != slurp(b + "/labels/cube.json"));
        QCOMPARE(loadJson(b + "/dataset.json")["config"]["sampling"]["seed"].get<int>(), 2);
    }

    void printDefaultConfigRoundTrips() {
        const Run r = runApp({"--print-default-config"});
        QCOMPARE(r.code, 0);
        QVERIFY(r.out.contains("\"max_width\": 0.07"));
        QVERIFY(r.out.contains("// Maximum jaw opening"));
        const QString path = tmp_.path() + "/default.json";
        writeText(path, r.out.toStdString());
        // The printed file is accepted as a config (checked with --print-* to avoid a full run).
        const Run check = runApp({"--headless", "--config", path, "--input", "/nonexistent.obj"});
        QCOMPARE(check.code, 2);
        QVERIFY2(check.err.contains("/nonexistent.obj") && check.err.contains("does not exist"),
                 qPrintable(check.err));
        const Run schema = runApp({"--print-schema"});
        QCOMPARE(schema.code, 0);
        QVERIFY(json::parse(schema.out.toStdString())["properties"].contains("gripper"));
    }

    void readmeConfigTableIsCurrent() {
        // The README's key table is generated from the options schema; it must not drift.
        const Run r = runApp({"--print-config-table"});
        QCOMPARE(r.code, 0);
        const std::string readme = slurp(GF_SOURCE_DIR "/README.md");
        const std::string begin =
            "<!-- config-table:begin (generated: graspforge --print-config-table) -->\n";
        const auto b = readme.find(begin);
        const auto e = readme.find("<!-- config-table:end -->");
        QVERIFY(b != std::string::npos && e != std::string::npos);
        QCOMPARE(QString::fromStdString(readme.substr(b + begin.size(), e - b - begin.size())),
                 r.out);
    }

    void configErrorsExitTwo() {
        const QString bad = tmp_.path() + "/bad.json";
        writeText(bad,
                  "{\n  \"gripper\": {\n    \"parallel_jaw\": {\"max_widht\": 0.05}\n  }\n}\n");
        Run r = runApp({"--headless", "--config", bad, "--output", tmp_.path() + "/x"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("bad.json:3") &&
                     r.err.contains("did you mean \"gripper.parallel_jaw.max_width\""),
                 qPrintable(r.err));
        writeText(bad, R"({"render": {"views": -3}})");
        r = runApp({"--headless", "--config", bad, "--output", tmp_.path() + "/x"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("out of range [1, 100000]"), qPrintable(r.err));
        r = runApp({"--headless", "--jobz", "2"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("did you mean --jobs"), qPrintable(r.err));
        r = runApp({"--headless", "--jobs", "zero"});
        QCOMPARE(r.code, 2);
        QVERIFY(r.err.contains("--jobs expects an integer"));
        QVERIFY(!QFile::exists(tmp_.path() + "/x/dataset.json"));
    }

    void unwritableOutputIsReported() {
        const QString file = tmp_.path() + "/plainfile";
        writeText(file, "not a folder");
        const Run r =
            runApp({"--headless", "--config", quickConfig(tmp_.path()), "--output", file + "/out"});
        QCOMPARE(r.code, 2); // a path through a plain file: bad usage
        QVERIFY2(r.err.contains("output folder") && r.err.contains("plainfile"), qPrintable(r.err));
        QCOMPARE(QString::fromStdString(slurp(file)), QString("not a folder"));
    }

    void badMeshesDoNotStopTheBatch() {
        const QString in = tmp_.path() + "/meshes";
        QDir().mkpath(in);
        writeObj(in + "/good.obj", gf::primitives::box(0.04, 0.05, 0.06, 2));
        writeText(in + "/empty.stl", "");
        writeText(in + "/garbage.ply", "ply\nformat nonsense\n\x01\x02\x03");
        writeText(in + "/nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n");
        writeText(in + "/lines.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n");
        writeObj(in + "/millimetres.obj", gf::primitives::box(0.04, 0.05, 0.06, 2), 1000.0);
        const QString out = tmp_.path() + "/mixed";
        const Run r = runApp({"--headless", "--config",
                              quickConfig(tmp_.path(), {{"render", {{"views", 1}}}}), "--input", in,
                              "--output", out});
        QCOMPARE(r.code, 1);
        const json ds = loadJson(out + "/dataset.json");
        std::set<std::string> ok, failed;
        for (const auto& o : ds["objects"])
            ok.insert(o["id"].get<std::string>());
        for (const auto& f : ds["failures"]) {
            failed.insert(f["id"].get<std::string>());
            // Each error names the file and says what was wrong.
            QVERIFY2(f["error"].get<std::string>().find(f["name"].get<std::string>()) !=
                         std::string::npos,
                     f["error"].get<std::string>().c_str());
        }
        QCOMPARE(ok, (std::set<std::string>{"good", "millimetres"}));
        QCOMPARE(failed, (std::set<std::string>{"empty", "garbage", "nan", "lines"}));
        QVERIFY2(r.err.contains("millimetres") && r.err.contains("mesh.scale"), qPrintable(r.err));
        QVERIFY2(r.err.contains("NaN") || r.err.contains("nan"), qPrintable(r.err));
        QVERIFY2(r.err.contains("2 of 6 objects exported, 4 failed"), qPrintable(r.err));
    }

    void assimpTestModelsEndToEnd() {
        const QString m = GF_ASSIMP_MODELS;
        const QStringList good = {
            "OBJ/box.obj",         "STL/Spider_binary.stl",
            "PLY/cube_binary.ply", "OFF/Cube.off",
            "Collada/duck.dae",    "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb",
            "FBX/box.fbx",         "3DS/fels.3ds"};
        const QStringList broken = {"OFF/invalid.off",         "invalid/empty.obj",
                                    "invalid/malformed.obj",   "invalid/empty.off",
                                    "invalid/OutOfMemory.off", "PLY/points.ply"};
        const QString list = tmp_.path() + "/models.txt";
        std::string text = "# assimp test models\n";
        for (const auto& f : good + broken)
            text += (m + "/" + f).toStdString() + "\n";
        writeText(list, text);
        const QString out = tmp_.path() + "/assimp";
        const Run r = runApp(
            {"--headless", "--config",
             quickConfig(tmp_.path(), {{"render", {{"views", 1}}}, {"sampling", {{"count", 200}}}}),
             "--input", list, "--output", out});
        QCOMPARE(r.code, 1);
        const json ds = loadJson(out + "/dataset.json");
        QCOMPARE(int(ds["objects"].size()) + int(ds["failures"].size()),
                 int(good.size() + broken.size()));
        std::set<std::string> failedSources;
        for (const auto& f : ds["failures"])
            failedSources.insert(f["source"].get<std::string>());
        for (const auto& b : broken)
            QVERIFY2(failedSources.count((m + "/" + b).toStdString()),
                     qPrintable(b + "\n" + r.err));
        for (const auto& o : ds["objects"]) {
            QVERIFY(labelsOf(out, o).object["mesh"]["triangles"].get<int>() > 0);
            QVERIFY(QFile::exists(out + "/depth/" + QString::fromStdString(o["id"]) + "/0000.png"));
            QCOMPARE(o["images"][0].get<std::string>(),
                     "depth/" + o["id"].get<std::string>() + "/0000.png");
        }
        QCOMPARE(int(ds["objects"].size()), int(good.size()));
    }

    void exrMatchesPng() {
        const QString out = tmp_.path() + "/exr";
        const Run r =
            runApp({"--headless", "--config",
                    quickConfig(tmp_.path(), {{"export", {{"exr", true}, {"points", true}}}}),
                    "--output", out, "--quiet"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const json ds = loadJson(out + "/dataset.json");
        const gftest::View im = labelsOf(out, ds["objects"][0]).views[0];
        int w = 0, h = 0, we = 0, he = 0;
        const auto png = gf::decodePng16(slurp(out + "/" + QString::fromStdString(im.png)), w, h);
        const auto exr =
            gf::readExr((out + "/" + QString::fromStdString(im.exr)).toStdString(), we, he);
        QCOMPARE(w, we);
        QCOMPARE(h, he);
        int returns = 0;
        for (std::size_t i = 0; i < png.size(); ++i) {
            QCOMPARE(png[i] == 0, exr[i] == 0.f);
            if (exr[i] > 0) {
                ++returns;
                QVERIFY(std::abs(png[i] * 0.0001 - exr[i]) <= 0.00005 + 1e-7);
            }
        }
        QVERIFY(returns > 100);
        const std::string npy = slurp(out + "/" + QString::fromStdString(im.points));
        QCOMPARE(npy.substr(1, 5), std::string("NUMPY"));
        QVERIFY(npy.find("(480, 640, 3)") != std::string::npos);
    }

    void resumeAfterKill() {
        // Ten objects: a kill in the middle leaves finished records and no truncated dataset.json.
        const QString in = tmp_.path() + "/many";
        QDir().mkpath(in);
        for (int i = 0; i < 10; ++i)
            writeObj(in + QString("/obj%1.obj").arg(i),
                     gf::primitives::box(0.03 + 0.002 * i, 0.04, 0.05, 3));
        const QString cfg = quickConfig(tmp_.path());
        const QString out = tmp_.path() + "/killed";
        QProcess p;
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.remove("DISPLAY");
        p.setProcessEnvironment(env);
        p.start(GF_APP_PATH,
                {"--headless", "--config", cfg, "--input", in, "--output", out, "--jobs", "1"});
        QVERIFY(p.waitForStarted());
        QTRY_VERIFY_WITH_TIMEOUT(
            QDir(out + "/labels").entryList({"*.json"}, QDir::Files).size() >= 2, 120000);
        p.kill(); // SIGKILL: no chance to clean up
        p.waitForFinished();
        if (QFile::exists(out + "/dataset.json"))
            QVERIFY(json::accept(slurp(out + "/dataset.json")));
        // Finished label files are complete JSON; one being written when the kill came is only
        // a temporary file (removed by the next run).
        int before = 0;
        for (const QString& f : QDir(out + "/labels").entryList(QDir::Files)) {
            if (f.contains(".tmp."))
                continue;
            QVERIFY2(json::accept(slurp(out + "/labels/" + f)), qPrintable(f));
            ++before;
        }
        const Run r =
            runApp({"--headless", "--config", cfg, "--input", in, "--output", out, "--resume"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.err.contains(QString("(%1 resumed)").arg(before)) || before == 10,
                 qPrintable(r.err));
        QVERIFY(QDir(out + "/labels").entryList({"*.tmp.*"}, QDir::Files).isEmpty());
        // The resumed dataset equals a fresh run's, file for file.
        const QString fresh = tmp_.path() + "/fresh";
        QCOMPARE(
            runApp({"--headless", "--config", cfg, "--input", in, "--output", fresh, "--quiet"})
                .code,
            0);
        QCOMPARE(filesUnder(out), filesUnder(fresh));
        for (const QString& f : filesUnder(out))
            QVERIFY2(slurp(out + "/" + f) == slurp(fresh + "/" + f), qPrintable(f));
        QCOMPARE(loadJson(out + "/dataset.json")["objects"].size(), std::size_t(10));
    }

    void interruptWritesCompleteFalse() {
        const QString in = tmp_.path() + "/many2";
        QDir().mkpath(in);
        for (int i = 0; i < 8; ++i)
            writeObj(in + QString("/o%1.obj").arg(i), gf::primitives::sphere(0.02 + 0.002 * i, 3));
        const QString out = tmp_.path() + "/interrupted";
        QProcess p;
        p.start(GF_APP_PATH, {"--headless", "--config", quickConfig(tmp_.path()), "--input", in,
                              "--output", out, "--jobs", "1"});
        QVERIFY(p.waitForStarted());
        QTRY_VERIFY_WITH_TIMEOUT(
            QDir(out + "/labels").entryList({"*.json"}, QDir::Files).size() >= 1, 120000);
        ::kill(pid_t(p.processId()), SIGINT);
        QVERIFY(p.waitForFinished(120000));
        const int code = p.exitCode();
        const json ds = loadJson(out + "/dataset.json");
        // Whatever the moment, every file the manifest references is there with its content.
        const auto problems = gftest::verifyDataset(out.toStdString());
        QVERIFY2(problems.empty(), problems.empty() ? "" : problems.front().c_str());
        if (code == 130) {
            QCOMPARE(ds["complete"].get<bool>(), false);
            QVERIFY(ds["objects"].size() < 8);
            QVERIFY(ds["objects"].size() >= 1);
            QVERIFY(QString::fromUtf8(p.readAllStandardError()).contains("--resume"));
        } else {
            // The run finished before the signal arrived.
            QCOMPARE(code, 0);
            QCOMPARE(ds["complete"].get<bool>(), true);
        }
    }
};

QTEST_GUILESS_MAIN(TestCli)
#include "test_cli.moc"
