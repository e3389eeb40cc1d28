// The physics collision model (docs/PHYSICS.md, "The collision model") on shapes with known
// answers: a box and a noisy, slightly dented box get their hull; an L, a U and a torus get
// several pieces holding their analytic volume within tolerance; the piece bounds hold;
// decimation bounds the triangles; a mesh with a small hole is closed; the disk cache returns a
// bit-identical model (trials included), ignores corrupt, truncated and foreign entries,
// survives an unwritable folder and keys on the settings; a cancel from a progress callback or
// from another thread stops every phase and leaves no cache entry; progress is monotone; the
// model is the same with 1 and 2 threads.
#include "core/common/Error.h"
#include "core/common/FileUtil.h"
#include "core/common/Rng.h"
#include "core/mesh/Mesh.h"
#include "core/mesh/Primitives.h"
#include "core/physics/Physics.h"

// TBB before Qt: Qt's `emit` macro breaks tbb/profiling.h.
#include <tbb/global_control.h>

#include <QtTest>

#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <thread>

using namespace gf;
namespace fs = std::filesystem;

namespace {

PreparedMesh prepare(TriMesh m) {
    return prepareMesh(std::move(m), PrepareOptions{}, "test");
}

double piecesVolume(const CollisionModel& m) {
    double v = 0;
    for (const CollisionModel::Piece& p : m.pieces()) {
        const Vec3 o = p.vertices[0];
        double s = 0;
        for (const Face& f : p.faces)
            s += (p.vertices[f[0]] - o).dot((p.vertices[f[1]] - o).cross(p.vertices[f[2]] - o));
        v += std::abs(s) / 6.0;
    }
    return v;
}

/// A U: base bar 0.08 x 0.015 with two prongs 0.015 wide reaching 0.06, extruded 0.03 along z.
/// Volume (0.08 * 0.06 - 0.05 * 0.045) * 0.03.
TriMesh uShape() {
    const double w = 0.08, h = 0.06, t = 0.015, d = 0.03;
    const std::vector<std::array<double, 2>> outline = {{0, 0},     {w, 0}, {w, h}, {w - t, h},
                                                        {w - t, t}, {t, t}, {t, h}, {0, h}};
    TriMesh u;
    const int n = (int)outline.size();
    for (int z = 0; z < 2; ++z)
        for (const auto& p : outline)
            u.vertices.push_back(Vec3(p[0], p[1], z * d));
    const std::vector<std::array<int, 4>> quads = {{0, 1, 4, 5}, {0, 5, 6, 7}, {1, 2, 3, 4}};
    for (const auto& q : quads) {
        u.faces.push_back({q[0], q[2], q[1]});
        u.faces.push_back({q[0], q[3], q[2]});
        u.faces.push_back({q[0] + n, q[1] + n, q[2] + n});
        u.faces.push_back({q[0] + n, q[2] + n, q[3] + n});
    }
    for (int k = 0; k < n; ++k) {
        const int a = k, b = (k + 1) % n;
        u.faces.push_back({a, b, b + n});
        u.faces.push_back({a, b + n, a + n});
    }
    return u;
}

/// A box scanned with noise: every vertex moved along its face normal by N(0, sigma), plus a
/// press mark `dent` deep (cosine profile, radius 15 mm) in the middle of the top face.
TriMesh noisyBox(double sigma, double dent) {
    TriMesh m = primitives::box(0.06, 0.05, 0.04, 24);
    m.updateDerived();
    std::vector<Vec3> n(m.vertices.size(), Vec3::Zero());
    for (std::size_t f = 0; f < m.faces.size(); ++f)
        for (int k = 0; k < 3; ++k)
            n[m.faces[f][k]] += m.faceNormals[f];
    Rng rng(42);
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
        double d = rng.normal(0.0, sigma);
        const double r = (m.vertices[i] - Vec3(0, 0, 0.02)).norm();
        if (r < 0.015)
            d -= dent * 0.5 * (1 + std::cos(kPi * r / 0.015));
        m.vertices[i] += d * n[i].normalized();
    }
    return m;
}

