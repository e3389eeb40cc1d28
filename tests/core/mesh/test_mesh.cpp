// The mesh stage (docs/DESIGN.md 3.1): loading, cleaning, analysis, orientation, mass properties
// and curvature against analytic answers on known shapes, real files of every format, broken files.
#include "core/common/Error.h"
#include "core/mesh/Mesh.h"
#include "core/mesh/Primitives.h"

#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QTemporaryDir>
#include <QtTest>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace gf;

namespace {

const std::string kModels = GF_ASSIMP_MODELS;

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

bool near(double a, double b, double rel) {
    return std::abs(a - b) <= rel * std::abs(b);
}

TriMesh reversed(TriMesh m) {
    for (Face& f : m.faces) {
        std::swap(f[1], f[2]);
    }
    return m;
}

TriMesh translated(TriMesh m, const Vec3& t) {
    for (Vec3& v : m.vertices) {
        v += t;
    }
    return m;
}

TriMesh merged(const TriMesh& a, const TriMesh& b) {
    TriMesh m = a;
    const int base = static_cast<int>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
    for (Face f : b.faces) {
        for (int& i : f) {
            i += base;
        }
        m.faces.push_back(f);
    }
    return m;
}

/// Every face gets its own three vertices (like an STL soup).
TriMesh soup(const TriMesh& m) {
    TriMesh s;
    for (const Face& f : m.faces) {
        const int base = static_cast<int>(s.vertices.size());
        for (int i : f) {
            s.vertices.push_back(m.vertices[i]);
        }
        s.faces.push_back({base, base + 1, base + 2});
    }
    return s;
}

/// Outward-facing check: the face normal points away from the centroid of the mesh.
int inwardFaces(const PreparedMesh& p) {
    int bad = 0;
    for (std::size_t f = 0; f < p.mesh.faces.size(); ++f) {
        const Face& fc = p.mesh.faces[f];
        const Vec3 c =
            (p.mesh.vertices[fc[0]] + p.mesh.vertices[fc[1]] + p.mesh.vertices[fc[2]]) / 3.0;
        bad += p.mesh.faceNormals[f].dot(c - p.mass.com) < 0 ? 1 : 0;
    }
    return bad;
}

bool hasWarning(const MeshReport& r, const std::string& needle) {
    for (const std::string& w : r.warnings) {
        if (w.find(needle) != std::string::npos) {
            return true;
        }
    }
    return false;
}

bool writeFile(const QString& path, const QByteArray& data) {
    QFile f(path);
    if (!f.open(QIODevice::WriteOnly)) {
        return false;
    }
    return f.write(data) == data.size();
}

} // namespace

class TestMesh : public QObject {
    Q_OBJECT

private slots:
    void sphereAnalytic();
    void cubeAnalytic();
    void cylinderAnalytic();
    void torusCurvature();
    void flippedSphereIsReoriented();
    void partiallyFlippedIsMadeConsistent();
    void nestedShellsKeepCavityInward();
    void openBoxUsesSurfaceCentroid();
    void duplicatesAndDegeneratesAreCleaned();
    void twoDisjointBoxes();
    void selfIntersectionsAreCounted();
    void selfIntersectionsAreSampledOnLargeMeshes();
    void scaleAndWarnings();
    void badInputThrows();
    void moebiusStripIsReported();
    void deterministic();
    void realFilesLoad_data();
    void realFilesLoad();
    void nodeTransformsAreApplied();
    void polygonsAreTriangulated();
    void brokenFilesThrow_data();
    void brokenFilesThrow();
    void prepareTiming();
};

