// Exact box/triangle overlap (core/geometry/BoxQuery.h): a unit cube against boxes with answers
// derived by hand (inside, crossing, touching within 1e-9, an edge-edge case only a cross-product
// axis separates, containing), random triangles and boxes against an independent reference
// (Sutherland-Hodgman clipping of the triangle by the box's six planes) with and without the
// tree, degenerate triangles, empty meshes and bad input.
#include "core/common/Error.h"
#include "core/common/Rng.h"
#include "core/geometry/BoxQuery.h"
#include "core/mesh/Primitives.h"

#include <QtTest>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

using namespace gf;

namespace {

OrientedBox makeBox(const Vec3& centre, const Mat3& axes, const Vec3& half) {
    OrientedBox b;
    b.frame = Isometry::Identity();
    b.frame.linear() = axes;
    b.frame.translation() = centre;
    b.half = half;
    return b;
}

Mat3 rotation(const Vec3& axis, double angle) {
    return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

double uniform(Rng& rng, double lo, double hi) {
    return rng.uniform(lo, hi);
}

Vec3 randomPoint(Rng& rng, double r) {
    return Vec3(uniform(rng, -r, r), uniform(rng, -r, r), uniform(rng, -r, r));
}

Mat3 randomRotation(Rng& rng) {
    Eigen::Quaterniond q(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1),
                         uniform(rng, -1, 1));
    if (q.norm() < 1e-3)
        q = Eigen::Quaterniond::Identity();
    return q.normalized().toRotationMatrix();
}

/// The cube [-0.5, 0.5]^3 as 12 triangles. Vertex i is (bit 2, bit 1, bit 0) of i mapped to
/// (x, y, z) = -0.5 or +0.5. The +x face is split along its diagonal y = z: triangles (4, 6, 7)
/// (the half y >= z) and (4, 7, 5) (y <= z).
TriMesh unitCube() {
    TriMesh m;
    for (int i = 0; i < 8; ++i)
        m.vertices.push_back(
            Vec3((i & 4) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 1) ? 0.5 : -0.5));
    m.faces = {{4, 6, 7}, {4, 7, 5}, {0, 1, 3}, {0, 3, 2}, {2, 3, 7}, {2, 7, 6},
               {0, 4, 5}, {0, 5, 1}, {1, 5, 7}, {1, 7, 3}, {0, 2, 6}, {0, 6, 4}};
    return m;
}

/// Reference: clip the triangle polygon by the six planes of the box (Sutherland-Hodgman, in
/// the box's frame, points on a plane kept); the closed sets meet iff something is left.
/// Degenerate triangles are polygons on a line or at a point and clip the same way.
bool clipReference(const Vec3& a, const Vec3& b, const Vec3& c, const OrientedBox& box) {
    const Mat3 rt = box.frame.linear().transpose();
    const Vec3 o = box.frame.translation();
    std::vector<Vec3> poly = {rt * (a - o), rt * (b - o), rt * (c - o)};
    for (int axis = 0; axis < 3; ++axis)
        for (double sign : {1.0, -1.0}) {
            // Keep sign * x[axis] <= half[axis].
            auto dist = [&](const Vec3& p) { return sign * p[axis] - box.half[axis]; };
            std::vector<Vec3> out;
            for (std::size_t i = 0; i < poly.size(); ++i) {
                const Vec3& p = poly[i];
                const Vec3& q = poly[(i + 1) % poly.size()];
                const double dp = dist(p), dq = dist(q);
                if (dp <= 0)
                    out.push_back(p);
                if ((dp < 0 && dq > 0) || (dp > 0 && dq < 0))
                    out.push_back(p + (q - p) * (dp / (dp - dq)));
            }
            poly = out;
            if (poly.empty())
                return false;
        }
    return true;
}

