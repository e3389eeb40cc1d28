// Rays aimed exactly at the shared edges and vertices of closed, outward meshes, from outside: the
// first hit is never a back face. Embree's default triangle test is not watertight: a ray through
// a shared edge can miss both triangles and hit the far side of the object (a depth spike of
// centimetres, ~5e-6 of object pixels on real scans). RayScene builds its scenes in Embree's
// robust (watertight) mode; this test fails without it.
#include "core/common/Rng.h"
#include "core/geometry/RayScene.h"
#include "core/mesh/Mesh.h"
#include "core/mesh/Primitives.h"

#include <QTest>

#include <cmath>
#include <map>
#include <utility>

using namespace gf;

namespace {

struct Closed {
    const char* name;
    TriMesh mesh;
};

std::vector<Closed> closedMeshes() {
    std::vector<Closed> out;
    out.push_back({"sphere", primitives::sphere(0.03, 5)});
    out.push_back({"torus", primitives::torus(0.04, 0.012, 96, 48)});
    out.push_back({"cylinder", primitives::cylinder(0.025, 0.1, 96, 8)});
    out.push_back({"box", primitives::box(0.05, 0.04, 0.03, 12)});
    // As the pipeline sees them: welded, cleaned, oriented (prepareMesh).
    for (auto& c : out)
        c.mesh = prepareMesh(c.mesh, {}, c.name).mesh;
    return out;
}

/// A unit direction that enters the solid through a point shared by `faces` (an edge's two, or
/// all around a vertex): front-facing for every one of them by a margin, so the ray is not a
/// silhouette graze that may rightly miss or touch the edge only. Drawn around -n (n the mean
/// normal of the faces), widening to 75 degrees.
Vec3 inwardRay(const TriMesh& m, const std::vector<int>& faces, const Vec3& n, Rng& rng) {
    for (;;) {
        const Vec3 u = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
        if (u.dot(-n) <= std::cos(75.0 * kPi / 180.0))
            continue;
        bool entering = true;
        for (int f : faces)
            entering = entering && m.faceNormals[std::size_t(f)].dot(u) < -0.1;
        if (entering)
            return u;
    }
}

struct Stats {
    long rays = 0, hits = 0, backFaces = 0;
    long batchHits = 0, batchBackFaces = 0; ///< the same rays through intersect16 (depth images)
    double worst = 0; ///< largest distance from the aimed point to a back-face hit
};

/// Rays from 0.3 m away at every vertex and at points along every edge.
Stats shootAtEdges(const TriMesh& m, std::uint64_t seed) {
    const RayScene scene(m);
    Rng rng(seed);
    std::map<std::pair<int, int>, std::vector<int>> edgeFaces;
    for (int f = 0; f < int(m.faces.size()); ++f)
        for (int k = 0; k < 3; ++k) {
            int a = m.faces[std::size_t(f)][std::size_t(k)];
            int b = m.faces[std::size_t(f)][std::size_t((k + 1) % 3)];
            if (a > b)
                std::swap(a, b);
            edgeFaces[{a, b}].push_back(f);
        }
    Stats s;
    std::vector<float> ox, oy, oz, dx, dy, dz;
    auto shoot = [&](const Vec3& p, const std::vector<int>& faces) {
        Vec3 n = Vec3::Zero();
        for (int f : faces)
            n += m.faceNormals[std::size_t(f)];
        const Vec3 d = inwardRay(m, faces, n.normalized(), rng);
        const Vec3 o = p - 0.3 * d;
        ox.push_back(float(o.x()));
        oy.push_back(float(o.y()));
        oz.push_back(float(o.z()));
        dx.push_back(float(d.x()));
        dy.push_back(float(d.y()));
        dz.push_back(float(d.z()));
        const RayHit h = scene.intersectSeen(o, d);
        ++s.rays;
        if (!h.hit)
            return;
        ++s.hits;
        if (h.normal.dot(d) > 0) {
            ++s.backFaces;
            s.worst = std::max(s.worst, std::abs(h.t - 0.3));
        }
    };
    std::vector<std::vector<int>> vertexFaces(m.vertices.size());
    for (int f = 0; f < int(m.faces.size()); ++f)
        for (int k = 0; k < 3; ++k)
            vertexFaces[std::size_t(m.faces[std::size_t(f)][std::size_t(k)])].push_back(f);
    for (std::size_t v = 0; v < m.vertices.size(); ++v)
        shoot(m.vertices[v], vertexFaces[v]);
    for (const auto& [e, faces] : edgeFaces) {
        const Vec3& a = m.vertices[std::size_t(e.first)];
        const Vec3& b = m.vertices[std::size_t(e.second)];
        for (double t : {0.25, 0.5, 0.75, 1.0 / 3.0, 0.61803398875})
            shoot(a + t * (b - a), faces);
    }
    const int n = int(ox.size());
    std::vector<float> t(std::size_t(n), 0.f);
    std::vector<int> face(std::size_t(n), -1);
    scene.intersect16(ox.data(), oy.data(), oz.data(), dx.data(), dy.data(), dz.data(), n, 0.f,
                      1e30f, t.data(), face.data());
    for (int i = 0; i < n; ++i) {
        if (face[std::size_t(i)] < 0)
            continue;
        ++s.batchHits;
        const Vec3 d(dx[std::size_t(i)], dy[std::size_t(i)], dz[std::size_t(i)]);
        if (m.faceNormals[std::size_t(face[std::size_t(i)])].dot(d) > 0)
            ++s.batchBackFaces;
    }
    return s;
}

} // namespace

class TestEdgeRays : public QObject {
    Q_OBJECT

private slots:
    void noBackFaceThroughEdgesOrVertices() {
        for (const Closed& c : closedMeshes()) {
            const Stats s = shootAtEdges(c.mesh, 7);
            qInfo("%s: %ld rays at edges and vertices, %ld hits, %ld back faces (worst %.4f m)",
                  c.name, s.rays, s.hits, s.backFaces, s.worst);
            // Every ray is aimed at the surface: it must hit, and first hit the front.
            QCOMPARE(s.hits, s.rays);
            QCOMPARE(s.backFaces, 0L);
            QCOMPARE(s.batchHits, s.rays);
            QCOMPARE(s.batchBackFaces, 0L);
        }
    }

    /// Rays from inside (the grippers' through-object queries) see back faces by nature: the
    /// leak repair must leave them exactly as the plain query gives them.
    void backFacesFromInsideAreKept() {
        const TriMesh m = prepareMesh(primitives::sphere(0.03, 4), {}, "sphere").mesh;
        const RayScene scene(m);
        Rng rng(11);
        for (int i = 0; i < 2000; ++i) {
            const Vec3 d = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
            const Vec3 o =
                0.01 * Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
            const RayHit plain = scene.intersect(o, d);
            const RayHit seen = scene.intersectSeen(o, d);
            QVERIFY(plain.hit && seen.hit);
            QVERIFY(plain.normal.dot(d) > 0);
            QCOMPARE(seen.face, plain.face);
            QCOMPARE(seen.t, plain.t);
        }
    }
};

QTEST_APPLESS_MAIN(TestEdgeRays)
#include "test_edge_rays.moc"