void TestMesh::sphereAnalytic() {
    const double r = 0.03;
    const PreparedMesh p = prepareMesh(primitives::sphere(r, 4), {}, "sphere");
    const MeshReport& rep = p.report;
    QCOMPARE(rep.triangles, 5120);
    QCOMPARE(rep.components, 1);
    QVERIFY(rep.closed);
    QCOMPARE(rep.boundaryEdges, 0);
    QCOMPARE(rep.nonManifoldEdges, 0);
    QCOMPARE(rep.selfIntersections, 0);
    QCOMPARE(rep.removedDegenerate, 0);
    QCOMPARE(rep.removedDuplicate, 0);
    QCOMPARE(rep.weldedVertices, 0);
    QVERIFY(!rep.reoriented);
    QVERIFY(rep.warnings.empty());
    const double V = 4.0 / 3.0 * kPi * r * r * r;
    QVERIFY2(near(rep.volume, V, 0.01), qPrintable(QString::number(rep.volume)));
    QVERIFY(near(rep.surfaceArea, 4 * kPi * r * r, 0.01));
    QVERIFY(near(rep.bboxDiagonal, 2 * r * std::sqrt(3.0), 0.01));

    QCOMPARE(QString::fromStdString(p.mass.comMethod), QString("volume"));
    QVERIFY(p.mass.com.norm() < 1e-9);
    QVERIFY(near(p.mass.mass, 500.0 * rep.volume, 1e-9));
    const double I = 0.4 * p.mass.mass * r * r;
    for (int i = 0; i < 3; ++i) {
        QVERIFY2(near(p.mass.inertia(i, i), I, 0.02),
                 qPrintable(QString::number(p.mass.inertia(i, i) / I)));
        for (int j = 0; j < 3; ++j) {
            if (i != j) {
                QVERIFY(std::abs(p.mass.inertia(i, j)) < 1e-3 * I);
            }
        }
    }
    QVERIFY(near(p.mass.characteristicLength, r, 1e-6));

    // Normals: unit and radial. Curvature: H = 1/r, K = 1/r^2.
    QCOMPARE(p.vertexNormals.size(), p.mesh.vertices.size());
    double worstDot = 1;
    for (std::size_t i = 0; i < p.mesh.vertices.size(); ++i) {
        QVERIFY(std::abs(p.vertexNormals[i].norm() - 1) < 1e-12);
        worstDot = std::min(worstDot, p.vertexNormals[i].dot(p.mesh.vertices[i].normalized()));
    }
    QVERIFY(worstDot > 0.999);
    const double H = median(p.vertexMeanCurvature), K = median(p.vertexGaussianCurvature);
    QVERIFY2(near(H, 1 / r, 0.03), qPrintable(QString::number(H * r)));
    QVERIFY2(near(K, 1 / (r * r), 0.03), qPrintable(QString::number(K * r * r)));
    QVERIFY(*std::min_element(p.vertexMeanCurvature.begin(), p.vertexMeanCurvature.end()) > 0);
    QVERIFY(near(totalCurvature(H, K), 2 / r, 0.03));
}

void TestMesh::cubeAnalytic() {
    const double a = 0.05;
    const PreparedMesh p = prepareMesh(primitives::box(a, a, a, 3), {}, "cube");
    QVERIFY(p.report.closed);
    QCOMPARE(p.report.components, 1);
    QCOMPARE(p.report.triangles, 6 * 9 * 2);
    QCOMPARE(p.report.selfIntersections, 0);
    QVERIFY(near(p.report.volume, 1.25e-4, 1e-9));
    QVERIFY(near(p.report.surfaceArea, 6 * a * a, 1e-9));
    QVERIFY(p.mass.com.norm() < 1e-12);
    const double m = 500 * 1.25e-4;
    QVERIFY(near(p.mass.mass, m, 1e-9));
    const double I = m * (a * a + a * a) / 12;
    for (int i = 0; i < 3; ++i) {
        QVERIFY(near(p.mass.inertia(i, i), I, 1e-9));
        for (int j = 0; j < 3; ++j) {
            if (i != j) {
                QVERIFY(std::abs(p.mass.inertia(i, j)) < 1e-9 * I);
            }
        }
    }
    QVERIFY(near(p.mass.characteristicLength, a / 2 * std::sqrt(3.0), 1e-9));
    // Flat face interiors: no curvature.
    int flat = 0;
    for (std::size_t i = 0; i < p.mesh.vertices.size(); ++i) {
        const Vec3 q = p.mesh.vertices[i].cwiseAbs();
        const int onFaces = (q.array() > a / 2 - 1e-9).count();
        if (onFaces == 1) {
            QVERIFY(std::abs(p.vertexMeanCurvature[i]) < 1e-6);
            QVERIFY(std::abs(p.vertexGaussianCurvature[i]) < 1e-6);
            ++flat;
        }
    }
    QCOMPARE(flat, 6 * 4);

    // Off-centre box: the COM follows, the inertia about it does not change.
    const PreparedMesh q =
        prepareMesh(translated(primitives::box(a, a, a), Vec3(0.2, -0.1, 0.05)), {}, "moved");
    QVERIFY((q.mass.com - Vec3(0.2, -0.1, 0.05)).norm() < 1e-12);
    QVERIFY((q.mass.inertia - p.mass.inertia).norm() < 1e-9 * I);
}

void TestMesh::cylinderAnalytic() {
    const double r = 0.02, h = 0.08;
    const PreparedMesh p = prepareMesh(primitives::cylinder(r, h, 96), {}, "cyl");
    QVERIFY(p.report.closed);
    QVERIFY(near(p.report.volume, kPi * r * r * h, 0.01));
    QVERIFY(near(p.report.surfaceArea, 2 * kPi * r * (r + h), 0.01));
    QVERIFY(p.mass.com.norm() < 1e-9);
    const double m = p.mass.mass;
    QVERIFY(near(p.mass.inertia(2, 2), 0.5 * m * r * r, 0.02));
    QVERIFY(near(p.mass.inertia(0, 0), m * (3 * r * r + h * h) / 12, 0.02));
    QVERIFY(near(p.mass.inertia(1, 1), m * (3 * r * r + h * h) / 12, 0.02));
}

