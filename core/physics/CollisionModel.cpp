// The object's collision model for the physics trials (docs/DESIGN.md 3.1, 3.4; docs/PHYSICS.md,
// "The collision model"): its convex hull when the mesh is box-like, else a convex decomposition of
// the decimated mesh (our plane cuts, or Bullet's HACD), cached on disk, in the body frame of
// the mesh's mass properties.
#include "core/common/Error.h"
#include "core/common/Sha256.h"
#include "internal/Collision.h"
#include "internal/PhysicsInternal.h"

#include <HACD/hacdHACD.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace gf {

namespace {

/// Hulls with at most this many vertices get polyhedral contact clipping (flat faces).
constexpr std::size_t kPolyhedralMaxVertices = 64;
/// Bullet's convex hull support function is linear in the vertex count: smooth hulls are
/// thinned to this many vertices (farthest-point subset; on a 3 cm sphere the thinned hull lies
/// within 0.2 mm of the full one).
constexpr std::size_t kMaxHullVertices = 128;
/// Part of every cache key: bump when a change to the decimation or a decomposition changes its
/// pieces, so that entries of older code are not reused.
constexpr const char* kAlgorithmVersion = "graspforge collision model 1";

/// Holes up to this fraction of the bounding-box diagonal are closed for the collision model.
constexpr double kMaxHoleFraction = 0.1;

// Progress ranges of the phases (collisionBuildPhase names them).
constexpr double kDecimateFrom = 0.05, kDecomposeFrom = 0.35, kShapesFrom = 0.95;

CollisionModel::Piece toPiece(const collision::Hull& h) {
    CollisionModel::Piece p;
    p.vertices = h.vertices;
    p.faces = h.faces;
    return p;
}

/// HACD reports progress through a plain function pointer; the build on this thread listens.
thread_local const collision::Stage* tHacdStage = nullptr;

bool hacdCallback(const char*, double progress, double, std::size_t) {
    if (tHacdStage) {
        tHacdStage->report(progress / 100.0);
        // Unwinds through HACD's Simplify(): the HACD object lives in hacdPieces' frame and
        // frees its buffers in its destructor.
        tHacdStage->checkCancel();
    }
    return true;
}

/// HACD decomposition of the mesh. Concavity is given as a fraction of the object's size; HACD
/// normalises the input so that its largest extent is `scaleFactor` (1000 by default) and
/// measures concavity in those units. HACD calls back once per percent of its clustering, so a
/// cancel takes effect within one percent of its run.
std::vector<std::vector<Vec3>> hacdPieces(const TriMesh& mesh, const Config& cfg,
                                          const collision::Stage& stage) {
    std::vector<HACD::Vec3<HACD::Real>> pts;
    pts.reserve(mesh.vertices.size());
    for (const Vec3& v : mesh.vertices)
        pts.emplace_back(v.x(), v.y(), v.z());
    std::vector<HACD::Vec3<long>> tris;
    tris.reserve(mesh.faces.size());
    for (const Face& f : mesh.faces)
        tris.emplace_back(f[0], f[1], f[2]);

    HACD::HACD hacd;
    hacd.SetPoints(pts.data());
    hacd.SetNPoints(pts.size());
    hacd.SetTriangles(tris.data());
    hacd.SetNTriangles(tris.size());
    hacd.SetCompacityWeight(0.1);
    hacd.SetVolumeWeight(0.0);
    hacd.SetNClusters(1);
    hacd.SetNVerticesPerCH((size_t)cfg.physics.hacd_hull_vertices);
    hacd.SetConcavity(cfg.physics.hacd_concavity * hacd.GetScaleFactor());
    hacd.SetAddExtraDistPoints(false);
    hacd.SetAddNeighboursDistPoints(false);
    hacd.SetAddFacesPoints(true);
    hacd.SetCallBack(&hacdCallback);
    struct Listen {
        explicit Listen(const collision::Stage* s) { tHacdStage = s; }
        ~Listen() { tHacdStage = nullptr; }
    } listen(&stage);
    if (!hacd.Compute())
        throw Error("HACD convex decomposition failed");

    std::vector<std::vector<Vec3>> pieces;
    for (size_t c = 0; c < hacd.GetNClusters(); ++c) {
        const size_t np = hacd.GetNPointsCH(c), nt = hacd.GetNTrianglesCH(c);
        std::vector<HACD::Vec3<HACD::Real>> cp(np);
        std::vector<HACD::Vec3<long>> ct(nt);
        hacd.GetCH(c, cp.data(), ct.data());
        std::vector<Vec3> v;
        v.reserve(np);
        for (const auto& p : cp)
            v.emplace_back(p.X(), p.Y(), p.Z());
        pieces.push_back(std::move(v));
    }
    return pieces;
}

std::string number(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

/// Everything the pieces depend on: the exact mesh and the settings of the chosen kind.
std::string cacheKey(const TriMesh& mesh, const Config& cfg, const std::string& kind) {
    const auto& p = cfg.physics;
    std::string s = std::string(kAlgorithmVersion) + "\nmesh " + collision::meshHash(mesh) +
                    "\nkind " + kind + "\ndecimate " + std::to_string(p.collision_decimate);
    if (kind == "hacd")
        s += "\nhacd " + number(p.hacd_concavity) + " " + std::to_string(p.hacd_hull_vertices);
    else
        s += "\npieces " + std::to_string(p.collision_max_pieces) + " " +
             std::to_string(p.collision_piece_vertices) + "\nexcess " +
             number(p.collision_volume_excess) + "\nconcavity " + number(p.collision_concavity);
    return sha256Hex(s);
}

} // namespace

const char* collisionBuildPhase(double fraction) {
    if (fraction < kDecimateFrom)
        return "convexity test";
    if (fraction < kDecomposeFrom)
        return "decimation";
    if (fraction < kShapesFrom)
        return "decomposition";
    return "collision shapes";
}

CollisionModel::~CollisionModel() = default;

std::shared_ptr<const CollisionModel>
CollisionModel::build(const PreparedMesh& mesh, const Config& cfg, const TaskContext& task) {
    const auto t0 = std::chrono::steady_clock::now();
    std::shared_ptr<CollisionModel> m(new CollisionModel());
    const MassProperties& mp = mesh.mass;
    if (!(mp.mass > 0) || !mp.inertia.allFinite())
        throw Error("physics: the object has no mass (a mesh with no volume or area)");
    m->mass_ = mp.mass;
    m->com_ = mp.com;
    task.checkCancel();
    task.progress(0.0);

    // Principal axes; a right-handed frame.
    Eigen::SelfAdjointEigenSolver<Mat3> eig(0.5 * (mp.inertia + mp.inertia.transpose()));
    Mat3 axes = eig.eigenvectors();
    if (axes.determinant() < 0)
        axes.col(2) = -axes.col(2);
    const double floorI = 1e-6 * std::max(eig.eigenvalues().maxCoeff(), 1e-30);
    m->principalInertia_ = eig.eigenvalues().cwiseMax(floorI);
    m->bodyFrame_ = Isometry::Identity();
    m->bodyFrame_.linear() = axes;
    m->bodyFrame_.translation() = mp.com;

    // Box-like: closed, nearly the hull's volume, and no deep concavity (docs/PHYSICS.md).
    const collision::Hull hull = collision::convexHull(mesh.mesh.vertices);
    if (hull.vertices.empty() || !(hull.volume > 0))
        throw Error("physics: the mesh is flat (its convex hull has no volume)");
    task.checkCancel();
    const double extent = (mesh.mesh.bboxMax() - mesh.mesh.bboxMin()).maxCoeff();
    // A scan with a few small holes is closed for the collision model: its holes get fans
    // (inside the hull of their rims), and then it has a volume to keep.
    TriMesh surface = mesh.mesh;
    double volume = mesh.report.closed ? mesh.report.volume : 0.0;
    if (!mesh.report.closed &&
        collision::closeSmallHoles(surface, kMaxHoleFraction * mesh.mesh.bboxDiagonal()))
        volume = collision::signedVolume(surface);
    const bool closed = volume > 0;
    if (!closed)
        surface = mesh.mesh;
    m->volume_ = volume;
    m->volumeRatio_ = closed ? volume / hull.volume : 0.0;
    m->depth_ = collision::surfaceConcavity(mesh.mesh, hull);
    m->convex_ = closed && m->volumeRatio_ >= 1.0 - cfg.physics.convexity_tolerance &&
                 m->depth_ <= cfg.physics.collision_convex_depth * extent;
    task.checkCancel();
    task.progress(kDecimateFrom);

    const std::string& mode = cfg.physics.collision;
    const bool useHull = mode == "hull" || (mode == "auto" && m->convex_);
    if (useHull) {
        m->kind_ = "hull";
        m->pieces_.push_back(toPiece(hull));
        m->cacheStatus_ = "not used (hull)";
    } else {
        m->kind_ = mode == "hacd" ? "hacd" : "decomposition";
        const std::string key = cacheKey(surface, cfg, m->kind_);
        const std::filesystem::path folder =
            cfg.physics.collision_cache ? collision::cacheFolder() : std::filesystem::path();
        std::optional<collision::CachedModel> cached;
        if (cfg.physics.collision_cache)
            cached = collision::loadCached(folder, key);
        if (cached && cached->kind == m->kind_) {
            for (std::size_t i = 0; i < cached->vertices.size(); ++i) {
                Piece p;
                p.vertices = std::move(cached->vertices[i]);
                p.faces = std::move(cached->faces[i]);
                m->pieces_.push_back(std::move(p));
            }
            m->cacheStatus_ = "loaded";
        } else {
            const collision::Stage decimateStage{&task, kDecimateFrom, kDecomposeFrom};
            const collision::Stage decomposeStage{&task, kDecomposeFrom, kShapesFrom};
            const TriMesh coarse =
                collision::decimate(surface, cfg.physics.collision_decimate, decimateStage);
            m->decimatedTriangles_ = (int)coarse.faces.size();
            task.progress(kDecomposeFrom);
            std::vector<std::vector<Vec3>> points;
            std::size_t maxVertices = 0; // HACD bounds its hulls itself
            if (m->kind_ == "hacd") {
                points = hacdPieces(coarse, cfg, decomposeStage);
            } else {
                collision::DecompositionSettings s;
                s.closed = closed;
                s.maxPieces = cfg.physics.collision_max_pieces;
                s.volumeExcess = cfg.physics.collision_volume_excess * volume;
                s.depth = cfg.physics.collision_concavity * extent;
                points = collision::decompose(coarse, s, decomposeStage);
                maxVertices = (std::size_t)cfg.physics.collision_piece_vertices;
            }
            task.checkCancel();
            // Each piece is the hull of its points, bounded to maxVertices by a farthest-point
            // subset of the hull's vertices (inside the full hull: it only loses volume).
            for (const std::vector<Vec3>& pts : points) {
                collision::Hull h = collision::convexHull(pts);
                if (maxVertices > 0 && h.vertices.size() > maxVertices)
                    h = collision::convexHull(collision::farthestPoints(h.vertices, maxVertices));
                if (!h.vertices.empty() && h.volume > 0)
                    m->pieces_.push_back(toPiece(h));
            }
            if (m->pieces_.empty())
                throw Error("physics: the " + m->kind_ + " of the mesh produced no pieces");
            if (!cfg.physics.collision_cache) {
                m->cacheStatus_ = "off";
            } else {
                collision::CachedModel entry;
                entry.kind = m->kind_;
                for (const Piece& p : m->pieces_) {
                    entry.vertices.push_back(p.vertices);
                    entry.faces.push_back(p.faces);
                }
                const std::string why = collision::storeCached(folder, key, entry);
                m->cacheStatus_ = why.empty() ? "stored" : "not stored: " + why;
            }
        }
    }
    task.checkCancel();
    task.progress(kShapesFrom);

    double piecesVolume = 0;
    for (const Piece& p : m->pieces_)
        piecesVolume += collision::closedVolume(p.vertices, p.faces);
    m->piecesVolumeRatio_ = closed ? piecesVolume / volume : 0.0;

    // Bullet shapes in the body frame. A small collision margin: Bullet's default (4 cm) would
    // swell a 5 cm object by 80 %.
    const Isometry toBody = m->bodyFrame_.inverse();
    const double margin = std::min(0.0005, 0.01 * extent);
    auto makeHull = [&](const Piece& p) {
        auto shape = std::make_unique<btConvexHullShape>();
        for (const Vec3& v : collision::farthestPoints(p.vertices, kMaxHullVertices))
            shape->addPoint(toBt(toBody * v), false);
        shape->recalcLocalAabb();
        shape->setMargin(margin);
        // Flat faces (boxes, CAD parts) need polyhedral contact clipping: GJK alone gives one new
        // contact point per step and a fingertip pressed on a face wobbles. Hulls with many
        // vertices (smooth scans) keep GJK: clipping costs O(faces x vertices) per contact.
        if (shape->getNumPoints() <= (int)kPolyhedralMaxVertices)
            shape->initializePolyhedralFeatures();
        return shape;
    };
    m->impl_ = std::make_unique<Impl>();
    if (m->pieces_.size() == 1) {
        m->impl_->shape = makeHull(m->pieces_[0]);
    } else {
        auto compound = std::make_unique<btCompoundShape>(true, (int)m->pieces_.size());
        for (const Piece& p : m->pieces_) {
            m->impl_->children.push_back(makeHull(p));
            compound->addChildShape(btTransform::getIdentity(), m->impl_->children.back().get());
        }
        compound->setMargin(margin);
        m->impl_->shape = std::move(compound);
    }
    task.progress(1.0);
    m->seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return m;
}

} // namespace gf