bool sameBits(const CollisionModel& a, const CollisionModel& b) {
    if (a.kind() != b.kind() || a.pieces().size() != b.pieces().size())
        return false;
    for (std::size_t i = 0; i < a.pieces().size(); ++i) {
        const auto &p = a.pieces()[i], &q = b.pieces()[i];
        if (p.vertices.size() != q.vertices.size() || p.faces != q.faces)
            return false;
        if (std::memcmp(p.vertices.data(), q.vertices.data(), p.vertices.size() * sizeof(Vec3)))
            return false;
    }
    return true;
}

/// A parallel-jaw squeeze across the x leg of the L (thickness 0.02 along y) at x = 0.06.
GraspCandidate lShapeGrasp() {
    GraspCandidate c;
    c.contacts = {Vec3(0.06, 0, 0.015), Vec3(0.06, 0.02, 0.015)};
    c.normals = {-Vec3::UnitY(), Vec3::UnitY()};
    c.samples = {-1, -1};
    c.center = 0.5 * (c.contacts[0] + c.contacts[1]);
    c.axis = Vec3::UnitY();
    c.approach = Vec3::UnitZ();
    c.width = 0.02;
    c.mode = "squeeze";
    return c;
}

/// A fine torus: enough work in every phase for a cancel to land inside it.
TriMesh bigTorus() {
    return primitives::torus(0.04, 0.012, 160, 64);
}

} // namespace

class TestCollisionModel : public QObject {
    Q_OBJECT

private slots:
    void init();
    void cleanup();
    void boxGetsHull();
    void noisyDentedBoxGetsHull();
    void concaveShapesGetPiecesWithTheirVolume();
    void boundsOnPiecesAndVertices();
    void decimationBoundsTriangles();
    void smallHoleIsClosed();
    void openSurfaceStillDecomposes();
    void hacdStillAvailable();
    void cacheRoundTripIsBitIdentical();
    void corruptCacheIsIgnoredAndRebuilt();
    void unwritableCacheStillBuilds();
    void cacheKeyFollowsSettings();
    void cancelFromProgressCallbackStopsEveryPhase();
    void cancelFromAnotherThread();
    void progressIsMonotoneThroughThePhases();
    void sameModelWithOneAndTwoThreads();

private:
    std::unique_ptr<QTemporaryDir> dir_;
    fs::path cache() const { return fs::path(dir_->path().toStdString()) / "collision"; }
    int entries() const {
        int n = 0;
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(cache(), ec))
            n += e.path().extension() == ".gfcm" ? 1 : 0;
        return n;
    }
};

void TestCollisionModel::init() {
    dir_ = std::make_unique<QTemporaryDir>();
    QVERIFY(dir_->isValid());
    qputenv("GRASPFORGE_CACHE_DIR", dir_->path().toLocal8Bit());
}

void TestCollisionModel::cleanup() {
    dir_.reset();
}

void TestCollisionModel::boxGetsHull() {
    Config cfg;
    const PreparedMesh pm = prepare(primitives::box(0.05, 0.04, 0.03));
    const auto m = CollisionModel::build(pm, cfg);
    QCOMPARE(m->kind(), std::string("hull"));
    QVERIFY(m->convex());
    QCOMPARE(int(m->pieces().size()), 1);
    QCOMPARE(int(m->pieces()[0].vertices.size()), 8);
    QVERIFY(std::abs(m->volumeRatio() - 1.0) < 1e-9);
    QVERIFY(std::abs(m->piecesVolumeRatio() - 1.0) < 1e-9);
    QVERIFY(m->concavityDepth() < 1e-12);
    QCOMPARE(m->cacheStatus(), std::string("not used (hull)"));
    QCOMPARE(entries(), 0);
}

void TestCollisionModel::noisyDentedBoxGetsHull() {
    Config cfg;
    // 0.25 mm noise and a 1 mm dent on a 6 x 5 x 4 cm box: its volume is 94-97 % of its hull's,
    // below the old 98 % rule, yet a hull serves it (docs/PHYSICS.md, "box-like").
    const PreparedMesh pm = prepare(noisyBox(0.00025, 0.001));
    QVERIFY(pm.report.closed);
    const auto m = CollisionModel::build(pm, cfg);
    QVERIFY2(m->volumeRatio() < 0.98 && m->volumeRatio() > 0.9,
             qPrintable(QString::number(m->volumeRatio())));
    QVERIFY2(m->concavityDepth() < 0.03 * 0.06, qPrintable(QString::number(m->concavityDepth())));
    QCOMPARE(m->kind(), std::string("hull"));
    QVERIFY(m->convex());
    QVERIFY(m->piecesVolumeRatio() < 1.15);
    // A real concavity on the same box is not noise: a 12 mm deep press mark.
    const auto deep = CollisionModel::build(prepare(noisyBox(0.00025, 0.012)), cfg);
    QVERIFY2(deep->concavityDepth() > 0.03 * 0.06,
             qPrintable(QString::number(deep->concavityDepth())));
    QCOMPARE(deep->kind(), std::string("decomposition"));
    QVERIFY(!deep->convex());
}