void TestMesh::torusCurvature() {
    const double R = 0.04, r = 0.01;
    const PreparedMesh p = prepareMesh(primitives::torus(R, r, 96, 48), {}, "torus");
    QVERIFY(p.report.closed);
    QCOMPARE(p.report.components, 1);
    QCOMPARE(p.report.selfIntersections, 0);
    QVERIFY(near(p.report.volume, 2 * kPi * kPi * R * r * r, 0.02));
    QVERIFY(near(p.report.surfaceArea, 4 * kPi * kPi * R * r, 0.02));
    QVERIFY(p.mass.com.norm() < 1e-9);
    // Equators: K = cos(v) / (r (R + r cos v)), H = (R + 2 r cos v) / (2 r (R + r cos v)).
    std::vector<double> kIn, kOut, hIn, hOut;
    for (std::size_t i = 0; i < p.mesh.vertices.size(); ++i) {
        const Vec3& v = p.mesh.vertices[i];
        if (std::abs(v.z()) > 0.05 * r) {
            continue;
        }
        const double rho = std::hypot(v.x(), v.y());
        if (rho < R - 0.9 * r) {
            kIn.push_back(p.vertexGaussianCurvature[i]);
            hIn.push_back(p.vertexMeanCurvature[i]);
        } else if (rho > R + 0.9 * r) {
            kOut.push_back(p.vertexGaussianCurvature[i]);
            hOut.push_back(p.vertexMeanCurvature[i]);
        }
    }
    QVERIFY(kIn.size() >= 48 && kOut.size() >= 48);
    QVERIFY(*std::max_element(kIn.begin(), kIn.end()) < 0);
    QVERIFY(*std::min_element(kOut.begin(), kOut.end()) > 0);
    QVERIFY(near(median(kIn), -1 / (r * (R - r)), 0.1));
    QVERIFY(near(median(kOut), 1 / (r * (R + r)), 0.1));
    QVERIFY(near(median(hIn), (R - 2 * r) / (2 * r * (R - r)), 0.1));
    QVERIFY(near(median(hOut), (R + 2 * r) / (2 * r * (R + r)), 0.1));
    // Saddle points: |k1| + |k2| = 2 sqrt(H^2 - K) = |1/r - 1/(R - r)| + ... = 1/r + 1/(R-r).
    QVERIFY(near(totalCurvature(median(hIn), median(kIn)), 1 / r + 1 / (R - r), 0.1));
}

void TestMesh::flippedSphereIsReoriented() {
    const double r = 0.03;
    const TriMesh flipped = reversed(primitives::sphere(r, 3));
    const PreparedMesh p = prepareMesh(flipped, {}, "flipped");
    QVERIFY(p.report.reoriented);
    QVERIFY(p.report.closed);
    QVERIFY(near(p.report.volume, 4.0 / 3.0 * kPi * r * r * r, 0.02));
    QCOMPARE(inwardFaces(p), 0);
    QVERIFY(median(p.vertexMeanCurvature) > 0);

    // Orientation off: kept as is; volume reported positive with a warning, H follows normals.
    PrepareOptions keep;
    keep.orient = false;
    const PreparedMesh q = prepareMesh(flipped, keep, "flipped");
    QVERIFY(!q.report.reoriented);
    QVERIFY(q.report.volume > 0);
    QVERIFY(hasWarning(q.report, "inward"));
    QVERIFY(q.mass.com.norm() < 1e-9);
    QVERIFY(q.mass.mass > 0 && q.mass.inertia(0, 0) > 0);
    QVERIFY(median(q.vertexMeanCurvature) < 0);
}

void TestMesh::partiallyFlippedIsMadeConsistent() {
    TriMesh m = primitives::sphere(0.03, 3);
    for (std::size_t f = 0; f < m.faces.size(); f += 3) {
        std::swap(m.faces[f][1], m.faces[f][2]);
    }
    const PreparedMesh p = prepareMesh(m, {}, "mixed");
    QVERIFY(p.report.reoriented);
    QCOMPARE(inwardFaces(p), 0);
    QVERIFY(p.report.volume > 0);
}

void TestMesh::nestedShellsKeepCavityInward() {
    // A hollow box: outer 0.1, inner 0.04, both written outward. The cavity must face inward
    // (nesting parity), so the volume is the shell's.
    const TriMesh m = merged(primitives::box(0.1, 0.1, 0.1), primitives::box(0.04, 0.04, 0.04));
    const PreparedMesh p = prepareMesh(m, {}, "hollow");
    QCOMPARE(p.report.components, 2);
    QVERIFY(p.report.closed);
    QVERIFY(p.report.reoriented);
    QVERIFY(near(p.report.volume, 1e-3 - 6.4e-5, 1e-9));
    QVERIFY(p.mass.com.norm() < 1e-12);
    // Inner faces point to the centre.
    for (std::size_t f = 0; f < p.mesh.faces.size(); ++f) {
        const Vec3& v0 = p.mesh.vertices[p.mesh.faces[f][0]];
        if (v0.cwiseAbs().maxCoeff() < 0.03) {
            QVERIFY(p.mesh.faceNormals[f].dot(v0) < 0);
        }
    }
}