/// True when one of the four face axes (the box's three, the triangle's normal) separates:
/// what a test without the nine edge cross products would find.
bool separatedByFaceAxes(const Vec3& a, const Vec3& b, const Vec3& c, const OrientedBox& box) {
    const Mat3 R = box.frame.linear();
    const Vec3 o = box.frame.translation();
    std::vector<Vec3> axes = {R.col(0), R.col(1), R.col(2), (b - a).cross(c - a)};
    for (const Vec3& ax : axes) {
        const double pa = ax.dot(a - o), pb = ax.dot(b - o), pc = ax.dot(c - o);
        const double r = box.half.x() * std::abs(ax.dot(R.col(0))) +
                         box.half.y() * std::abs(ax.dot(R.col(1))) +
                         box.half.z() * std::abs(ax.dot(R.col(2)));
        if (std::min({pa, pb, pc}) > r || std::max({pa, pb, pc}) < -r)
            return true;
    }
    return false;
}

int bruteForceCount(const TriMesh& m, const OrientedBox& box, std::set<int>* faces = nullptr) {
    int n = 0;
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
        const Face& fc = m.faces[f];
        if (triangleOverlapsBox(m.vertices[std::size_t(fc[0])], m.vertices[std::size_t(fc[1])],
                                m.vertices[std::size_t(fc[2])], box)) {
            ++n;
            if (faces)
                faces->insert(int(f));
        }
    }
    return n;
}

int referenceCount(const TriMesh& m, const OrientedBox& box) {
    int n = 0;
    for (const Face& fc : m.faces)
        n += clipReference(m.vertices[std::size_t(fc[0])], m.vertices[std::size_t(fc[1])],
                           m.vertices[std::size_t(fc[2])], box);
    return n;
}

/// A random box near the origin: half extents from `minHalf` to `maxHalf`, random orientation.
OrientedBox randomBox(Rng& rng, double spread, double minHalf, double maxHalf) {
    return makeBox(randomPoint(rng, spread), randomRotation(rng),
                   Vec3(uniform(rng, minHalf, maxHalf), uniform(rng, minHalf, maxHalf),
                        uniform(rng, minHalf, maxHalf)));
}

} // namespace

class TestBoxQuery : public QObject {
    Q_OBJECT
private slots:
    void boxInsideClosedMeshTouchesNoTriangle() {
        // The query is about the surface: a box strictly inside the cube meets none of its faces.
        const TriangleBoxIndex index(unitCube());
        QVERIFY(!index.overlaps(makeBox(Vec3::Zero(), Mat3::Identity(), Vec3(0.3, 0.3, 0.3))));
        QVERIFY(!index.overlaps(
            makeBox(Vec3(0.1, -0.05, 0.02), rotation(Vec3(1, 2, 3), 0.7), Vec3(0.2, 0.1, 0.25))));
        QCOMPARE(index.countOverlapping(
                     makeBox(Vec3::Zero(), Mat3::Identity(), Vec3(0.4999, 0.4999, 0.4999))),
                 0);
        // A point (zero box) inside, on a face, outside.
        QVERIFY(!index.overlaps(makeBox(Vec3(0.2, 0.1, 0), Mat3::Identity(), Vec3::Zero())));
        QVERIFY(index.overlaps(makeBox(Vec3(0.5, 0.1, 0), Mat3::Identity(), Vec3::Zero())));
        QVERIFY(!index.overlaps(makeBox(Vec3(0.6, 0.1, 0), Mat3::Identity(), Vec3::Zero())));
    }

    void boxCrossingAFace() {
        const TriMesh cube = unitCube();
        const TriangleBoxIndex index(cube);
        // Across the +x face, in the half y > z: only triangle 0 (4, 6, 7).
        std::set<int> hit;
        const OrientedBox b1 =
            makeBox(Vec3(0.5, 0.25, -0.25), Mat3::Identity(), Vec3::Constant(0.05));
        QVERIFY(index.overlaps(b1));
        index.forEachOverlapping(b1, [&](int f) { hit.insert(f); });
        QCOMPARE(hit, std::set<int>({0}));
        // At the face's centre the box straddles the diagonal: both triangles of the face.
        hit.clear();
        const OrientedBox b2 =
            makeBox(Vec3(0.5, 0, 0), rotation(Vec3(1, 0, 0), 0.3), Vec3(0.05, 0.02, 0.01));
        index.forEachOverlapping(b2, [&](int f) { hit.insert(f); });
        QCOMPARE(hit, std::set<int>({0, 1}));
        // A long thin box through the cube along x crosses the +x and -x faces (two triangles
        // each at the centre), nothing else.
        const OrientedBox b3 = makeBox(Vec3(0, 0, 0), Mat3::Identity(), Vec3(3, 0.01, 0.01));
        QCOMPARE(index.countOverlapping(b3), 4);
    }

