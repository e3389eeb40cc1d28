// The on-disk contract of docs/DATASET.md, end to end through the graspforge binary: JSON and
// HDF5 label files hold the same values (read back by tests/support/DatasetReader.h, written
// independently of the exporter's reader), byte-identical output for any --jobs and any input
// order, stable and collision-free ids (also for names that are not UTF-8), the gripper frames
// and camera-frame grasps, the single-file JSON, and the README's Python snippet run on a real
// export.
#include "core/dataset/Names.h"
#include "core/mesh/Primitives.h"
#include "support/CliRun.h"
#include "support/DatasetReader.h"
#include "support/JsonSchema.h"

#include <QtTest>

#include <cmath>
#include <set>
#include <sys/stat.h>
#include <unistd.h>

using nlohmann::json;
using namespace gftest;

namespace {

json loadJson(const QString& p) {
    return json::parse(slurpFile(p.toStdString()));
}

std::vector<std::string> schemaProblems(const json& doc, const char* schema) {
    SchemaChecker c(json::parse(slurpFile(std::string(GF_SOURCE_DIR "/docs/") + schema)));
    return c.check(doc);
}

bool sameNumber(double a, double b) {
    return (std::isnan(a) && std::isnan(b)) || a == b;
}

/// Every value of two label files, compared field by field.
QString labelDifference(const Labels& a, const Labels& b) {
    if (a.id != b.id || a.name != b.name || a.source != b.source || a.sha256 != b.sha256 ||
        a.gripper != b.gripper)
        return "identity";
    if (a.object != b.object)
        return "object record";
    if (a.candidates.size() != b.candidates.size())
        return "candidate count";
    for (std::size_t i = 0; i < a.candidates.size(); ++i) {
        const Candidate &x = a.candidates[i], &y = b.candidates[i];
        if (x.id != y.id || x.contacts != y.contacts || x.normals != y.normals ||
            x.center != y.center || x.axis != y.axis || x.approach != y.approach ||
            x.T_object_gripper != y.T_object_gripper || x.hasWidth != y.hasWidth ||
            x.width != y.width || x.mode != y.mode || x.freeApproaches != y.freeApproaches ||
            x.trials != y.trials || x.trialSuccess != y.trialSuccess || x.status != y.status ||
            x.reviewed != y.reviewed || x.metrics.size() != y.metrics.size())
            return QString("candidate %1").arg(i);
        for (const auto& [k, v] : x.metrics)
            if (!y.metrics.count(k) || !sameNumber(v, y.metrics.at(k)))
                return QString("candidate %1 metric %2").arg(i).arg(k.c_str());
    }
    if (a.views.size() != b.views.size())
        return "view count";
    for (std::size_t v = 0; v < a.views.size(); ++v) {
        const View &x = a.views[v], &y = b.views[v];
        if (x.index != y.index || x.png != y.png || x.exr != y.exr || x.points != y.points ||
            x.T_world_camera != y.T_world_camera || x.noise != y.noise ||
            x.grasps.size() != y.grasps.size())
            return QString("view %1").arg(v);
        for (std::size_t g = 0; g < x.grasps.size(); ++g)
            if (x.grasps[g].candidate != y.grasps[g].candidate ||
                x.grasps[g].pixels != y.grasps[g].pixels ||
                x.grasps[g].visible != y.grasps[g].visible)
                return QString("view %1 grasp %2").arg(v).arg(g);
    }
    if (a.files.size() != b.files.size())
        return "files";
    for (std::size_t i = 0; i < a.files.size(); ++i)
        if (a.files[i].path != b.files[i].path || a.files[i].size != b.files[i].size ||
            a.files[i].sha256 != b.files[i].sha256)
            return "file " + QString::fromStdString(a.files[i].path);
    if (a.counts != b.counts)
        return "counts";
    return {};
}

void compareTrees(const QString& a, const QString& b) {
    const QStringList fa = datasetFiles(a), fb = datasetFiles(b);
    QCOMPARE(fa, fb);
    QVERIFY(fa.size() >= 4);
    for (const QString& f : fa)
        QVERIFY2(slurpFile((a + "/" + f).toStdString()) == slurpFile((b + "/" + f).toStdString()),
                 qPrintable(f));
}

/// The documented reference of the parallel jaw's free approach directions, written out
/// independently: e1 = normalize(u x r), r the first world axis with |u_i| < 0.57, e2 = u x e1.
Vec3 documentedApproach(const Vec3& u, int k, int count) {
    const Vec3 r = std::abs(u.x()) < 0.57   ? Vec3::UnitX()
                   : std::abs(u.y()) < 0.57 ? Vec3::UnitY()
                                            : Vec3::UnitZ();
    const Vec3 e1 = u.cross(r).normalized();
    const Vec3 e2 = u.cross(e1);
    const double t = 2 * M_PI * k / count;
    return std::cos(t) * e1 + std::sin(t) * e2;
}

} // namespace