void TestMesh::openBoxUsesSurfaceCentroid() {
    const double a = 0.05;
    TriMesh m = primitives::box(a, a, a);
    std::vector<Face> kept;
    for (const Face& f : m.faces) {
        const bool top =
            m.vertices[f[0]].z() > 0 && m.vertices[f[1]].z() > 0 && m.vertices[f[2]].z() > 0;
        if (!top) {
            kept.push_back(f);
        }
    }
    m.faces = kept;
    QCOMPARE(int(m.faces.size()), 10);
    const PreparedMesh p = prepareMesh(m, {}, "open");
    QVERIFY(!p.report.closed);
    QCOMPARE(p.report.boundaryEdges, 4);
    QCOMPARE(p.report.nonManifoldEdges, 0);
    QCOMPARE(p.report.volume, 0.0);
    QVERIFY(!p.report.reoriented);
    QVERIFY(hasWarning(p.report, "not closed"));
    QCOMPARE(QString::fromStdString(p.mass.comMethod), QString("surface"));
    // Area-weighted centroid of the five faces: z = (-a/2 * a^2) / (5 a^2) = -a/10.
    QVERIFY((p.mass.com - Vec3(0, 0, -a / 10)).norm() < 1e-12);
    QVERIFY(near(p.mass.mass, 500 * 5 * a * a * 1e-3, 1e-9)); // 1 mm thin shell
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(p.mass.inertia);
    QVERIFY(eig.eigenvalues().minCoeff() > 0);
    QVERIFY(near(p.mass.inertia(0, 0), p.mass.inertia(1, 1), 1e-9));
    // Boundary vertices get neighbour averages: finite everywhere.
    for (double h : p.vertexMeanCurvature) {
        QVERIFY(std::isfinite(h));
    }

    // The same open box written inside out: flipped to face outward (enclosed-volume sign).
    const PreparedMesh q = prepareMesh(reversed(m), {}, "open");
    QVERIFY(q.report.reoriented);
    QCOMPARE(inwardFaces(p), 0);
    QCOMPARE(inwardFaces(q), 0);
}

void TestMesh::duplicatesAndDegeneratesAreCleaned() {
    const double a = 0.05;
    TriMesh m = soup(primitives::box(a, a, a)); // 12 faces, 36 vertices
    QCOMPARE(int(m.vertices.size()), 36);
    // A duplicate of face 0 with its own vertices, and the same face reversed.
    const Face f0 = m.faces[0];
    const int b = static_cast<int>(m.vertices.size());
    for (int i : f0) {
        m.vertices.push_back(m.vertices[i]);
    }
    m.faces.push_back({b, b + 1, b + 2});
    m.faces.push_back({f0[0], f0[2], f0[1]});
    // A face repeating an index and a zero-area face through an edge midpoint (a new vertex
    // that ends up unreferenced).
    m.faces.push_back({f0[0], f0[0], f0[1]});
    m.vertices.push_back(0.5 * (m.vertices[f0[0]] + m.vertices[f0[1]]));
    m.faces.push_back({f0[0], f0[1], static_cast<int>(m.vertices.size()) - 1});
    // A vertex that is off by far less than the weld tolerance.
    m.vertices[5] += Vec3(1e-13, -1e-13, 0);

    const PreparedMesh p = prepareMesh(m, {}, "dirty");
    QCOMPARE(p.report.weldedVertices, 36 + 3 - 8);
    QCOMPARE(p.report.removedDuplicate, 2);
    QCOMPARE(p.report.removedDegenerate, 2);
    QCOMPARE(p.report.triangles, 12);
    QCOMPARE(p.report.vertices, 8);
    QVERIFY(p.report.closed);
    QCOMPARE(p.report.components, 1);
    QVERIFY(near(p.report.volume, a * a * a, 1e-9));
    QVERIFY(p.mass.com.norm() < 1e-12);
}

void TestMesh::twoDisjointBoxes() {
    const TriMesh m = merged(translated(primitives::box(0.02, 0.02, 0.02), Vec3(-0.05, 0, 0)),
                             translated(primitives::box(0.02, 0.02, 0.02), Vec3(0.05, 0, 0)));
    const PreparedMesh p = prepareMesh(m, {}, "two");
    QCOMPARE(p.report.components, 2);
    QVERIFY(p.report.closed);
    QVERIFY(!p.report.reoriented);
    QCOMPARE(p.report.selfIntersections, 0);
    QVERIFY(near(p.report.volume, 2 * 8e-6, 1e-9));
    QVERIFY(p.mass.com.norm() < 1e-12);
    QVERIFY(near(p.mass.characteristicLength, std::sqrt(0.06 * 0.06 + 2 * 0.01 * 0.01), 1e-9));
}