void TestCollisionModel::concaveShapesGetPiecesWithTheirVolume() {
    Config cfg;
    struct Shape {
        const char* name;
        TriMesh mesh;
        double volume; // analytic
        double tolerance;
        std::size_t minPieces;
    };
    const double R = 0.04, r = 0.012;
    std::vector<Shape> shapes;
    shapes.push_back({"L", primitives::lShape(0.08, 0.02, 0.03),
                      (2 * 0.08 * 0.02 - 0.02 * 0.02) * 0.03, 0.03, 2});
    shapes.push_back({"U", uShape(), (0.08 * 0.06 - 0.05 * 0.045) * 0.03, 0.05, 3});
    // The polygonal torus (96 x 48) is within 0.3 % of the smooth one's 2 pi^2 R r^2.
    shapes.push_back(
        {"torus", primitives::torus(R, r, 96, 48), 2 * kPi * kPi * R * r * r, 0.15, 8});
    for (Shape& s : shapes) {
        const PreparedMesh pm = prepare(std::move(s.mesh));
        QVERIFY(std::abs(pm.report.volume - s.volume) < 0.004 * s.volume);
        const auto m = CollisionModel::build(pm, cfg);
        const double v = piecesVolume(*m);
        const QString what = QString("%1: %2 pieces, volume %3 of %4")
                                 .arg(s.name)
                                 .arg(m->pieces().size())
                                 .arg(v, 0, 'g', 6)
                                 .arg(s.volume, 0, 'g', 6);
        QCOMPARE(m->kind(), std::string("decomposition"));
        QVERIFY2(!m->convex(), qPrintable(what));
        QVERIFY2(m->pieces().size() >= s.minPieces, qPrintable(what));
        // Pieces are hulls of parts of the solid: never less than its volume (up to rounding).
        QVERIFY2(v > (1 - 1e-6) * pm.report.volume, qPrintable(what));
        QVERIFY2(v < (1 + s.tolerance) * s.volume, qPrintable(what));
        QVERIFY2(std::abs(m->piecesVolumeRatio() - v / pm.report.volume) < 1e-9, qPrintable(what));
        QCOMPARE(m->mass(), pm.mass.mass);
    }
}

void TestCollisionModel::boundsOnPiecesAndVertices() {
    Config cfg;
    cfg.physics.collision_max_pieces = 5;
    cfg.physics.collision_piece_vertices = 12;
    const PreparedMesh pm = prepare(primitives::torus(0.04, 0.012, 96, 48));
    const auto m = CollisionModel::build(pm, cfg);
    QVERIFY(m->pieces().size() >= 2 && m->pieces().size() <= 5);
    for (const auto& p : m->pieces())
        QVERIFY2(p.vertices.size() <= 12, qPrintable(QString::number(p.vertices.size())));
    cfg.physics.collision_max_pieces = 1;
    const auto one = CollisionModel::build(pm, cfg);
    QCOMPARE(int(one->pieces().size()), 1);
}

void TestCollisionModel::decimationBoundsTriangles() {
    Config cfg;
    cfg.physics.collision_decimate = 1500;
    const PreparedMesh pm = prepare(primitives::torus(0.04, 0.012, 160, 64)); // 20480 triangles
    const auto m = CollisionModel::build(pm, cfg);
    QVERIFY2(m->decimatedTriangles() > 0 && m->decimatedTriangles() <= 1500,
             qPrintable(QString::number(m->decimatedTriangles())));
    // The decimated torus keeps its shape: the pieces still hold its volume.
    QVERIFY2(m->piecesVolumeRatio() > 0.97 && m->piecesVolumeRatio() < 1.15,
             qPrintable(QString::number(m->piecesVolumeRatio())));
    cfg.physics.collision_decimate = 0; // never
    cfg.physics.collision_max_pieces = 2;
    QCOMPARE(CollisionModel::build(pm, cfg)->decimatedTriangles(), 20480);
}