class TestDatasetLayout : public QObject {
    Q_OBJECT
    QTemporaryDir tmp_;
    QString dir(const QString& name) { return tmp_.path() + "/" + name; }

private slots:
    void hdf5HoldsTheSameValuesAsJson() {
        // simulated_success on a few candidates so that trials are in both files too.
        const json extra = {
            {"selection", {{"max_candidates", 8}}},
            {"metrics", {{"enabled", {"epsilon", "force_closure", "simulated_success"}}}},
            {"render", {{"noise", "kinect"}}}};
        const QString cj = writeConfig(tmp_.path(), extra, "json.json");
        json h = extra;
        h["export"] = {{"labels", "hdf5"}};
        const QString ch = writeConfig(tmp_.path(), h, "h5.json");
        const QString a = dir("fmt-json"), b = dir("fmt-h5"), b2 = dir("fmt-h5-j1");
        Run r = runApp({"--headless", "--config", cj, "--output", a, "--jobs", "2", "--quiet"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        r = runApp({"--headless", "--config", ch, "--output", b, "--jobs", "2", "--quiet"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        r = runApp({"--headless", "--config", ch, "--output", b2, "--jobs", "1", "--quiet"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        compareTrees(b, b2); // HDF5 files are byte-identical across --jobs too
        const json ma = loadJson(a + "/dataset.json"), mb = loadJson(b + "/dataset.json");
        QCOMPARE(mb["label_format"].get<std::string>(), std::string("hdf5"));
        QVERIFY(schemaProblems(mb, "dataset.schema.json").empty());
        QCOMPARE(ma["objects"].size(), mb["objects"].size());
        int trials = 0;
        for (std::size_t i = 0; i < ma["objects"].size(); ++i) {
            const json &oa = ma["objects"][i], &ob = mb["objects"][i];
            QCOMPARE(oa["id"], ob["id"]);
            QCOMPARE(oa["images"], ob["images"]);
            QVERIFY(QString::fromStdString(ob["labels"]["path"]).endsWith(".h5"));
            const Labels la =
                readLabelFile((a + "/").toStdString() + oa["labels"]["path"].get<std::string>());
            const Labels lb =
                readLabelFile((b + "/").toStdString() + ob["labels"]["path"].get<std::string>());
            const QString diff = labelDifference(la, lb);
            QVERIFY2(diff.isEmpty(), qPrintable(QString::fromStdString(la.id) + ": " + diff));
            QVERIFY(!la.candidates.empty() && !la.views.empty());
            for (const auto& c : la.candidates)
                trials += c.trials;
            // The images are the same bytes in both exports.
            for (const FileRec& f : la.files)
                QVERIFY(slurpFile((a + "/").toStdString() + f.path) ==
                        slurpFile((b + "/").toStdString() + f.path));
        }
        QVERIFY(trials > 0);
        QVERIFY(verifyDataset(b.toStdString()).empty());
    }

    void framesAndCameraGraspsFollowTheDocs() {
        for (const char* type : {"parallel_jaw", "vacuum", "three_finger"}) {
            const QString out = dir(QString("frames-") + type);
            const QString cfg = writeConfig(
                tmp_.path(), {{"gripper", {{"type", type}}}, {"render", {{"views", 3}}}},
                QString("frames-%1.json").arg(type));
            const Run r = runApp({"--headless", "--config", cfg, "--output", out, "--quiet"});
            QVERIFY2(r.code == 0, qPrintable(r.err));
            const json m = loadJson(out + "/dataset.json");
            const json& g = m["grippers"][type];
            QVERIFY2(!g.is_null(), type);
            QVERIFY(g["frame"]["origin"].get<std::string>().size() > 10);
            QVERIFY(g["frame"]["approach_sign"].get<std::string>().find("+z") != std::string::npos);
            const int count = g["approach_count"];
            const json& cam = m["camera"];
            const double fx = cam["fx"], fy = cam["fy"], cx = cam["cx"], cy = cam["cy"];
            int checked = 0, visible = 0;
            for (const auto& o : m["objects"]) {
                const Labels L = readLabelFile((out + "/").toStdString() +
                                               o["labels"]["path"].get<std::string>());
                for (const Candidate& c : L.candidates) {
                    const Eigen::Matrix3d R = c.T_object_gripper.topLeftCorner<3, 3>();
                    const Vec3 t = c.T_object_gripper.topRightCorner<3, 1>();
                    QVERIFY((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6);
                    QVERIFY(std::abs(R.determinant() - 1) < 1e-6);
                    QVERIFY((R.col(2) - c.approach).norm() < 1e-6); // z = approach
                    QCOMPARE(c.T_object_gripper.row(3), Eigen::RowVector4d(0, 0, 0, 1));
                    if (std::string(type) == "parallel_jaw") {
                        QVERIFY((t - c.center).norm() < 1e-6);
                        QVERIFY((R.col(0) - c.axis).norm() < 1e-6); // x = grasp axis
                        QVERIFY((c.contacts[1] - c.contacts[0]).normalized().dot(R.col(0)) > 0.999);
                        // The approach is one of the free directions, by the documented rule.
                        bool found = false;
                        for (int k : c.freeApproaches)
                            found =
                                found ||
                                (documentedApproach(c.axis, k, count) - c.approach).norm() < 1e-5;
                        QVERIFY(found);
                    } else if (std::string(type) == "vacuum") {
                        QVERIFY((t - c.contacts[0]).norm() < 1e-6);
                        QVERIFY((R.col(2) + c.normals[0]).norm() < 1e-6); // z = -n
                        QCOMPARE(c.freeApproaches, std::vector<int>{0});
                    } else {
                        QVERIFY((t - c.center).norm() < 1e-6);
                        Vec3 d = c.contacts[0] - c.center;
                        d -= R.col(2) * R.col(2).dot(d);
                        QVERIFY(d.normalized().dot(R.col(0)) > 0.999); // x towards contact 1
                        const Vec3 n = (c.contacts[1] - c.contacts[0])
                                           .cross(c.contacts[2] - c.contacts[0])
                                           .normalized();
                        QVERIFY(std::abs(std::abs(n.dot(c.approach)) - 1) < 1e-5);
                    }
                }
                // Camera-frame grasps derived from T_world_camera project to the stored pixels.
                for (const View& v : L.views)
                    for (const ViewGrasp& vg : v.grasps) {
                        const CameraGrasp cg =
                            toCamera(L.candidates[std::size_t(vg.candidate)], v.T_world_camera);
                        for (std::size_t k = 0; k < cg.contacts.size(); ++k) {
                            const Vec3& p = cg.contacts[k];
                            const double u = fx * p.x() / p.z() + cx, w = fy * p.y() / p.z() + cy;
                            QVERIFY2(std::abs(u - vg.pixels[k].x()) < 1e-3 &&
                                         std::abs(w - vg.pixels[k].y()) < 1e-3,
                                     qPrintable(QString("%1 vs %2").arg(u).arg(vg.pixels[k].x())));
                            visible += vg.visible[k] ? 1 : 0;
                            ++checked;
                        }
                        const Mat4 T = cg.T_camera_gripper;
                        QVERIFY((T.topLeftCorner<3, 3>().col(2) - cg.approach).norm() < 1e-6);
                    }
            }
            QVERIFY2(checked > 10 && visible > 0, type);
        }
    }

    void idsIgnoreInputOrderAndJobs() {
        const QString in = dir("tree");
        for (const char* d : {"/A", "/B", "/B/sub"})
            QDir().mkpath(in + d);
        const auto box = gf::primitives::box(0.04, 0.05, 0.06, 2);
        writeObj((in + "/A/x.obj").toStdString(), box);
        writeObj((in + "/B/x.obj").toStdString(), box, 0.9);
        writeObj((in + "/A/y.obj").toStdString(), box, 0.8);
        writeObj((in + "/A/y.ply").toStdString(), box, 0.8); // an OBJ in PLY clothing: fails
        writeObj((in + "/B/sub/z.obj").toStdString(), box, 1.1);
        writeObj((in + "/lone.obj").toStdString(), box, 1.2);
        const QString cfg = writeConfig(tmp_.path(), {}, "tree.json");
        const QString a = dir("order-a"), b = dir("order-b");
        Run r = runApp({"--headless", "--config", cfg, "--input", in + "/A", in + "/B",
                        in + "/lone.obj", "--output", a, "--jobs", "1", "--quiet"});
        QVERIFY2(r.code == 0 || r.code == 1, qPrintable(r.err));
        r = runApp({"--headless", "--config", cfg, "--input", in + "/lone.obj", in + "/B",
                    in + "/A", "--output", b, "--jobs", "2", "--quiet"});
        QVERIFY2(r.code == 0 || r.code == 1, qPrintable(r.err));
        compareTrees(a, b);
        const json m = loadJson(a + "/dataset.json");
        std::set<std::string> ids;
        for (const auto& o : m["objects"])
            ids.insert(o["id"].get<std::string>());
        for (const auto& f : m["failures"])
            ids.insert(f["id"].get<std::string>());
        // Same relative path under two roots: the root's name comes first; a.obj and a.ply keep
        // their extensions; everything else is its relative path without extension.
        QCOMPARE(ids,
                 (std::set<std::string>{"A/x.obj", "B/x.obj", "y.obj", "y.ply", "sub/z", "lone"}));
        std::vector<std::string> order;
        for (const auto& o : m["objects"])
            order.push_back(o["id"]);
        QVERIFY(std::is_sorted(order.begin(), order.end()));
    }

    void namesThatLookAlikeStayDistinct() {
        const QString in = dir("alike");
        QDir().mkpath(in);
        int k = 0;
        for (const char* n : {"a b", "a_b", "a_b-2", "a%20b"})
            writeObj((in + "/" + n + ".obj").toStdString(),
                     gf::primitives::box(0.04 + 0.002 * k++, 0.05, 0.06, 2));
        const QString out = dir("alike-out");
        const Run r = runApp({"--headless", "--config", writeConfig(tmp_.path(), {}, "alike.json"),
                              "--input", in, "--output", out, "--quiet"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const json m = loadJson(out + "/dataset.json");
        std::map<std::string, std::string> idToName;
        for (const auto& o : m["objects"])
            idToName[o["id"]] = o["name"];
        QCOMPARE(idToName,
                 (std::map<std::string, std::string>{
                     {"a%20b", "a b"}, {"a%2520b", "a%20b"}, {"a_b", "a_b"}, {"a_b-2", "a_b-2"}}));
        for (const auto& [id, name] : idToName) {
            QCOMPARE(gf::unescapeId(id), name);
            QVERIFY(QFile::exists(out + "/depth/" + QString::fromStdString(id) + "/0000.png"));
        }
        // Four objects, four folders, every file its own.
        QCOMPARE(QDir(out + "/depth").entryList(QDir::Dirs | QDir::NoDotAndDotDot).size(), 4);
        QVERIFY(verifyDataset(out.toStdString()).empty());
    }

    void nonUtf8NamesWorkEndToEnd() {
        const std::string in = dir("latin1").toStdString();
        QDir().mkpath(QString::fromStdString(in));
        const std::string name = "caf\xe9"; // Latin-1, not UTF-8
        writeObj(in + "/" + name + ".obj", gf::primitives::box(0.04, 0.05, 0.06, 2));
        writeObj(in + "/plain.obj", gf::primitives::box(0.05, 0.05, 0.06, 2));
        const QString out = dir("latin1-out");
        const QStringList args = {"--headless",
                                  "--config",
                                  writeConfig(tmp_.path(), {}, "latin1.json"),
                                  "--input",
                                  QString::fromStdString(in),
                                  "--output",
                                  out,
                                  "--quiet"};
        Run r = runApp(args);
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const std::string text = slurpFile((out + "/dataset.json").toStdString());
        QVERIFY(gf::isValidUtf8(text));
        const json m = json::parse(text); // strict: invalid UTF-8 would throw
        QCOMPARE(m["objects"].size(), std::size_t(2));
        const json& o = m["objects"][0];
        QCOMPARE(o["id"].get<std::string>(), std::string("caf%E9"));
        QCOMPARE(gf::unescapeId(o["id"].get<std::string>()), name);
        QCOMPARE(o["name"].get<std::string>(), std::string("caf\\xe9"));
        QVERIFY(QFile::exists(out + "/depth/caf%E9/0000.png"));
        QVERIFY(QFile::exists(out + "/labels/caf%E9.json"));
        QVERIFY(verifyDataset(out.toStdString()).empty());
        r = runApp(QStringList(args) << "--resume");
        QVERIFY2(r.code == 0, qPrintable(r.err));
        r = runApp(QStringList(args.mid(0, args.size() - 1)) << "--resume"); // not quiet
        QVERIFY2(r.err.contains("(2 resumed)"), qPrintable(r.err));
        r = runApp({"export-json", out, dir("latin1-single")});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY(json::accept(slurpFile((dir("latin1-single") + "/dataset.json").toStdString())));
    }

    void inputsThatAreNotMeshFilesAreSaidForWhatTheyAre() {
        const QString d = dir("odd");
        QDir().mkpath(d);
        QVERIFY(::mkfifo((d + "/pipe.obj").toLocal8Bit().constData(), 0644) == 0);
        QVERIFY(::symlink("/nonexistent/target.obj",
                          (d + "/dangling.obj").toLocal8Bit().constData()) == 0);
        QVERIFY(::symlink((d + "/loop2.obj").toLocal8Bit().constData(),
                          (d + "/loop1.obj").toLocal8Bit().constData()) == 0);
        QVERIFY(::symlink((d + "/loop1.obj").toLocal8Bit().constData(),
                          (d + "/loop2.obj").toLocal8Bit().constData()) == 0);
        const QString cfg = writeConfig(tmp_.path(), {}, "odd.json");
        const struct {
            QString path, says;
        } cases[] = {{d + "/pipe.obj", "FIFO"},
                     {"/dev/zero", "character device"},
                     {d + "/dangling.obj", "dangling symbolic link"},
                     {d + "/loop1.obj", "symbolic link loop"},
                     {d + "/missing.obj", "does not exist"}};
        for (const auto& c : cases) {
            const Run r = runApp(
                {"--headless", "--config", cfg, "--input", c.path, "--output", dir("odd-out")});
            QCOMPARE(r.code, 2);
            QVERIFY2(r.err.contains(c.says) && r.err.contains(c.path), qPrintable(r.err));
        }
        // Inside a folder they are that object's failure; the good one is exported.
        writeObj((d + "/good.obj").toStdString(), gf::primitives::box(0.04, 0.05, 0.06, 2));
        const Run r = runApp({"--headless", "--config", cfg, "--input", d, "--output",
                              dir("odd-folder"), "--quiet"});
        QCOMPARE(r.code, 1);
        const json m = loadJson(dir("odd-folder") + "/dataset.json");
        QCOMPARE(m["objects"].size(), std::size_t(1));
        std::map<std::string, std::string> errors;
        for (const auto& f : m["failures"])
            errors[f["id"]] = f["error"];
        QCOMPARE(errors.size(), std::size_t(4));
        QVERIFY(errors["pipe"].find("FIFO") != std::string::npos);
        QVERIFY(errors["dangling"].find("dangling symbolic link") != std::string::npos);
        QVERIFY(errors["loop1"].find("symbolic link loop") != std::string::npos);
    }

    void zeroCandidatesAreWarnedAbout() {
        const QString d = dir("big");
        QDir().mkpath(d);
        // A 0.5 m cube: no two faces within the 0.07 m jaw.
        writeObj((d + "/crate.obj").toStdString(), gf::primitives::box(0.5, 0.5, 0.5, 2));
        writeObj((d + "/small.obj").toStdString(), gf::primitives::box(0.04, 0.05, 0.06, 2));
        const Run r = runApp({"--headless", "--config", writeConfig(tmp_.path(), {}, "big.json"),
                              "--input", d, "--output", dir("big-out"), "--quiet"});
        QCOMPARE(r.code, 0);
        // Only the crate is named (the small box is fine): in the list, and with its reason.
        QVERIFY2(r.err.contains("zero grasp candidates") &&
                     r.err.contains("removed them): crate\n") && r.err.contains("    crate: ") &&
                     r.err.contains("smallest bounding-box extent 0.5 m > max_width 0.07 m") &&
                     !r.err.contains("small:"),
                 qPrintable(r.err));
    }

    void singleJsonIsWrittenFromTheLabels() {
        const QString out = dir("single-src"), dest = dir("single-dst");
        Run r = runApp({"--headless", "--config", writeConfig(tmp_.path(), {}, "single.json"),
                        "--output", out, "--quiet"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        r = runApp({"export-json", out, dest});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const json s = loadJson(dest + "/dataset.json");
        QCOMPARE(s["layout"].get<std::string>(), std::string("single-file"));
        QCOMPARE(s["objects"].size(), std::size_t(3));
        QCOMPARE(s["images"].size(), std::size_t(6));
        const json m = loadJson(out + "/dataset.json");
        for (const auto& im : s["images"]) {
            // Paths relative to DEST reach the dataset's files.
            QVERIFY(QFile::exists(dest + "/" + QString::fromStdString(im["file"])));
            const json* obj = nullptr;
            for (const auto& o : m["objects"])
                if (o["id"] == im["object_id"])
                    obj = &o;
            QVERIFY(obj);
            const Labels L = readLabelFile((out + "/").toStdString() +
                                           (*obj)["labels"]["path"].get<std::string>());
            const View& v = L.views[std::size_t(im["view"].get<int>())];
            QCOMPARE(im["grasps"].size(), v.grasps.size());
            for (std::size_t g = 0; g < v.grasps.size(); ++g) {
                const CameraGrasp cg =
                    toCamera(L.candidates[std::size_t(v.grasps[g].candidate)], v.T_world_camera);
                for (std::size_t k = 0; k < cg.contacts.size(); ++k)
                    QVERIFY((detail::v3(im["grasps"][g]["contacts"][k]) - cg.contacts[k]).norm() <
                            1e-6);
            }
        }
        // The manifest's folder cannot take it (its dataset.json is the manifest).
        r = runApp({"export-json", out, out});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains("manifest"), qPrintable(r.err));
        QCOMPARE(loadJson(out + "/dataset.json")["layout"].get<std::string>(),
                 std::string("manifest"));
        r = runApp({"export-json", out});
        QCOMPARE(r.code, 2);
    }
};

QTEST_GUILESS_MAIN(TestDatasetLayout)
#include "test_dataset_layout.moc"