void TestMesh::selfIntersectionsAreCounted() {
    const TriMesh m =
        merged(primitives::box(0.05, 0.05, 0.05),
               translated(primitives::box(0.05, 0.05, 0.05), Vec3(0.02, 0.01, 0.005)));
    const PreparedMesh p = prepareMesh(m, {}, "overlap");
    QVERIFY(p.report.selfIntersections > 0);
    QVERIFY(hasWarning(p.report, "self-intersecting"));
    // Faces meeting only at shared vertices/edges do not count: an L-shape and the torus.
    QCOMPARE(prepareMesh(primitives::lShape(0.08, 0.02, 0.03), {}, "L").report.selfIntersections,
             0);
    // Two separate triangles, one piercing the other.
    TriMesh t;
    t.vertices = {Vec3(0, 0, 0),
                  Vec3(0.01, 0, 0),
                  Vec3(0, 0.01, 0),
                  Vec3(0.002, 0.002, -0.005),
                  Vec3(0.002, 0.002, 0.005),
                  Vec3(0.02, 0.02, 0.0)};
    t.faces = {{0, 1, 2}, {3, 4, 5}};
    QCOMPARE(prepareMesh(t, {}, "pierce").report.selfIntersections, 1);
}

/// `copies` separate pairs of triangles, one piercing the other: exactly `copies` intersecting
/// pairs among 2 x copies faces.
static TriMesh piercingPairs(int copies) {
    TriMesh t;
    for (int k = 0; k < copies; ++k) {
        const Vec3 o(0.03 * (k % 100), 0.03 * (k / 100), 0);
        const int b = int(t.vertices.size());
        for (const Vec3& v :
             {Vec3(0, 0, 0), Vec3(0.01, 0, 0), Vec3(0, 0.01, 0), Vec3(0.002, 0.002, -0.005),
              Vec3(0.002, 0.002, 0.005), Vec3(0.02, 0.02, 0.0)})
            t.vertices.push_back(o + v);
        t.faces.push_back({b, b + 1, b + 2});
        t.faces.push_back({b + 3, b + 4, b + 5});
    }
    return t;
}

void TestMesh::selfIntersectionsAreSampledOnLargeMeshes() {
    // Up to 10 000 faces the count is exact and not marked as sampled.
    const PreparedMesh exact = prepareMesh(piercingPairs(5000), {}, "exact");
    QCOMPARE(exact.report.triangles, 10000);
    QCOMPARE(exact.report.selfIntersections, 5000);
    QCOMPARE(exact.report.selfIntersectionsSampled, 0.0);
    QVERIFY(hasWarning(exact.report, "exact: 5000 pairs of self-intersecting faces"));
    // Above, the pairs of the faces in a pseudo-random third of the grid cells (about 1024 faces
    // each) are tested and the count scaled by the faces over the faces tested: with pairs
    // spread evenly over the cells, within a few % of the true count.
    const PreparedMesh big = prepareMesh(piercingPairs(15000), {}, "big");
    QCOMPARE(big.report.triangles, 30000);
    const double f = big.report.selfIntersectionsSampled;
    QVERIFY2(f > 0.2 && f < 0.5, qPrintable(QString::number(f)));
    QVERIFY2(std::abs(big.report.selfIntersections - 15000) < 1500,
             qPrintable(QString::number(big.report.selfIntersections)));
    QVERIFY(hasWarning(big.report, "big: about "));
    QVERIFY(hasWarning(big.report, "% of the faces)"));
    // The subset is fixed: the same mesh gives the same estimate.
    QCOMPARE(prepareMesh(piercingPairs(15000), {}, "again").report.selfIntersections,
             big.report.selfIntersections);
    // No intersections stay no intersections when sampled.
    const PreparedMesh sphere = prepareMesh(primitives::sphere(0.03, 5), {}, "fine sphere");
    QCOMPARE(sphere.report.triangles, 20480);
    QVERIFY(sphere.report.selfIntersectionsSampled > 0);
    QCOMPARE(sphere.report.selfIntersections, 0);
}

void TestMesh::scaleAndWarnings() {
    PrepareOptions big;
    big.scale = 1000;
    const PreparedMesh p = prepareMesh(primitives::sphere(0.03, 2), big, "huge");
    QVERIFY(hasWarning(p.report, "mesh.scale"));
    QVERIFY(hasWarning(p.report, "huge: bounding box diagonal"));
    QVERIFY(near(p.report.bboxDiagonal, 60 * std::sqrt(3.0), 0.02));
    const PreparedMesh ref = prepareMesh(primitives::sphere(0.03, 2), {}, "ref");
    QVERIFY(near(p.report.volume, ref.report.volume * 1e9, 1e-9));
    QVERIFY(near(p.mass.mass, ref.mass.mass * 1e9, 1e-9));

    PrepareOptions tiny;
    tiny.scale = 0.01;
    const PreparedMesh q = prepareMesh(primitives::sphere(0.03, 2), tiny, "tiny");
    QVERIFY(hasWarning(q.report, "mesh.scale"));
    QVERIFY(hasWarning(q.report, " mm"));
    QVERIFY(ref.report.warnings.empty());

    PrepareOptions bad;
    bad.scale = -1;
    QVERIFY_THROWS_EXCEPTION(MeshError, prepareMesh(primitives::sphere(0.03, 1), bad, "neg"));
    bad.scale = 1;
    bad.density = 0;
    QVERIFY_THROWS_EXCEPTION(MeshError, prepareMesh(primitives::sphere(0.03, 1), bad, "rho"));
}