void TestCollisionModel::smallHoleIsClosed() {
    Config cfg;
    // A subdivided box with two triangles missing: a 4 mm hole in a 5 cm box.
    TriMesh box = primitives::box(0.05, 0.05, 0.05, 12);
    box.faces.erase(box.faces.begin() + 6, box.faces.begin() + 8);
    const PreparedMesh pm = prepare(box);
    QVERIFY(!pm.report.closed);
    const auto m = CollisionModel::build(pm, cfg);
    QVERIFY2(std::abs(m->volume() - 0.05 * 0.05 * 0.05) < 1e-3 * 0.05 * 0.05 * 0.05,
             qPrintable(QString::number(m->volume())));
    QCOMPARE(m->kind(), std::string("hull"));
    QVERIFY(m->convex());
}

void TestCollisionModel::openSurfaceStillDecomposes() {
    Config cfg;
    // An L prism without its top cap: the hole is as large as the mesh, so it stays open; with
    // no volume, the depth rule alone splits it at the inner corner.
    TriMesh l = primitives::lShape(0.08, 0.02, 0.03);
    TriMesh open = l;
    open.faces.clear();
    for (std::size_t f = 0; f < l.faces.size(); ++f)
        if (!(f < 8 && f % 2 == 1)) // extrude() pushes bottom, top for each cap triangle
            open.faces.push_back(l.faces[f]);
    const PreparedMesh pm = prepare(open);
    QVERIFY(!pm.report.closed);
    const auto m = CollisionModel::build(pm, cfg);
    QCOMPARE(m->volume(), 0.0);
    QCOMPARE(m->piecesVolumeRatio(), 0.0);
    QVERIFY(!m->convex());
    QCOMPARE(m->kind(), std::string("decomposition"));
    QVERIFY2(m->pieces().size() >= 2, qPrintable(QString::number(m->pieces().size())));
    // The pieces no longer fill the L's notch: together they hold far less than its hull.
    const double lVolume = (2 * 0.08 * 0.02 - 0.02 * 0.02) * 0.03;
    QVERIFY2(piecesVolume(*m) < 1.1 * lVolume, qPrintable(QString::number(piecesVolume(*m))));
}

void TestCollisionModel::hacdStillAvailable() {
    Config cfg;
    cfg.physics.collision = "hacd";
    const PreparedMesh pm = prepare(primitives::lShape(0.08, 0.02, 0.03));
    const auto m = CollisionModel::build(pm, cfg);
    QCOMPARE(m->kind(), std::string("hacd"));
    QVERIFY(m->pieces().size() >= 2);
    QCOMPARE(m->cacheStatus(), std::string("stored"));
    QCOMPARE(CollisionModel::build(pm, cfg)->cacheStatus(), std::string("loaded"));
    cfg.physics.collision = "hull";
    QCOMPARE(CollisionModel::build(pm, cfg)->kind(), std::string("hull"));
}

void TestCollisionModel::cacheRoundTripIsBitIdentical() {
    Config cfg;
    const PreparedMesh pm = prepare(primitives::lShape(0.08, 0.02, 0.03));
    Config off = cfg;
    off.physics.collision_cache = false;
    const auto fresh = CollisionModel::build(pm, off);
    QCOMPARE(fresh->cacheStatus(), std::string("off"));
    QCOMPARE(entries(), 0);
    const auto stored = CollisionModel::build(pm, cfg);
    QCOMPARE(stored->cacheStatus(), std::string("stored"));
    QCOMPARE(entries(), 1);
    const auto loaded = CollisionModel::build(pm, cfg);
    QCOMPARE(loaded->cacheStatus(), std::string("loaded"));
    QVERIFY(sameBits(*fresh, *stored));
    QVERIFY(sameBits(*fresh, *loaded));
    QCOMPARE(loaded->piecesVolumeRatio(), fresh->piecesVolumeRatio());
    QCOMPARE(loaded->decimatedTriangles(), 0); // nothing was decomposed
    // The trials on the cached model are the trials on the fresh one, bit for bit.
    const GraspCandidate c = lShapeGrasp();
    const auto a = runTrials(c, *fresh, cfg, "parallel_jaw");
    const auto b = runTrials(c, *loaded, cfg, "parallel_jaw");
    QCOMPARE(a.size(), b.size());
    int heldCount = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
        QCOMPARE(a[k].outcome.result, b[k].outcome.result);
        QCOMPARE(a[k].outcome.translation, b[k].outcome.translation);
        QCOMPARE(a[k].outcome.rotation, b[k].outcome.rotation);
        heldCount += a[k].outcome.success ? 1 : 0;
    }
    QVERIFY2(heldCount == int(a.size()), "a firm grip across the leg of a light L holds");
}

