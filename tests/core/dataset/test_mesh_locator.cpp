// Finding an exported object's mesh again (core/dataset/MeshLocator.h): relative to the
// dataset, as written, then in a mesh folder by the source's relative path (most specific
// first), accepted only on the recorded SHA-256; a same-named file with other bytes is "changed".
// Hostile inputs: a folder that does not exist, absolute sources, "..", a directory or a FIFO
// named like the mesh, an empty record.
#include "core/common/Error.h"
#include "core/common/Sha256.h"
#include "core/dataset/MeshLocator.h"

#include <QTemporaryDir>
#include <QtTest>

#include <sys/stat.h>

#include <atomic>
#include <filesystem>
#include <fstream>

using namespace gf;
namespace fs = std::filesystem;

namespace {

void write(const fs::path& p, const std::string& bytes) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << bytes;
}

const std::string kMesh = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
const std::string kOther = "v 0 0 0\nv 2 0 0\nv 0 2 0\nf 1 2 3\n";

} // namespace

class TestMeshLocator : public QObject {
    Q_OBJECT

    QTemporaryDir tmp_;
    fs::path root_, dir_; // the dataset, the user's mesh folder
    std::string sha_;

private slots:
    void init() {
        QVERIFY(tmp_.isValid());
        const fs::path t = tmp_.path().toStdString();
        fs::remove_all(t / "case");
        root_ = t / "case" / "dataset";
        dir_ = t / "case" / "meshes";
        fs::create_directories(root_);
        fs::create_directories(dir_);
        sha_ = sha256Hex(kMesh);
    }

    void candidateOrderMostSpecificFirst() {
        const auto c = meshCandidatePaths("ycb/a/mesh.obj", root_, dir_);
        const std::vector<fs::path> want = {root_ / "ycb/a/mesh.obj", "ycb/a/mesh.obj",
                                            dir_ / "ycb/a/mesh.obj", dir_ / "a/mesh.obj",
                                            dir_ / "mesh.obj"};
        QCOMPARE(c, want);
        // No folder: only the dataset-relative and the written path.
        QCOMPARE(meshCandidatePaths("ycb/a/mesh.obj", root_).size(), std::size_t(2));
        // Built-ins and empty sources name no file.
        QVERIFY(meshCandidatePaths("builtin:cube", root_, dir_).empty());
        QVERIFY(meshCandidatePaths("", root_, dir_).empty());
    }

    void foundRelativeToTheDataset() {
        write(root_ / "meshes/m.obj", kMesh);
        const MeshLookup r = locateMesh("meshes/m.obj", sha_, root_, dir_);
        QCOMPARE(r.status, MeshStatus::Found);
        QCOMPARE(r.path, root_ / "meshes/m.obj");
        QCOMPARE(r.looked.size(), std::size_t(1)); // stops at the first match
        QCOMPARE(r.looked[0].second, MeshProbe::Matches);
    }

    void foundAsWrittenWhenAbsolute() {
        const fs::path abs = tmp_.path().toStdString() + "/case/elsewhere/m.obj";
        write(abs, kMesh);
        const MeshLookup r = locateMesh(abs.string(), sha_, root_);
        QCOMPARE(r.status, MeshStatus::Found);
        QCOMPARE(r.path, abs);
    }

    void foundInTheFolderByName() {
        write(dir_ / "mesh.obj", kMesh);
        const MeshLookup r = locateMesh("ycb/a/mesh.obj", sha_, root_, dir_);
        QCOMPARE(r.status, MeshStatus::Found);
        QCOMPARE(r.path, dir_ / "mesh.obj");
        QCOMPARE(r.looked.size(), std::size_t(5));
        for (int i = 0; i < 4; ++i)
            QCOMPARE(r.looked[std::size_t(i)].second, MeshProbe::Absent);
        QVERIFY(QString::fromStdString(r.describe()).contains("found at"));
    }