void TestMesh::badInputThrows() {
    auto message = [](const TriMesh& m) {
        try {
            prepareMesh(m, {}, "obj7");
        } catch (const MeshError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    TriMesh nan = primitives::box(0.05, 0.05, 0.05);
    nan.vertices[3].y() = std::nan("");
    std::string msg = message(nan);
    QVERIFY2(msg.rfind("obj7: 1 of 8 vertices have NaN", 0) == 0, msg.c_str());
    TriMesh inf = primitives::box(0.05, 0.05, 0.05);
    inf.vertices[0].x() = std::numeric_limits<double>::infinity();
    QVERIFY(message(inf).find("infinite") != std::string::npos);

    TriMesh flat;
    flat.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
    flat.faces = {{0, 1, 2}, {0, 0, 1}};
    msg = message(flat);
    QVERIFY2(msg == "obj7: no usable triangles after cleaning", msg.c_str());

    TriMesh range = primitives::box(0.05, 0.05, 0.05);
    range.faces[2][1] = 99;
    QVERIFY(message(range).find("references vertex 99") != std::string::npos);
    QVERIFY(message(TriMesh()).rfind("obj7:", 0) == 0);
}

void TestMesh::moebiusStripIsReported() {
    // A non-orientable strip: analysed and reported, orientation left alone, nothing crashes.
    const int n = 24;
    const double R = 0.05, w = 0.01;
    auto point = [&](double u, double s) {
        return Vec3((R + s * std::cos(u / 2)) * std::cos(u),
                    (R + s * std::cos(u / 2)) * std::sin(u), s * std::sin(u / 2));
    };
    TriMesh m;
    for (int i = 0; i < n; ++i) {
        const double u = 2 * kPi * i / n;
        m.vertices.push_back(point(u, -w)); // a_i = 2i
        m.vertices.push_back(point(u, w));  // b_i = 2i + 1
    }
    for (int i = 0; i + 1 < n; ++i) {
        m.faces.push_back({2 * i, 2 * i + 2, 2 * i + 3});
        m.faces.push_back({2 * i, 2 * i + 3, 2 * i + 1});
    }
    // The half twist: at u = 2 pi the edge a meets b_0 and b meets a_0.
    m.faces.push_back({2 * (n - 1), 1, 0});
    m.faces.push_back({2 * (n - 1), 0, 2 * (n - 1) + 1});
    const PreparedMesh p = prepareMesh(m, {}, "moebius");
    QCOMPARE(p.report.components, 1);
    QCOMPARE(p.report.boundaryEdges, 2 * n);
    QVERIFY(!p.report.closed);
    QCOMPARE(p.report.selfIntersections, 0);
    QVERIFY(!p.report.reoriented);
    QVERIFY(hasWarning(p.report, "not orientable"));
    QVERIFY(p.mass.com.allFinite() && p.mass.mass > 0);
    for (std::size_t i = 0; i < p.mesh.vertices.size(); ++i) {
        QVERIFY(std::isfinite(p.vertexMeanCurvature[i]));
        QVERIFY(std::abs(p.vertexNormals[i].norm() - 1) < 1e-12);
    }
}

void TestMesh::deterministic() {
    TriMesh m = soup(primitives::torus(0.04, 0.01, 32, 16));
    const PreparedMesh a = prepareMesh(m, {}, "d");
    const PreparedMesh b = prepareMesh(m, {}, "d");
    QVERIFY(a.mesh.vertices == b.mesh.vertices);
    QVERIFY(a.mesh.faces == b.mesh.faces);
    QVERIFY(a.vertexMeanCurvature == b.vertexMeanCurvature);
    QVERIFY(a.vertexGaussianCurvature == b.vertexGaussianCurvature);
    QVERIFY(a.mass.inertia == b.mass.inertia);
    QVERIFY(a.report.closed);
}

void TestMesh::realFilesLoad_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<int>("triangles"); // after cleaning; -1 = just > 0
    QTest::addColumn<double>("volume"); // closed unit cubes; -1 = not checked
    QTest::addColumn<bool>("closed");
    QTest::newRow("obj") << "OBJ/box.obj" << 12 << 1.0 << true;
    QTest::newRow("stl-binary") << "STL/Spider_binary.stl" << 1312 << -1.0 << false;
    QTest::newRow("stl-ascii") << "STL/Spider_ascii.stl" << 1312 << -1.0 << false;
    QTest::newRow("ply") << "PLY/cube.ply" << 12 << 1.0 << true;
    QTest::newRow("ply-binary") << "PLY/cube_binary.ply" << 12 << 1.0 << true;
    QTest::newRow("off") << "OFF/Cube.off" << 12 << 1.0 << true;
    QTest::newRow("glb") << "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb" << 12 << 1.0 << true;
    QTest::newRow("gltf") << "glTF2/BoxTextured-glTF/BoxTextured.gltf" << 12 << 1.0 << true;
    QTest::newRow("dae") << "Collada/duck.dae" << 4212 << -1.0 << true;
    QTest::newRow("fbx") << "FBX/phong_cube.fbx" << 12 << 1.0 << true;
    QTest::newRow("3ds") << "3DS/fels.3ds" << 768 << -1.0 << true;
    QTest::newRow("ply-wuson") << "PLY/Wuson.ply" << 3732 << -1.0 << false;
}

void TestMesh::realFilesLoad() {
    QFETCH(QString, file);
    QFETCH(int, triangles);
    QFETCH(double, volume);
    QFETCH(bool, closed);
    const std::string path = kModels + "/" + file.toStdString();
    const TriMesh raw = loadMesh(path);
    QVERIFY(!raw.faces.empty());
    for (const Vec3& v : raw.vertices) {
        QVERIFY(v.allFinite());
    }
    const PreparedMesh p = prepareMesh(raw, {}, file.toStdString());
    QVERIFY(p.report.triangles > 0);
    if (triangles > 0) {
        QCOMPARE(p.report.triangles, triangles);
    }
    QCOMPARE(p.report.closed, closed);
    if (volume > 0) {
        QVERIFY2(near(p.report.volume, volume, 1e-6), qPrintable(QString::number(p.report.volume)));
        QCOMPARE(p.report.selfIntersections, 0);
        QCOMPARE(inwardFaces(p), 0);
    }
    QCOMPARE(QString::fromStdString(p.mass.comMethod), QString(closed ? "volume" : "surface"));
    // The centre of mass lies within the bounding box and the mass is positive.
    const Vec3 slack = Vec3::Constant(1e-9 * p.report.bboxDiagonal);
    QVERIFY((p.mass.com.array() >= (p.report.bboxMin - slack).array()).all());
    QVERIFY((p.mass.com.array() <= (p.report.bboxMax + slack).array()).all());
    QVERIFY(p.mass.mass > 0);
    QVERIFY(p.mass.characteristicLength > 0);
    QCOMPARE(p.vertexNormals.size(), p.mesh.vertices.size());
    QCOMPARE(p.vertexMeanCurvature.size(), p.mesh.vertices.size());
}

void TestMesh::nodeTransformsAreApplied() {
    // glTF with one triangle used by two nodes: a translated+scaled child of a translated parent,
    // and a mirrored node (negative determinant: winding must be flipped back).
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const float tri[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const QByteArray bin(reinterpret_cast<const char*>(tri), sizeof tri);
    const QByteArray json =
        QByteArray(R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,2]}],
"nodes":[{"translation":[10,0,0],"scale":[0.5,0.5,0.5],"children":[1]},
{"translation":[0,0,2],"mesh":0},{"scale":[-1,1,1],"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
"bufferViews":[{"buffer":0,"byteLength":36}],
"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,)") +
        bin.toBase64() + "\"}]}";
    const QString path = dir.filePath("nodes.gltf");
    QVERIFY(writeFile(path, json));
    TriMesh m = loadMesh(path.toStdString());
    QCOMPARE(int(m.faces.size()), 2);
    m.updateDerived();
    bool sawChild = false, sawMirror = false;
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
        Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
        for (int i : m.faces[f]) {
            lo = lo.cwiseMin(m.vertices[i]);
            hi = hi.cwiseMax(m.vertices[i]);
        }
        QVERIFY(m.faceNormals[f].z() > 0.999); // both still face +z
        if ((lo - Vec3(10, 0, 1)).norm() < 1e-6 && (hi - Vec3(10.5, 0.5, 1)).norm() < 1e-6) {
            sawChild = true;
        }
        if ((lo - Vec3(-1, 0, 0)).norm() < 1e-6 && (hi - Vec3(0, 1, 0)).norm() < 1e-6) {
            sawMirror = true;
        }
    }
    QVERIFY(sawChild);
    QVERIFY(sawMirror);
}

