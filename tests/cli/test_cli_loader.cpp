// The isolated mesh loader seen from the command line: a batch mixing good meshes with files
// that crash, hang or exhaust assimp exports every good object and names every bad one; Ctrl-C
// during a load that would never end stops the run at once with a readable dataset.json.
#include "core/mesh/Primitives.h"

#include <nlohmann/json.hpp>

#include <QtTest>

#include <csignal>
#include <cstdint>
#include <fstream>
#include <set>
#include <sstream>

#include <sys/stat.h>

using nlohmann::json;

namespace {

struct Run {
    int code = -1;
    QString err;
};

QProcessEnvironment headlessEnv() {
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.remove("DISPLAY");
    env.remove("WAYLAND_DISPLAY");
    env.remove("QT_QPA_PLATFORM");
    return env;
}

Run runApp(const QStringList& args) {
    QProcess p;
    p.setProcessEnvironment(headlessEnv());
    p.start(GF_APP_PATH, args);
    if (!p.waitForFinished(600000)) {
        p.kill();
        p.waitForFinished();
    }
    Run r;
    r.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    r.err = QString::fromUtf8(p.readAllStandardError());
    return r;
}

std::string slurp(const QString& path) {
    std::ifstream in(path.toStdString(), std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void writeText(const QString& path, const std::string& text) {
    std::ofstream(path.toStdString(), std::ios::binary) << text;
}

void writeObj(const QString& path, const gf::TriMesh& m) {
    std::ostringstream s;
    for (const auto& v : m.vertices)
        s << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
    for (const auto& f : m.faces)
        s << "f " << f[0] + 1 << " " << f[1] + 1 << " " << f[2] + 1 << "\n";
    writeText(path, s.str());
}

/// glTF 2.0 with one triangle (embedded buffer) and the given node array.
std::string gltf(const std::string& nodes) {
    return "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":" +
           nodes +
           ",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
           "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
           "\"min\":[0,0,0],\"max\":[1,1,0]}],\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],"
           "\"buffers\":[{\"byteLength\":36,\"uri\":\"data:application/octet-stream;base64,"
           "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA\"}]}";
}

/// Each node lists its child twice, 30 levels deep: assimp expands 2^30 nodes.
std::string doubledChildren() {
    std::string n = "[";
    for (int i = 0; i < 30; ++i)
        n += "{\"children\":[" + std::to_string(i + 1) + "," + std::to_string(i + 1) + "]},";
    return gltf(n + "{\"mesh\":0}]");
}

std::string collada(const std::string& p, const std::string& nodes, const std::string& scene) {
    return "<?xml version=\"1.0\"?>\n<COLLADA "
           "xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">\n"
           "<library_geometries><geometry id=\"g\"><mesh><source id=\"pos\"><float_array "
           "id=\"pa\" count=\"9\">0 0 0 1 0 0 0 1 0</float_array><technique_common><accessor "
           "source=\"#pa\" count=\"3\" stride=\"3\"><param name=\"X\" type=\"float\"/><param "
           "name=\"Y\" type=\"float\"/><param name=\"Z\" type=\"float\"/></accessor>"
           "</technique_common></source><vertices id=\"v\"><input semantic=\"POSITION\" "
           "source=\"#pos\"/></vertices><triangles count=\"1\"><input semantic=\"VERTEX\" "
           "source=\"#v\" offset=\"0\"/><p>" +
           p + "</p></triangles></mesh></geometry></library_geometries>\n<library_nodes>" + nodes +
           "</library_nodes><library_visual_scenes><visual_scene id=\"s\">" + scene +
           "</visual_scene></library_visual_scenes><scene><instance_visual_scene "
           "url=\"#s\"/></scene></COLLADA>\n";
}

const std::string kGeometryNode = "<node id=\"n\"><instance_geometry url=\"#g\"/></node>";

} // namespace

class TestCliLoader : public QObject {
    Q_OBJECT

    QTemporaryDir tmp_;

private slots:
    void mixedBatchExportsEveryGoodObject() {
        // Good meshes (native formats and one read by assimp in the loader process) mixed with
        // every kind of bad input a batch meets: assimp's own broken test models, files that
        // crash assimp, make it spin or allocate without bound, truncated and garbage files,
        // headers claiming huge counts, an empty file, a directory, a FIFO and a dangling link
        // named like meshes. Expected: exit 1, every good object exported, every bad one named
        // in `failures` and in the summary with its file and what was wrong with it.
        const QString in = tmp_.path() + "/mixed";
        QDir().mkpath(in);
        std::set<std::string> good;
        for (int i = 0; i < 10; ++i) {
            const std::string name = "good" + std::to_string(i);
            writeObj(in + "/" + QString::fromStdString(name) + ".obj",
                     gf::primitives::box(0.03 + 0.003 * i, 0.04, 0.05, 2));
            good.insert(name);
        }
        const QString models = GF_ASSIMP_MODELS;
        QVERIFY(QFile::copy(models + "/Collada/duck.dae", in + "/good_duck.dae"));
        good.insert("good_duck");

        // Object name -> what its error must say ("a|b": either).
        std::map<std::string, std::string> reason;
        const std::map<std::string, std::string> broken = {
            {"OFF/invalid.off", "no valid triangles"},
            {"invalid/empty.obj", "the file is empty"},
            {"invalid/empty.off", "the file is empty"},
            {"invalid/empty.ply", "the file is empty"},
            {"invalid/empty.3ds", "the file is empty"},
            {"invalid/malformed.obj", "assimp could not read the file"},
            {"invalid/OutOfMemory.off", "declares 353535235358 vertices"},
            {"glTF2/wrongTypes/badArray.gltf", "was not of type \"array\""},
            {"glTF2/wrongTypes/badString.gltf", "was not of type \"string\""},
            {"glTF2/SchemaFailures/sceneWrongType.gltf", "was not of type \"uint\""},
        };
        for (const auto& [rel, why] : broken) {
            QString name = "assimp_" + QString::fromStdString(rel);
            name.replace('/', '_').replace('.', '_');
            const QString ext = QFileInfo(QString::fromStdString(rel)).suffix();
            QVERIFY(QFile::copy(models + "/" + QString::fromStdString(rel),
                                in + "/" + name + "." + ext));
            reason[name.toStdString()] = why;
        }

        std::string chunk(5000, '\0');
        std::uint64_t x = 0x2545F4914F6CDD1Dull;
        for (char& c : chunk) {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            c = char(x & 0xff);
        }
        const std::string plyHead = "ply\nformat binary_little_endian 1.0\nelement vertex 8\n"
                                    "property float x\nproperty float y\nproperty float z\n"
                                    "element face ";
        const std::string plyTail = "\nproperty list uchar int vertex_indices\nend_header\n";
        const std::map<std::string, std::pair<std::string, std::string>> made = {
            // Crash, unbounded memory or endless loop inside assimp: the loader's limits.
            {"cycle.dae",
             {collada("0 1 2",
                      "<node id=\"a\"><instance_node url=\"#b\"/></node>"
                      "<node id=\"b\"><instance_node url=\"#a\"/></node>",
                      "<node id=\"r\"><instance_node url=\"#a\"/></node>"),
              "crashed"}},
            {"nan_index.dae", {collada("0 1 nan", "", kGeometryNode), "(mesh.load_"}},
            {"denormal_index.dae", {collada("1e-320 1 2", "", kGeometryNode), "(mesh.load_"}},
            {"doubled.gltf", {doubledChildren(), "(mesh.load_"}},
            {"brackets.gltf", {std::string(200000, '['), "crashed|could not read"}},
            // assimp spins on this header; refused before it gets there.
            {"ply22.ply", {"ply\nformat ascii 1.0\n", "no end_header"}},
            // Counts that would make a parser allocate or loop far beyond the file.
            {"huge_faces.ply",
             {plyHead + "2000000000" + plyTail + std::string(96, '\0'), "declares"}},
            {"huge_stl.stl",
             {std::string(80, 'x') + std::string("\xff\xff\xff\xff", 4) + std::string(100, '\0'),
              "declares 4294967295 triangles"}},
            {"far_index.obj", {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 999999999\n", "out of range"}},
            // Truncated files.
            {"truncated_stl.stl",
             {std::string(80, 'x') + std::string("\x10\x00\x00\x00", 4) + std::string(60, '\0'),
              "declares 16 triangles"}},
            {"truncated_ply.ply", {plyHead + "12" + plyTail + std::string(40, '\0'), "truncated"}},
            {"half_face.obj", {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2", "no triangles"}},
            // Garbage.
            {"noise_obj.obj", {chunk, ""}},
            {"noise_stl.stl", {chunk, ""}},
            {"noise_ply.ply", {"ply\n" + chunk, ""}},
            {"noise_glb.glb", {"glTF" + chunk, ""}},
            {"repeats.obj", {"v 0 0 0\nv 1 0 0\nf 1 1 2\n", "no valid triangles"}},
            {"lines.obj", {"v 0 0 0\nv 1 0 0\nl 1 2\n", "no triangles"}},
            {"empty.off", {"", "the file is empty"}},
        };
        for (const auto& [file, content] : made) {
            writeText(in + "/" + QString::fromStdString(file), content.first);
            reason[file.substr(0, file.find('.'))] = content.second;
        }
        // Not files at all, but named like meshes. A directory is still searched.
        QDir().mkpath(in + "/hollow.obj");
        writeObj(in + "/hollow.obj/inside.obj", gf::primitives::box(0.05, 0.04, 0.03, 2));
        good.insert("inside");
        reason["hollow"] = "is a directory";
        QVERIFY(::mkfifo(QFile::encodeName(in + "/pipe.ply").constData(), 0600) == 0);
        reason["pipe"] = "named pipe (FIFO)|FIFO (named pipe)";
        QVERIFY(QFile::link(tmp_.path() + "/nowhere.stl", in + "/dangling.stl"));
        reason["dangling"] = "dangling";

        const QString cfg = tmp_.path() + "/mixed.json";
        writeText(cfg, json{{"mesh", {{"load_timeout", 3}, {"load_memory", 0.5}}},
                            {"sampling", {{"count", 200}}},
                            {"render", {{"views", 1}}}}
                           .dump());
        const QString out = tmp_.path() + "/mixed-out";
        const Run r =
            runApp({"--headless", "--config", cfg, "--input", in, "--output", out, "--jobs", "2"});
        QCOMPARE(r.code, 1);
        const json ds = json::parse(slurp(out + "/dataset.json"));
        std::set<std::string> ok, failed, expectedBad;
        for (const auto& [name, why] : reason)
            expectedBad.insert(name);
        for (const auto& o : ds["objects"]) {
            const std::string name = o["name"].get<std::string>();
            ok.insert(name);
            // Its label file and its depth image are in place (layout 2.0, docs/DATASET.md).
            QVERIFY2(QFile::exists(out + "/" +
                                   QString::fromStdString(o["labels"]["path"].get<std::string>())),
                     name.c_str());
            QCOMPARE(o["images"].size(), std::size_t(1));
            QVERIFY2(QFile::exists(out + "/" +
                                   QString::fromStdString(o["images"][0].get<std::string>())),
                     name.c_str());
        }
        for (const auto& f : ds["failures"]) {
            const std::string name = f["name"].get<std::string>();
            const std::string source = f["source"].get<std::string>();
            const std::string err = f["error"].get<std::string>();
            failed.insert(name);
            // The error starts with the file and says more than that.
            QVERIFY2(err.rfind(source + ": ", 0) == 0 && err.size() > source.size() + 10,
                     err.c_str());
            const auto it = reason.find(name);
            QVERIFY2(it != reason.end(), err.c_str());
            bool said = it->second.empty();
            for (const QString& alt : QString::fromStdString(it->second).split('|'))
                said = said || err.find(alt.toStdString()) != std::string::npos;
            QVERIFY2(said, qPrintable(QString::fromStdString(err + "\n  expected: " + it->second)));
            // ... and the summary on stderr names it the same way.
            QVERIFY2(r.err.contains(QString::fromStdString("failed: " + name + ": " + err)),
                     qPrintable(QString::fromStdString(name) + "\n" + r.err));
        }
        QCOMPARE(ok, good);
        QCOMPARE(failed, expectedBad);
        const QString summary = QString("%1 of %2 objects exported, %3 failed")
                                    .arg(good.size())
                                    .arg(good.size() + expectedBad.size())
                                    .arg(expectedBad.size());
        QVERIFY2(r.err.contains(summary), qPrintable(r.err));
        // The timings of the good objects are in report.json.
        const json rep = json::parse(slurp(out + "/report.json"));
        QCOMPARE(rep["objects"].size(), good.size());
    }

    void interruptDuringAStuckLoadStopsAtOnce() {
        const QString in = tmp_.path() + "/stuck";
        QDir().mkpath(in);
        writeObj(in + "/a_good.obj", gf::primitives::box(0.04, 0.05, 0.06, 2));
        // Grows without bound in assimp; with these limits only the interrupt can end it.
        writeText(in + "/b_stuck.gltf", doubledChildren());
        const QString cfg = tmp_.path() + "/stuck.json";
        writeText(cfg, json{{"mesh", {{"load_timeout", 3600}, {"load_memory", 64}}},
                            {"sampling", {{"count", 200}}},
                            {"render", {{"views", 1}}}}
                           .dump());
        const QString out = tmp_.path() + "/stuck-out";
        QProcess p;
        p.setProcessEnvironment(headlessEnv());
        p.start(GF_APP_PATH,
                {"--headless", "--config", cfg, "--input", in, "--output", out, "--jobs", "1"});
        QVERIFY(p.waitForStarted());
        // The good object is done, the stuck one is loading.
        QTRY_VERIFY_WITH_TIMEOUT(QFile::exists(out + "/labels/a_good.json"), 120000);
        QTest::qWait(500);
        QElapsedTimer since;
        since.start();
        ::kill(pid_t(p.processId()), SIGINT);
        QVERIFY(p.waitForFinished(120000));
        // One interrupt was enough: the run did not wait for the hour-long load limit (the
        // bound is loose on purpose; it separates "stopped" from "waited for the loader").
        QVERIFY2(since.elapsed() < 30000, qPrintable(QString::number(since.elapsed())));
        QCOMPARE(p.exitStatus(), QProcess::NormalExit);
        QCOMPARE(p.exitCode(), 130);
        QVERIFY(QFile::exists(out + "/dataset.json"));
        QVERIFY(json::accept(slurp(out + "/dataset.json")));
    }
};

QTEST_GUILESS_MAIN(TestCliLoader)
#include "test_cli_loader.moc"