    void foundInTheFolderByRelativePathMostSpecificFirst() {
        // Three same-named files: the deepest match wins, the others are not even hashed.
        write(dir_ / "ycb/a/mesh.obj", kMesh);
        write(dir_ / "a/mesh.obj", kMesh);
        write(dir_ / "mesh.obj", kMesh);
        MeshLookup r = locateMesh("ycb/a/mesh.obj", sha_, root_, dir_);
        QCOMPARE(r.status, MeshStatus::Found);
        QCOMPARE(r.path, dir_ / "ycb/a/mesh.obj");
        QCOMPARE(r.looked.size(), std::size_t(3));
        // The most specific one holds other bytes: the next one with the recorded bytes is used.
        write(dir_ / "ycb/a/mesh.obj", kOther);
        r = locateMesh("ycb/a/mesh.obj", sha_, root_, dir_);
        QCOMPARE(r.status, MeshStatus::Found);
        QCOMPARE(r.path, dir_ / "a/mesh.obj");
        QCOMPARE(r.looked[2].second, MeshProbe::Differs);
        // An absolute source contributes its components after the root.
        fs::remove(dir_ / "a/mesh.obj");
        r = locateMesh("/data/scans/ycb/a/mesh.obj", sha_, root_, dir_);
        QCOMPARE(r.status, MeshStatus::Found);
        QCOMPARE(r.path, dir_ / "mesh.obj");
    }

    void sameNameWrongHashIsChanged() {
        write(dir_ / "mesh.obj", kOther);
        const MeshLookup r = locateMesh("ycb/a/mesh.obj", sha_, root_, dir_);
        QCOMPARE(r.status, MeshStatus::Changed);
        QCOMPARE(r.path, dir_ / "mesh.obj");
        QVERIFY(!r.found());
        QCOMPARE(r.looked.back().second, MeshProbe::Differs);
        QCOMPARE(QString::fromStdString(r.describe()),
                 QString::fromStdString("changed: " + (dir_ / "mesh.obj").string() +
                                        " differs from the recorded SHA-256"));
        // The same at the dataset-relative place: changed there too, the folder's copy wins.
        write(root_ / "ycb/a/mesh.obj", kOther);
        write(dir_ / "a/mesh.obj", kMesh);
        const MeshLookup r2 = locateMesh("ycb/a/mesh.obj", sha_, root_, dir_);
        QCOMPARE(r2.status, MeshStatus::Found);
        QCOMPARE(r2.path, dir_ / "a/mesh.obj");
    }

    void nothingIsMissingWithEveryPlaceLookedAt() {
        const MeshLookup r = locateMesh("ycb/a/mesh.obj", sha_, root_, dir_);
        QCOMPARE(r.status, MeshStatus::Missing);
        QVERIFY(r.path.empty());
        QCOMPARE(r.looked.size(), std::size_t(5));
        const QString d = QString::fromStdString(r.describe());
        QVERIFY2(d.startsWith("not found (looked for "), qPrintable(d));
        QVERIFY(d.contains(QString::fromStdString((dir_ / "a/mesh.obj").string())));
    }

    void hostileFolderDoesNotExist() {
        const fs::path gone = dir_ / "no" / "such";
        const MeshLookup r = locateMesh("mesh.obj", sha_, root_, gone);
        QCOMPARE(r.status, MeshStatus::Missing);
        QCOMPARE(r.looked.back().first, gone / "mesh.obj");
        QCOMPARE(r.looked.back().second, MeshProbe::Absent);
        // A file given as the folder: nothing under it either, and no throw.
        write(dir_ / "plain", kMesh);
        QCOMPARE(locateMesh("mesh.obj", sha_, root_, dir_ / "plain").status, MeshStatus::Missing);
    }