void TestMesh::polygonsAreTriangulated() {
    // An OBJ cube written with quads, plus a line and a point that must be ignored.
    QTemporaryDir dir;
    const QByteArray obj =
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
        "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"
        "l 1 7\np 3\n";
    const QString path = dir.filePath("quads.obj");
    QVERIFY(writeFile(path, obj));
    const PreparedMesh p = prepareMesh(loadMesh(path.toStdString()), {}, "quads");
    QCOMPARE(p.report.triangles, 12);
    QVERIFY(p.report.closed);
    QVERIFY(near(p.report.volume, 1.0, 1e-12));
    QVERIFY((p.mass.com - Vec3(0.5, 0.5, 0.5)).norm() < 1e-12);
}

void TestMesh::brokenFilesThrow_data() {
    QTest::addColumn<QString>("file"); // relative to the assimp models, or special
    QTest::addColumn<QString>("expect");
    QTest::newRow("off-invalid") << "OFF/invalid.off"
                                 << "no valid triangles";
    QTest::newRow("off-oom") << "invalid/OutOfMemory.off"
                             << "header declares 353535235358 vertices";
    QTest::newRow("obj-empty") << "invalid/empty.obj"
                               << "empty";
    QTest::newRow("obj-malformed") << "invalid/malformed.obj"
                                   << "assimp";
    QTest::newRow("obj-points") << "OBJ/testpoints.obj"
                                << "no triangles";
    QTest::newRow("obj-lines") << "OBJ/testline.obj"
                               << "no triangles";
    QTest::newRow("ply-points") << "PLY/points.ply"
                                << "no triangles";
    QTest::newRow("glb-infinite") << "glTF2/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb"
                                  << "NaN or infinite";
    QTest::newRow("gltf-missing-bin") << "glTF2/MissingBin/BoxTextured.gltf"
                                      << "BoxTextured0.bin";
    QTest::newRow("gltf-recursive") << "glTF2/RecursiveNodes/RecursiveNodes.gltf"
                                    << "recursive";
    QTest::newRow("gltf-no-nodes") << "glTF2/TestNoRootNode/SceneWithoutNodes.gltf"
                                   << "no meshes";
    QTest::newRow("dae-no-mesh") << "Collada/lights.dae"
                                 << "no meshes";
    QTest::newRow("fbx-corrupt") << "FBX/transparentTest.fbx"
                                 << "assimp";
    QTest::newRow("unknown-format") << "invalid/readme.txt"
                                    << "assimp";
    QTest::newRow("missing") << "@missing"
                             << "not found";
    QTest::newRow("created-empty") << "@empty"
                                   << "empty";
    QTest::newRow("garbage-stl") << "@garbage"
                                 << "assimp";
    QTest::newRow("off-truncated") << "@off-truncated"
                                   << "ends after 0 of its 1 faces";
    QTest::newRow("ply-bad-index") << "@ply-index"
                                   << "references vertex 9";
    QTest::newRow("directory") << "@dir"
                               << "directory";
}