    void touchingWithinTolerance() {
        const TriangleBoxIndex index(unitCube());
        const Vec3 half(0.1, 0.2, 0.3);
        for (double angle : {0.0, 0.3, 1.2}) {
            // The box's face parallel to the cube's +x face (a rotation about x keeps it so).
            const Mat3 R = rotation(Vec3::UnitX(), angle);
            QVERIFY(!index.overlaps(makeBox(Vec3(0.6 + 1e-9, 0.05, 0), R, half)));
            QVERIFY(index.overlaps(makeBox(Vec3(0.6 - 1e-9, 0.05, 0), R, half)));
        }
        // The same with the box's long axis across the face (axes permuted).
        const Mat3 P = rotation(Vec3::UnitY(), kPi / 2); // box z along world x
        QVERIFY(!index.overlaps(makeBox(Vec3(0.8 + 1e-9, 0, 0.1), P, half)));
        QVERIFY(index.overlaps(makeBox(Vec3(0.8 - 1e-9, 0, 0.1), P, half)));
        // A rotated box approaching the +x face with one corner: its lowest x lies at
        // centre.x - sum_j half_j |R_xj|.
        Rng rng(11);
        for (int k = 0; k < 50; ++k) {
            const Mat3 R = randomRotation(rng);
            const double reach = half.dot(R.row(0).cwiseAbs().transpose());
            const Vec3 lateral(0, uniform(rng, -0.1, 0.1), uniform(rng, -0.1, 0.1));
            QVERIFY(!index.overlaps(makeBox(Vec3(0.5 + reach + 1e-9, 0, 0) + lateral, R, half)));
            QVERIFY(index.overlaps(makeBox(Vec3(0.5 + reach - 1e-9, 0, 0) + lateral, R, half)));
        }
    }

    void edgeEdgeOnlyCrossProductSeparates() {
        // The cube's edge along z at x = y = 0.5 and a box with an edge along
        // u1 = (1, -1, sqrt 2) / 2, which is perpendicular to n = (1, 1, 0) / sqrt 2. The box's
        // other axes are n and m = u1 x n turned 45 degrees about u1: u2 = (n + m) / sqrt 2,
        // u3 = (m - n) / sqrt 2, so no face axis of either is n. With the centre at
        // (0.5, 0.5, 0) + s n and half extents (0.4, h, h), the box's lowest point along n is
        // its edge c - sqrt(2) h n + t u1 (n.u2 = -n.u3 = 1/sqrt 2), at n.x = sqrt(2)/2 + s -
        // sqrt(2) h, and the cube's highest is its edge at sqrt(2)/2. So they overlap iff
        // s <= sqrt(2) h, and then the box's edge enters the cube at (0.5, 0.5, 0) - depth n.
        const double r2 = std::sqrt(2.0);
        const Vec3 u1 = Vec3(1, -1, r2) / 2;
        const Vec3 n = Vec3(1, 1, 0) / r2;
        const Vec3 m = u1.cross(n);
        Mat3 axes;
        axes.col(0) = u1;
        axes.col(1) = (n + m) / r2;
        axes.col(2) = (m - n) / r2;
        QVERIFY((axes.transpose() * axes - Mat3::Identity()).norm() < 1e-15);
        QVERIFY(std::abs(axes.determinant() - 1) < 1e-15);
        const double h = 0.1;
        const Vec3 half(0.4, h, h);
        const TriMesh cube = unitCube();
        const TriangleBoxIndex index(cube);
        for (double gap : {1e-9, 1e-6, 1e-3}) {
            const OrientedBox out = makeBox(Vec3(0.5, 0.5, 0) + (r2 * h + gap) * n, axes, half);
            const OrientedBox in = makeBox(Vec3(0.5, 0.5, 0) + (r2 * h - gap) * n, axes, half);
            QVERIFY2(!index.overlaps(out), qPrintable(QString("gap %1").arg(gap)));
            QVERIFY2(index.overlaps(in), qPrintable(QString("gap %1").arg(gap)));
            QCOMPARE(referenceCount(cube, out), 0);
            QVERIFY(referenceCount(cube, in) > 0);
            // The case is a real edge-edge one: for some triangle no face axis separates, so
            // only a cross product of edges does.
            int faceAxesMiss = 0;
            for (const Face& f : cube.faces)
                faceAxesMiss += !separatedByFaceAxes(cube.vertices[std::size_t(f[0])],
                                                     cube.vertices[std::size_t(f[1])],
                                                     cube.vertices[std::size_t(f[2])], out);
            QVERIFY(faceAxesMiss > 0);
        }
    }