void TestCollisionModel::corruptCacheIsIgnoredAndRebuilt() {
    Config cfg;
    const PreparedMesh pm = prepare(uShape());
    const auto fresh = CollisionModel::build(pm, cfg);
    QCOMPARE(fresh->cacheStatus(), std::string("stored"));
    QCOMPARE(entries(), 1);
    fs::path file;
    for (const auto& e : fs::directory_iterator(cache()))
        file = e.path();
    const std::string good = readFile(file);
    std::vector<std::string> bad;
    bad.push_back(good.substr(0, good.size() / 2));  // truncated
    bad.push_back(good.substr(0, 20));               // a header only
    bad.push_back(std::string());                    // empty
    bad.push_back(std::string(good.size(), '\xff')); // garbage
    std::string flipped = good;
    flipped[good.size() / 3] ^= 0x10; // one bit of a vertex
    bad.push_back(flipped);
    std::string longer = good + "trailing"; // the checksum no longer at the end
    bad.push_back(longer);
    for (std::size_t i = 0; i < bad.size(); ++i) {
        writeFileAtomic(file, bad[i]);
        const auto m = CollisionModel::build(pm, cfg);
        QVERIFY2(m->cacheStatus() == "stored",
                 qPrintable(QString("case %1: %2").arg(i).arg(m->cacheStatus().c_str())));
        QVERIFY(sameBits(*fresh, *m));
        QCOMPARE(readFile(file), good); // rewritten
    }
    // A folder in the cache's place of a file is skipped too.
    fs::remove(file);
    fs::create_directories(file);
    const auto m = CollisionModel::build(pm, cfg);
    QVERIFY(sameBits(*fresh, *m));
    QVERIFY2(m->cacheStatus().rfind("not stored", 0) == 0, m->cacheStatus().c_str());
}

void TestCollisionModel::unwritableCacheStillBuilds() {
    Config cfg;
    // The cache folder would have to be created inside a regular file.
    const fs::path blocker = fs::path(dir_->path().toStdString()) / "file";
    writeFileAtomic(blocker, "not a folder");
    qputenv("GRASPFORGE_CACHE_DIR", QByteArray::fromStdString(blocker.string()));
    const PreparedMesh pm = prepare(primitives::lShape(0.08, 0.02, 0.03));
    const auto m = CollisionModel::build(pm, cfg);
    QCOMPARE(m->kind(), std::string("decomposition"));
    QVERIFY2(m->cacheStatus().rfind("not stored: ", 0) == 0, m->cacheStatus().c_str());
    QVERIFY(m->cacheStatus().find(blocker.string()) != std::string::npos);
}

void TestCollisionModel::cacheKeyFollowsSettings() {
    Config cfg;
    const PreparedMesh pm = prepare(primitives::torus(0.04, 0.012, 48, 24));
    QCOMPARE(CollisionModel::build(pm, cfg)->cacheStatus(), std::string("stored"));
    Config fewer = cfg;
    fewer.physics.collision_max_pieces = 4;
    const auto f = CollisionModel::build(pm, fewer);
    QCOMPARE(f->cacheStatus(), std::string("stored"));
    QVERIFY(f->pieces().size() <= 4);
    QCOMPARE(entries(), 2);
    // Settings that do not shape the pieces share the entry.
    Config other = cfg;
    other.physics.grip_force = 5;
    other.physics.density = 900;
    QCOMPARE(CollisionModel::build(pm, other)->cacheStatus(), std::string("loaded"));
    // Another mesh is another entry, even if only one vertex moved.
    TriMesh moved = primitives::torus(0.04, 0.012, 48, 24);
    moved.vertices[5].x() += 1e-7;
    QCOMPARE(CollisionModel::build(prepare(moved), cfg)->cacheStatus(), std::string("stored"));
    QCOMPARE(entries(), 3);
}