void TestMesh::brokenFilesThrow() {
    QFETCH(QString, file);
    QFETCH(QString, expect);
    QTemporaryDir dir;
    QString path = QString::fromStdString(kModels) + "/" + file;
    if (file == "@missing") {
        path = dir.filePath("does_not_exist.obj");
    } else if (file == "@empty") {
        path = dir.filePath("zero_bytes.stl");
        QVERIFY(writeFile(path, QByteArray()));
    } else if (file == "@garbage") {
        path = dir.filePath("garbage.stl");
        QVERIFY(writeFile(path, QByteArray("\x01\x02not a mesh at all\xff\xfe", 21)));
    } else if (file == "@off-truncated") {
        path = dir.filePath("truncated.off");
        QVERIFY(writeFile(path, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n"));
    } else if (file == "@ply-index") {
        path = dir.filePath("bad_index.ply");
        QVERIFY(writeFile(path, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                "property float y\nproperty float z\nelement face 1\n"
                                "property list uchar int vertex_indices\nend_header\n"
                                "0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n"));
    } else if (file == "@dir") {
        path = dir.path();
    }
    const std::string name = QFileInfo(path).fileName().toStdString();
    try {
        loadMesh(path.toStdString());
        QFAIL("no MeshError");
    } catch (const MeshError& e) {
        const std::string msg = e.what();
        QVERIFY2(msg.rfind(path.toStdString() + ": ", 0) == 0, msg.c_str());
        QVERIFY2(msg.find(name) != std::string::npos, msg.c_str());
        QVERIFY2(msg.find(expect.toStdString()) != std::string::npos, msg.c_str());
    }
}

void TestMesh::prepareTiming() {
    // ~20k triangles at object scale (0.1 m): the whole object budget is 0.3 s.
    const TriMesh sphere = primitives::sphere(0.05, 5);
    QElapsedTimer t;
    t.start();
    const PreparedMesh p = prepareMesh(sphere, {}, "sphere20k");
    const qint64 sphereMs = t.elapsed();
    QCOMPARE(p.report.triangles, 20480);
    QCOMPARE(p.report.selfIntersections, 0);

    // A real 3.7k-triangle scan-like model with many parts and self-intersections.
    t.restart();
    const TriMesh wuson = loadMesh(kModels + "/OFF/Wuson.off");
    const qint64 loadMs = t.elapsed();
    PrepareOptions o;
    o.scale = 0.1 / wuson.bboxDiagonal();
    t.restart();
    const PreparedMesh w = prepareMesh(wuson, o, "wuson");
    const qint64 wusonMs = t.elapsed();
    QVERIFY(w.report.selfIntersections > 0);
    QVERIFY(near(w.report.bboxDiagonal, 0.1, 1e-6));
    QVERIFY(!hasWarning(w.report, "mesh.scale"));
    qInfo("prepareMesh: sphere 20480 tris %lld ms; Wuson.off load %lld ms, prepare %lld ms",
          sphereMs, loadMs, wusonMs);
    QVERIFY2(sphereMs < 1000, "prepareMesh far slower than the 0.1 s target");
}

QTEST_APPLESS_MAIN(TestMesh)
#include "test_mesh.moc"