    void boxContainingTheMesh() {
        const TriangleBoxIndex index(unitCube());
        Rng rng(3);
        for (int k = 0; k < 20; ++k) {
            const OrientedBox b =
                makeBox(randomPoint(rng, 0.01), randomRotation(rng), Vec3(0.9, 0.9, 0.9));
            QVERIFY(index.overlaps(b));
            QCOMPARE(index.countOverlapping(b), 12);
        }
        // A box that exactly equals the cube: every triangle lies on its boundary.
        QCOMPARE(
            index.countOverlapping(makeBox(Vec3::Zero(), Mat3::Identity(), Vec3::Constant(0.5))),
            12);
    }

    void randomTrianglesAgainstClipping() {
        // Single triangles of all sizes against boxes of all shapes: the SAT answer equals the
        // clipping reference, and both answers occur often.
        Rng rng(20261215);
        int yes = 0, no = 0;
        for (int k = 0; k < 20000; ++k) {
            const double size = std::pow(10.0, uniform(rng, -2, 0.3));
            const Vec3 base = randomPoint(rng, 0.5);
            const Vec3 a = base + randomPoint(rng, size), b = base + randomPoint(rng, size),
                       c = base + randomPoint(rng, size);
            const OrientedBox box = randomBox(rng, 0.4, 0.01, 0.6);
            const bool sat = triangleOverlapsBox(a, b, c, box);
            const bool ref = clipReference(a, b, c, box);
            if (sat != ref)
                QFAIL(qPrintable(QString("triangle %1 disagrees: SAT %2, clipping %3")
                                     .arg(k)
                                     .arg(sat)
                                     .arg(ref)));
            (sat ? yes : no)++;
        }
        qInfo("%d overlap, %d do not", yes, no);
        QVERIFY(yes > 3000);
        QVERIFY(no > 3000);
    }