    void hostileDotDotNeverLeavesTheFolder() {
        // A mesh beside the folder, reachable only by climbing out of it.
        write(dir_.parent_path() / "outside.obj", kMesh);
        write(dir_ / "sub" / "x.obj", kMesh);
        for (const fs::path& p : meshCandidatePaths("../outside.obj", fs::path(), dir_ / "sub"))
            QVERIFY2(p == "../outside.obj" || p.string().rfind((dir_ / "sub").string(), 0) == 0,
                     p.c_str());
        const auto c = meshCandidatePaths("a/../../b/./x.obj", root_, dir_);
        // Under the folder only the components after the last "..", without ".".
        QCOMPARE(c.size(), std::size_t(4));
        QCOMPARE(c[2], dir_ / "b/x.obj");
        QCOMPARE(c[3], dir_ / "x.obj");
        // A source made only of climbs adds nothing under the folder.
        for (const fs::path& p : meshCandidatePaths("../..", root_, dir_))
            QVERIFY(p.string().rfind(dir_.string(), 0) != 0);
        // ".." found under the folder by what follows it.
        write(dir_ / "b/x.obj", kMesh);
        const MeshLookup r = locateMesh("a/../../b/./x.obj", sha_, root_, dir_);
        QCOMPARE(r.status, MeshStatus::Found);
        QCOMPARE(r.path, dir_ / "b/x.obj");
    }

    void hostileDirectoryOrFifoNamedLikeTheMesh() {
        fs::create_directories(dir_ / "a/mesh.obj"); // a directory
        QCOMPARE(::mkfifo((dir_ / "mesh.obj").c_str(), 0600), 0);
        const MeshLookup r = locateMesh("ycb/a/mesh.obj", sha_, root_, dir_);
        QCOMPARE(r.status, MeshStatus::Missing); // neither hashed (a FIFO would block)
        QCOMPARE(r.looked[3].second, MeshProbe::NotAFile);
        QCOMPARE(r.looked[4].second, MeshProbe::NotAFile);
        QVERIFY(QString::fromStdString(r.describe()).contains("(not a regular file)"));
        // A link to the real file is followed.
        write(dir_ / "real.obj", kMesh);
        fs::create_symlink(dir_ / "real.obj", dir_ / "linked.obj");
        QCOMPARE(locateMesh("linked.obj", sha_, root_, dir_).status, MeshStatus::Found);
    }

    void hostileEmptyRecordOrSource() {
        write(root_ / "mesh.obj", kMesh);
        // No recorded digest: nothing can be accepted, the file is reported as differing.
        QCOMPARE(locateMesh("mesh.obj", "", root_).status, MeshStatus::Changed);
        const MeshLookup none = locateMesh("", sha_, root_, dir_);
        QCOMPARE(none.status, MeshStatus::Missing);
        QVERIFY(none.looked.empty());
        QCOMPARE(locateMesh("builtin:cube", sha_, root_, dir_).status, MeshStatus::Builtin);
        QCOMPARE(QString(meshStatusName(MeshStatus::Changed)), QString("changed"));
    }

    void manyObjectsReportProgressAndCancel() {
        write(dir_ / "one.obj", kMesh);
        write(dir_ / "two.obj", kOther);
        const std::vector<MeshRecord> recs = {{"x/one.obj", sha_},
                                              {"x/two.obj", sha_},
                                              {"builtin:sphere", ""},
                                              {"x/three.obj", sha_}};
        std::vector<double> seen;
        TaskContext task;
        task.onProgress = [&](double f) { seen.push_back(f); };
        const auto r = locateMeshes(recs, root_, dir_, task);
        QCOMPARE(r.size(), std::size_t(4));
        QCOMPARE(r[0].status, MeshStatus::Found);
        QCOMPARE(r[1].status, MeshStatus::Changed);
        QCOMPARE(r[2].status, MeshStatus::Builtin);
        QCOMPARE(r[3].status, MeshStatus::Missing);
        QCOMPARE(seen, (std::vector<double>{0.25, 0.5, 0.75, 1.0}));
        std::atomic<bool> stop{true};
        task.cancelFlag = &stop;
        QVERIFY_THROWS_EXCEPTION(Cancelled, locateMeshes(recs, root_, dir_, task));
    }
};

QTEST_APPLESS_MAIN(TestMeshLocator)
#include "test_mesh_locator.moc"