void TestCollisionModel::cancelFromProgressCallbackStopsEveryPhase() {
    const PreparedMesh pm = prepare(bigTorus());
    for (const std::string mode : {"decomposition", "hacd"})
        for (const std::string phase : {"convexity test", "decimation", "decomposition"}) {
            Config cfg;
            cfg.physics.collision = mode;
            std::atomic<bool> cancel{false};
            std::string last;
            int reportsInPhase = 0;
            TaskContext task;
            task.cancelFlag = &cancel;
            task.onProgress = [&](double f) {
                last = collisionBuildPhase(f);
                // The convexity test reports only its start; the others are cancelled from a
                // report made inside their work.
                if (last == phase && ++reportsInPhase == (phase == "convexity test" ? 1 : 2))
                    cancel = true;
            };
            bool cancelled = false;
            try {
                CollisionModel::build(pm, cfg, task);
            } catch (const Cancelled&) {
                cancelled = true;
            }
            const QString what = QString::fromStdString(mode + " / " + phase);
            QVERIFY2(cancelled, qPrintable(what));
            QVERIFY2(cancel.load(), qPrintable(what));
            QVERIFY2(last == phase, qPrintable(what + ": stopped in " + last.c_str()));
            QCOMPARE(entries(), 0);
        }
}

void TestCollisionModel::cancelFromAnotherThread() {
    const PreparedMesh pm = prepare(bigTorus());
    Config cfg;
    cfg.physics.collision_max_pieces = 256;
    cfg.physics.collision_volume_excess = 0;
    cfg.physics.collision_concavity = 0;
    std::atomic<bool> cancel{false};
    std::mutex mutex;
    std::condition_variable started;
    bool decomposing = false;
    TaskContext task;
    task.cancelFlag = &cancel;
    task.onProgress = [&](double f) {
        if (std::string(collisionBuildPhase(f)) == "decomposition") {
            std::lock_guard<std::mutex> lock(mutex);
            decomposing = true;
            started.notify_all();
        }
    };
    std::thread canceller([&] {
        std::unique_lock<std::mutex> lock(mutex);
        started.wait(lock, [&] { return decomposing; });
        cancel = true;
    });
    bool cancelled = false;
    try {
        CollisionModel::build(pm, cfg, task);
    } catch (const Cancelled&) {
        cancelled = true;
    }
    {
        // Release the canceller if the build ended before ever decomposing.
        std::lock_guard<std::mutex> lock(mutex);
        decomposing = true;
        started.notify_all();
    }
    canceller.join();
    QVERIFY(cancelled);
    QCOMPARE(entries(), 0);
}

void TestCollisionModel::progressIsMonotoneThroughThePhases() {
    Config cfg;
    cfg.physics.collision_decimate = 2000;
    const PreparedMesh pm = prepare(primitives::torus(0.04, 0.012, 96, 48));
    std::vector<double> seen;
    TaskContext task;
    task.onProgress = [&](double f) { seen.push_back(f); };
    CollisionModel::build(pm, cfg, task);
    QVERIFY(seen.size() >= 5);
    QCOMPARE(seen.front(), 0.0);
    QCOMPARE(seen.back(), 1.0);
    std::vector<std::string> phases;
    for (std::size_t i = 0; i < seen.size(); ++i) {
        if (i > 0)
            QVERIFY2(seen[i] >= seen[i - 1],
                     qPrintable(QString("%1 after %2").arg(seen[i]).arg(seen[i - 1])));
        const std::string p = collisionBuildPhase(seen[i]);
        if (phases.empty() || phases.back() != p)
            phases.push_back(p);
    }
    const std::vector<std::string> expected = {"convexity test", "decimation", "decomposition",
                                               "collision shapes"};
    QCOMPARE(phases, expected);
}

void TestCollisionModel::sameModelWithOneAndTwoThreads() {
    Config cfg;
    cfg.physics.collision_cache = false;
    const PreparedMesh pm = prepare(primitives::torus(0.04, 0.012, 96, 48));
    std::shared_ptr<const CollisionModel> one, two;
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
        one = CollisionModel::build(pm, cfg);
    }
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
        two = CollisionModel::build(pm, cfg);
    }
    QVERIFY(one->pieces().size() > 1);
    QVERIFY(sameBits(*one, *two));
}

QTEST_GUILESS_MAIN(TestCollisionModel)
#include "test_collision_model.moc"