    void nearTouchingAgainstClipping() {
        // A point of the triangle (vertex, edge point or inner point) placed 1e-7 inside or
        // outside a box face, or on a box edge or corner: the near-touching cases the callers'
        // clearance depends on.
        Rng rng(77);
        int yes = 0, no = 0;
        for (int k = 0; k < 20000; ++k) {
            const OrientedBox box = randomBox(rng, 0.3, 0.02, 0.3);
            const Mat3 R = box.frame.linear();
            // A point on the box's surface: on a face, an edge or at a corner.
            Vec3 local(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
            const int pinned = 1 + int(rng.uniform() * 3);
            for (int i = 0; i < pinned; ++i)
                local[(k + i) % 3] = rng.uniform() < 0.5 ? -1 : 1;
            const Vec3 onSurface = box.frame.translation() + R * local.cwiseProduct(box.half);
            const Vec3 outward =
                R * local
                        .cwiseProduct(Vec3((std::abs(local.x()) == 1), (std::abs(local.y()) == 1),
                                           (std::abs(local.z()) == 1)))
                        .normalized();
            const double offset = (rng.uniform() < 0.5 ? -1 : 1) * 1e-7;
            const Vec3 anchor = onSurface + offset * outward;
            // A triangle through the anchor, reaching outward from the box mostly.
            const double size = std::pow(10.0, uniform(rng, -2, 0));
            const Vec3 a = anchor + size * (outward + randomPoint(rng, 0.8));
            const Vec3 b = anchor + size * (outward + randomPoint(rng, 0.8));
            const double wa = rng.uniform(), wb = rng.uniform() * (1 - wa);
            const int which = int(rng.uniform() * 3);
            // anchor = wa a + wb b + (1 - wa - wb) c for an inner point, or a vertex / edge point.
            Vec3 c;
            if (which == 0)
                c = anchor;
            else if (which == 1)
                c = (anchor - wa * a) / (1 - wa);
            else
                c = (anchor - wa * a - wb * b) / (1 - wa - wb);
            if (!c.allFinite())
                continue;
            const bool sat = triangleOverlapsBox(a, b, c, box);
            const bool ref = clipReference(a, b, c, box);
            if (sat != ref)
                QFAIL(qPrintable(
                    QString("case %1 disagrees: SAT %2, clipping %3").arg(k).arg(sat).arg(ref)));
            (sat ? yes : no)++;
        }
        QVERIFY(yes > 2000);
        QVERIFY(no > 2000);
    }

    void treeEqualsBruteForce() {
        // A soup of random triangles (some huge, some tiny, some degenerate) and a sphere: the
        // tree's answers equal the loop over every triangle and the clipping reference.
        Rng rng(5);
        TriMesh soup;
        for (int k = 0; k < 3000; ++k) {
            // Mostly small triangles, every 100th one large.
            const double size = std::pow(10.0, uniform(rng, -3, k % 100 == 0 ? 0 : -1.3));
            const Vec3 base = randomPoint(rng, 1.0);
            const int v = int(soup.vertices.size());
            soup.vertices.push_back(base + randomPoint(rng, size));
            soup.vertices.push_back(base + randomPoint(rng, size));
            if (k % 50 == 0) // collinear
                soup.vertices.push_back(soup.vertices[std::size_t(v)] * 0.3 +
                                        soup.vertices[std::size_t(v + 1)] * 0.7);
            else
                soup.vertices.push_back(base + randomPoint(rng, size));
            if (k % 97 == 0)
                soup.faces.push_back({v, v, v}); // a point
            else
                soup.faces.push_back({v, v + 1, v + 2});
        }
        const TriMesh sphere = primitives::sphere(0.5, 4);
        for (const TriMesh* mesh : std::vector<const TriMesh*>{&soup, &sphere}) {
            const TriangleBoxIndex index(*mesh);
            QCOMPARE(index.triangleCount(), int(mesh->faces.size()));
            int hits = 0;
            for (int k = 0; k < 1500; ++k) {
                // Small boxes, finger-like boxes and long boxes (3 units along one axis).
                OrientedBox box = randomBox(rng, 0.8, 0.005, 0.2);
                if (k % 3 == 1)
                    box.half = Vec3(0.1, 0.05, 0.2);
                if (k % 3 == 2)
                    box.half = Vec3(0.02, 1.5, 0.03);
                std::set<int> expected;
                const int brute = bruteForceCount(*mesh, box, &expected);
                if (k < 300)
                    QCOMPARE(referenceCount(*mesh, box), brute);
                std::set<int> got;
                index.forEachOverlapping(box, [&](int f) { QVERIFY(got.insert(f).second); });
                QCOMPARE(got, expected);
                QCOMPARE(index.countOverlapping(box), brute);
                QCOMPARE(index.overlaps(box), brute > 0);
                hits += brute > 0;
            }
            qInfo("%d of 1500 boxes hit", hits);
            QVERIFY(hits > 300);
            QVERIFY(hits < 1400);
        }
    }

    void rigidMotionInvariance() {
        // Moving mesh and box by the same isometry changes nothing.
        const TriMesh torus = primitives::torus(0.3, 0.1, 48, 24);
        const TriangleBoxIndex index(torus);
        Rng rng(9);
        Isometry T = Isometry::Identity();
        T.linear() = randomRotation(rng);
        T.translation() = Vec3(3.0, -2.0, 1.5);
        TriMesh moved = torus;
        for (Vec3& v : moved.vertices)
            v = T * v;
        const TriangleBoxIndex movedIndex(moved);
        int hits = 0;
        for (int k = 0; k < 1000; ++k) {
            OrientedBox box = randomBox(rng, 0.45, 0.005, 0.1);
            OrientedBox movedBox = box;
            movedBox.frame = T * box.frame;
            const int n = index.countOverlapping(box);
            QCOMPARE(movedIndex.countOverlapping(movedBox), n);
            hits += n > 0;
        }
        QVERIFY(hits > 100);
    }

    void degenerateTriangles() {
        const OrientedBox unit = makeBox(Vec3::Zero(), Mat3::Identity(), Vec3::Constant(0.5));
        // A segment along (-1, 1, 0) passing the box's edge x = y = 0.5: separated only by the
        // axis Z x (segment) = (1, 1, 0), at x + y = 1 + eps.
        for (double eps : {1e-9, -1e-9, 1e-4, -1e-4}) {
            const Vec3 a(1.5 + eps, -0.5, 0), b(-0.5, 1.5 + eps, 0);
            const bool expected = eps < 0;
            QCOMPARE(triangleOverlapsBox(a, b, a, unit), expected);             // repeated vertex
            QCOMPARE(triangleOverlapsBox(a, 0.5 * (a + b), b, unit), expected); // collinear
            QCOMPARE(clipReference(a, 0.5 * (a + b), b, unit), expected);
        }
        // Points.
        QVERIFY(triangleOverlapsBox(Vec3(0.5, 0.5, 0.5), Vec3(0.5, 0.5, 0.5), Vec3(0.5, 0.5, 0.5),
                                    unit));
        QVERIFY(!triangleOverlapsBox(Vec3(0.5, 0.5, 0.5 + 1e-9), Vec3(0.5, 0.5, 0.5 + 1e-9),
                                     Vec3(0.5, 0.5, 0.5 + 1e-9), unit));
        // A segment parallel to a box axis just outside a box edge.
        QVERIFY(!triangleOverlapsBox(Vec3(0.5 + 1e-9, 0.5, -3), Vec3(0.5 + 1e-9, 0.5, 3),
                                     Vec3(0.5 + 1e-9, 0.5, 0), unit));
        QVERIFY(
            triangleOverlapsBox(Vec3(0.5, 0.5, -3), Vec3(0.5, 0.5, 3), Vec3(0.5, 0.5, 0), unit));
        // Random degenerate triangles against the clipping reference.
        Rng rng(31);
        int yes = 0, no = 0;
        for (int k = 0; k < 10000; ++k) {
            const OrientedBox box = randomBox(rng, 0.5, 0.01, 0.5);
            const Vec3 a = randomPoint(rng, 1.0), b = randomPoint(rng, 1.0);
            const double t = uniform(rng, -1, 2);
            // (a, b, a), (a, b, a + t (b - a)), (a, a, b), and every tenth one a point (a, a, a).
            const Vec3 c = k % 3 == 0 ? a : k % 3 == 1 ? Vec3(a + t * (b - a)) : Vec3(b);
            const Vec3 bb = k % 10 == 0 ? a : k % 3 == 2 ? a : b;
            const Vec3 cc = k % 10 == 0 ? a : c;
            const bool sat = triangleOverlapsBox(a, bb, cc, box);
            QCOMPARE(sat, clipReference(a, bb, cc, box));
            (sat ? yes : no)++;
        }
        QVERIFY(yes > 1000);
        QVERIFY(no > 1000);
        // A mesh of degenerate faces only: answers from the tree, no NaN anywhere.
        TriMesh m;
        m.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(0, 0, 0)};
        m.faces = {{0, 1, 2}, {0, 0, 0}, {0, 3, 1}, {2, 2, 2}};
        const TriangleBoxIndex index(m);
        QCOMPARE(
            index.countOverlapping(makeBox(Vec3(1, 0, 0), Mat3::Identity(), Vec3::Constant(0.1))),
            2);
        QCOMPARE(
            index.countOverlapping(makeBox(Vec3(0, 0, 0), Mat3::Identity(), Vec3::Constant(0.1))),
            3);
        QVERIFY(!index.overlaps(makeBox(Vec3(1, 0.2, 0), Mat3::Identity(), Vec3::Constant(0.1))));
    }

