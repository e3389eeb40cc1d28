// The object's collision model for the physics trials: its convex hull when the mesh is convex,
// else a HACD convex decomposition (Bullet extras), in the body frame of the mesh's mass
// properties (docs/DESIGN.md 3.1, 3.4).
#include "core/common/Error.h"
#include "internal/PhysicsInternal.h"

#include <HACD/hacdHACD.h>
#include <LinearMath/btConvexHullComputer.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace gf {

namespace {

/// Hulls with at most this many vertices get polyhedral contact clipping (flat faces).
constexpr std::size_t kPolyhedralMaxVertices = 64;
/// Bullet's convex hull support function is linear in the vertex count: smooth hulls are
/// thinned to this many vertices (farthest-point subset; on a 3 cm sphere the thinned hull lies
/// within 0.2 mm of the full one).
constexpr std::size_t kMaxHullVertices = 128;

/// Farthest-point subset of `v` with at most `k` points, starting from the point farthest from
/// the centroid (deterministic).
std::vector<Vec3> thinPoints(const std::vector<Vec3>& v, std::size_t k) {
    if (v.size() <= k)
        return v;
    Vec3 c = Vec3::Zero();
    for (const Vec3& p : v)
        c += p / double(v.size());
    std::size_t first = 0;
    for (std::size_t i = 1; i < v.size(); ++i)
        if ((v[i] - c).squaredNorm() > (v[first] - c).squaredNorm())
            first = i;
    std::vector<double> d(v.size(), std::numeric_limits<double>::infinity());
    std::vector<Vec3> out;
    std::size_t next = first;
    while (out.size() < k) {
        out.push_back(v[next]);
        std::size_t best = 0;
        double bestD = -1;
        for (std::size_t i = 0; i < v.size(); ++i) {
            d[i] = std::min(d[i], (v[i] - v[next]).squaredNorm());
            if (d[i] > bestD) {
                bestD = d[i];
                best = i;
            }
        }
        next = best;
    }
    return out;
}

/// Convex hull of a point set: vertices and fan-triangulated faces.
CollisionModel::Piece convexHull(const std::vector<Vec3>& points) {
    CollisionModel::Piece piece;
    if (points.size() < 4)
        return piece;
    btConvexHullComputer hull;
    hull.compute(points.data()->data(), (int)sizeof(Vec3), (int)points.size(), 0.0, 0.0);
    for (int i = 0; i < hull.vertices.size(); ++i)
        piece.vertices.push_back(fromBt(hull.vertices[i]));
    for (int f = 0; f < hull.faces.size(); ++f) {
        const btConvexHullComputer::Edge* first = &hull.edges[hull.faces[f]];
        const int v0 = first->getSourceVertex();
        const btConvexHullComputer::Edge* e = first->getNextEdgeOfFace();
        while (e->getTargetVertex() != v0) {
            piece.faces.push_back({v0, e->getSourceVertex(), e->getTargetVertex()});
            e = e->getNextEdgeOfFace();
        }
    }
    return piece;
}

double pieceVolume(const CollisionModel::Piece& p) {
    if (p.vertices.empty())
        return 0;
    const Vec3 o = p.vertices[0];
    double v = 0;
    for (const Face& f : p.faces)
        v += (p.vertices[f[0]] - o).dot((p.vertices[f[1]] - o).cross(p.vertices[f[2]] - o));
    return std::abs(v) / 6.0;
}

/// HACD decomposition of the mesh. Concavity is given as a fraction of the object's size; HACD
/// normalises the input so that its largest extent is `scaleFactor` (1000 by default) and
/// measures concavity in those units.
std::vector<CollisionModel::Piece> hacdPieces(const TriMesh& mesh, const Config& cfg) {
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
    if (!hacd.Compute())
        throw Error("HACD convex decomposition failed");

    std::vector<CollisionModel::Piece> pieces;
    for (size_t c = 0; c < hacd.GetNClusters(); ++c) {
        const size_t np = hacd.GetNPointsCH(c), nt = hacd.GetNTrianglesCH(c);
        std::vector<HACD::Vec3<HACD::Real>> cp(np);
        std::vector<HACD::Vec3<long>> ct(nt);
        hacd.GetCH(c, cp.data(), ct.data());
        std::vector<Vec3> v;
        v.reserve(np);
        for (const auto& p : cp)
            v.emplace_back(p.X(), p.Y(), p.Z());
        // Re-hull the piece's points: consistent winding and no interior points for Bullet.
        CollisionModel::Piece piece = convexHull(v);
        if (!piece.vertices.empty() && pieceVolume(piece) > 0)
            pieces.push_back(std::move(piece));
    }
    return pieces;
}

} // namespace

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

    const Piece hull = convexHull(mesh.mesh.vertices);
    const double hullVolume = pieceVolume(hull);
    if (hull.vertices.empty() || !(hullVolume > 0))
        throw Error("physics: the mesh is flat (its convex hull has no volume)");
    m->volumeRatio_ = mesh.report.volume > 0 ? mesh.report.volume / hullVolume : 0.0;
    m->convex_ = mesh.report.volume > 0 && m->volumeRatio_ >= 1.0 - cfg.physics.convexity_tolerance;

    const std::string& mode = cfg.physics.collision;
    const bool useHull = mode == "hull" || (mode == "auto" && m->convex_);
    task.checkCancel();
    if (useHull) {
        m->kind_ = "hull";
        m->pieces_.push_back(hull);
    } else {
        m->kind_ = "hacd";
        m->pieces_ = hacdPieces(mesh.mesh, cfg);
        if (m->pieces_.empty())
            throw Error("physics: the HACD convex decomposition produced no pieces");
    }
    task.checkCancel();

    // Bullet shapes in the body frame. A small collision margin: Bullet's default (4 cm) would
    // swell a 5 cm object by 80 %.
    const Isometry toBody = m->bodyFrame_.inverse();
    const Vec3 extent = mesh.mesh.bboxMax() - mesh.mesh.bboxMin();
    const double margin = std::min(0.0005, 0.01 * extent.maxCoeff());
    auto makeHull = [&](const Piece& p) {
        auto shape = std::make_unique<btConvexHullShape>();
        for (const Vec3& v : thinPoints(p.vertices, kMaxHullVertices))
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
    m->seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return m;
}

} // namespace gf