    void emptyMeshAndEmptyBoxes() {
        const OrientedBox big = makeBox(Vec3::Zero(), Mat3::Identity(), Vec3::Constant(100));
        const TriangleBoxIndex none;
        QVERIFY(!none.overlaps(big));
        QCOMPARE(none.countOverlapping(big), 0);
        QCOMPARE(none.nodeCount(), 0);
        QCOMPARE(none.depth(), 0);
        const TriangleBoxIndex noFaces(std::vector<Vec3>{Vec3(0, 0, 0)}, {});
        QVERIFY(!noFaces.overlaps(big));
        QCOMPARE(noFaces.countOverlapping(big), 0);
        // A box shrunk by more than its size is empty: it overlaps nothing.
        const TriangleBoxIndex cube(unitCube());
        QVERIFY(!cube.overlaps(makeBox(Vec3(0.5, 0, 0), Mat3::Identity(), Vec3(-1e-3, 0.2, 0.2))));
        QVERIFY(!triangleOverlapsBox(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0),
                                     makeBox(Vec3::Zero(), Mat3::Identity(), Vec3(1, 1, -1))));
    }

    void badInput() {
        TriMesh m = unitCube();
        m.faces.push_back({1, 2, 8});
        try {
            TriangleBoxIndex index(m);
            QFAIL("an out-of-range vertex index was accepted");
        } catch (const Error& e) {
            const QString msg = e.what();
            QVERIFY2(msg.contains("face 12") && msg.contains("vertex 8") &&
                         msg.contains("8 vertices"),
                     e.what());
        }
        m.faces.back() = {1, -1, 2};
        QVERIFY_THROWS_EXCEPTION(Error, TriangleBoxIndex{m});
        m = unitCube();
        m.vertices[5].y() = std::nan("");
        try {
            TriangleBoxIndex index(m);
            QFAIL("a NaN vertex was accepted");
        } catch (const Error& e) {
            QVERIFY2(QString(e.what()).contains("vertex 5"), e.what());
        }
        const TriangleBoxIndex index(unitCube());
        OrientedBox b = makeBox(Vec3::Zero(), Mat3::Identity(), Vec3::Constant(1));
        b.half.z() = std::numeric_limits<double>::infinity();
        QVERIFY_THROWS_EXCEPTION(Error, index.overlaps(b));
        b.half.z() = 1;
        b.frame.translation().x() = std::nan("");
        QVERIFY_THROWS_EXCEPTION(Error, index.countOverlapping(b));
        QVERIFY_THROWS_EXCEPTION(
            Error, triangleOverlapsBox(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), b));
    }

    void treeShape() {
        // Balanced: a median split gives depth 1 + ceil(log2(leaves)); every face in one leaf.
        const TriMesh sphere = primitives::sphere(0.05, 5); // 20480 triangles
        const TriangleBoxIndex index(sphere);
        QCOMPARE(index.triangleCount(), 20480);
        const int leaves = (20480 + TriangleBoxIndex::kLeafSize - 1) / TriangleBoxIndex::kLeafSize;
        QVERIFY(index.depth() <= 2 + int(std::ceil(std::log2(double(leaves)))));
        QVERIFY(index.nodeCount() < 2 * 20480);
        std::vector<int> seen(sphere.faces.size(), 0);
        index.forEachOverlapping(makeBox(Vec3::Zero(), Mat3::Identity(), Vec3::Constant(1)),
                                 [&](int f) { ++seen[std::size_t(f)]; });
        QVERIFY(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }));
        // The closed sphere's inside touches nothing; a box reaching its surface does.
        Rng rng(1);
        QVERIFY(
            !index.overlaps(makeBox(Vec3::Zero(), randomRotation(rng), Vec3(0.02, 0.02, 0.02))));
        QVERIFY(index.overlaps(makeBox(Vec3::Zero(), Mat3::Identity(), Vec3(0.02, 0.02, 0.06))));
    }
};

QTEST_APPLESS_MAIN(TestBoxQuery)
#include "test_box_query.moc"
