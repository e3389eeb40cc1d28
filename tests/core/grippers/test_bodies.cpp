// The grippers' bodies (core/grasp/Hand.h GripperBody, Gripper::body()): the shapes the selection
// sweeps, the physics simulates and the export writes. Known answers: a post beside a slab that a
// line finger passes and a 2 cm finger box hits; kept candidates whose boxes, checked by an
// independent inside test (ray parity against the triangles, no Embree), never enter the mesh
// beyond clearance at the grasp pose, over the closing stroke or on the approach; the body mesh's
// closedness and volume; the physics hand built from the finger boxes.
#include "core/common/Error.h"
#include "core/geometry/RayScene.h"
#include "core/grippers/Gripper.h"
#include "core/grippers/ParallelJawGripper.h"
#include "core/grippers/ThreeFingerGripper.h"
#include "core/grippers/internal/BodySweep.h"
#include "core/mesh/Mesh.h"
#include "core/mesh/Primitives.h"
#include "core/sampling/Sampler.h"

#include <QtTest>

#include "support/Fixtures.h"

#include <cmath>
#include <map>

using namespace gf;

namespace {

using gftest::makeObject;

/// Boxes as one triangle soup of disjoint closed components (the parity test needs no overlap).
TriMesh boxes(const std::vector<std::pair<Vec3, Vec3>>& lohi) {
    TriMesh out;
    for (const auto& [lo, hi] : lohi) {
        TriMesh b = primitives::box(hi.x() - lo.x(), hi.y() - lo.y(), hi.z() - lo.z());
        const Vec3 c = 0.5 * (lo + hi);
        const int base = int(out.vertices.size());
        for (const Vec3& v : b.vertices)
            out.vertices.push_back(v + c);
        for (const auto& f : b.faces)
            out.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
    }
    return out;
}

/// Inside test by ray parity against every triangle (Moller-Trumbore), along a direction no
/// face of an axis-aligned test mesh is parallel to.
bool insideMesh(const TriMesh& m, const Vec3& p) {
    const Vec3 d = Vec3(0.5773, 0.5779, 0.5768).normalized();
    int crossings = 0;
    for (const auto& f : m.faces) {
        const Vec3& a = m.vertices[std::size_t(f[0])];
        const Vec3 e1 = m.vertices[std::size_t(f[1])] - a, e2 = m.vertices[std::size_t(f[2])] - a;
        const Vec3 h = d.cross(e2);
        const double det = e1.dot(h);
        if (std::abs(det) < 1e-14)
            continue;
        const Vec3 s = p - a;
        const double u = s.dot(h) / det;
        if (u < 0 || u > 1)
            continue;
        const Vec3 q = s.cross(e1);
        const double v = d.dot(q) / det;
        if (v < 0 || u + v > 1)
            continue;
        if (e2.dot(q) / det > 0)
            ++crossings;
    }
    return crossings % 2 == 1;
}

/// Grid points inside `part` at stroke s, shrunk by `margin` (gripper frame).
std::vector<Vec3> pointsIn(const BodyPart& part, double s, double margin, int n) {
    std::vector<Vec3> out;
    const Isometry f = part.at(s);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                const Vec3 u = Vec3(i, j, k) / double(n - 1) - Vec3::Constant(0.5);
                Vec3 q;
                if (part.shape == BodyShape::Box) {
                    q = u.cwiseProduct(part.size - Vec3::Constant(2 * margin));
                } else {
                    const double r = part.size.x() - margin;
                    q = Vec3(2 * u.x() * r, 2 * u.y() * r, u.z() * (part.size.z() - 2 * margin));
                    if (std::hypot(q.x(), q.y()) > r)
                        continue;
                }
                out.push_back(f * q);
            }
    return out;
}

Config pjConfig(int approaches) {
    Config cfg;
    cfg.gripper.parallel_jaw.approach_count = approaches;
    return cfg;
}

} // namespace

class TestBodies : public QObject {
    Q_OBJECT

private slots:
    void lineFingersPassBoxesCollide() {
        // A slab 3 cm across x, and a post 4 mm beside the contact line (y 4..9 mm) in the path of
        // the first finger's closing stroke (x -30..-16 mm), tall along the approach. With one
        // approach direction (+z for the axis x), a 1 mm finger passes beside the post; the
        // 2 cm finger box hits it while closing.
        const auto o = makeObject(boxes({{Vec3(-0.015, -0.002, -0.02), Vec3(0.015, 0.002, 0.02)},
                                         {Vec3(-0.03, 0.004, -0.1), Vec3(-0.016, 0.009, 0.1)}}),
                                  0);
        const ParallelJawGripper g;
        Config cfg = pjConfig(1);
        const Vec3 p1(-0.015, 0, 0), p2(0.015, 0, 0);
        cfg.gripper.parallel_jaw.finger_width = 0.001;
        GraspCandidate c;
        QCOMPARE(g.classifyPair(p1, -Vec3::UnitX(), p2, Vec3::UnitX(), *o.scene, cfg, &c), -1);
        QVERIFY((c.approach - Vec3::UnitZ()).norm() < 1e-12);
        cfg.gripper.parallel_jaw.finger_width = 0.02;
        QCOMPARE(g.classifyPair(p1, -Vec3::UnitX(), p2, Vec3::UnitX(), *o.scene, cfg, nullptr), 4);
        QCOMPARE(g.filters()[4].name, std::string("approach_collision"));
        // The post moved out of the stroke (beyond the open finger, x < -45 mm): free again.
        const auto far = makeObject(boxes({{Vec3(-0.015, -0.002, -0.02), Vec3(0.015, 0.002, 0.02)},
                                           {Vec3(-0.06, 0.005, -0.1), Vec3(-0.046, 0.008, 0.1)}}),
                                    0);
        QCOMPARE(g.classifyPair(p1, -Vec3::UnitX(), p2, Vec3::UnitX(), *far.scene, cfg, nullptr),
                 -1);
    }

    void fingertipReachAndClearance() {
        // Contacts 1 mm below the top of a slab, under a wider ledge 3 mm above that top: from
        // below (+z), the fingertips reaching finger_reach = 5 mm past the contacts run into the
        // ledge; reaching 1 mm they stop short of it.
        const auto o = makeObject(boxes({{Vec3(-0.015, -0.01, -0.02), Vec3(0.015, 0.01, 0.0)},
                                         {Vec3(-0.05, -0.01, 0.003), Vec3(0.05, 0.01, 0.02)}}),
                                  0);
        const ParallelJawGripper g;
        Config cfg = pjConfig(1);
        const Vec3 p1(-0.015, 0, -0.001), p2(0.015, 0, -0.001);
        QCOMPARE(g.classifyPair(p1, -Vec3::UnitX(), p2, Vec3::UnitX(), *o.scene, cfg, nullptr), 4);
        cfg.gripper.parallel_jaw.finger_reach = 0.001;
        QCOMPARE(g.classifyPair(p1, -Vec3::UnitX(), p2, Vec3::UnitX(), *o.scene, cfg, nullptr), -1);
        // Flat faces under the pads never block (the closing rays stop clearance short of them):
        // on a 3 x 6 x 6 cm block every approach is free.
        const auto block =
            makeObject(boxes({{Vec3(-0.015, -0.03, -0.03), Vec3(0.015, 0.03, 0.03)}}), 0);
        cfg = pjConfig(16);
        GraspCandidate c;
        QCOMPARE(g.classifyPair(Vec3(-0.015, 0, 0), -Vec3::UnitX(), Vec3(0.015, 0, 0),
                                Vec3::UnitX(), *block.scene, cfg, &c),
                 -1);
        QCOMPARE(int(c.freeApproaches.size()), 16);
    }

    void keptCandidatesDoNotEnterTheMesh() {
        // Three blocks with 8 mm gaps (narrower than the 2 cm fingers, wider than a line finger):
        // many pairs are blocked by a neighbour. Every kept candidate's body, at the grasp pose,
        // at the open pose, halfway through the stroke and on its way in along the approach, has
        // no point deeper than clearance inside the mesh, also when the faces are oblique to the
        // pads (independent parity test).
        const TriMesh blocks = boxes({{Vec3(-0.03, -0.02, -0.02), Vec3(-0.006, 0.02, 0.02)},
                                      {Vec3(0.002, -0.012, -0.03), Vec3(0.03, 0.012, 0.03)},
                                      {Vec3(-0.02, 0.028, -0.02), Vec3(0.02, 0.04, 0.02)}});
        // (The three-finger selection checks its finger lines, not its boxes:
        // ThreeFingerGripper.h.)
        // The same blocks turned 20 deg about (1, 1, 0.3): faces oblique to every pad, where a
        // sampled check lets edges slip between its rays.
        TriMesh turned = blocks;
        const Mat3 R = Eigen::AngleAxisd(degToRad(20.0), Vec3(1, 1, 0.3).normalized()).matrix();
        for (Vec3& v : turned.vertices)
            v = R * v;
        const std::string type = "parallel_jaw";
        for (const TriMesh* mesh : std::vector<const TriMesh*>{&blocks, &turned}) {
            const TriMesh& m = *mesh;
            const auto o = makeObject(m, 600, 3);
            const Gripper* g = findGripper(type);
            QVERIFY(g);
            Config cfg;
            cfg.gripper.type = type;
            const SelectionInput in{*o.mesh, *o.scene, o.samples, cfg, 7, false};
            const SelectionResult r = g->select(in, noTask());
            QVERIFY2(r.candidates.size() >= 10, type.c_str());
            // The check is exact (internal/BodySweep.h): nothing deeper than clearance.
            const double clearance = cfg.gripper.parallel_jaw.clearance;
            // Collision is real here: the collision filter rejects some that passed the others.
            const FilterStats& coll = r.funnel[4];
            QCOMPARE(coll.name, std::string("approach_collision"));
            QVERIFY2(coll.out < coll.in, type.c_str());
            int checked = 0;
            for (const GraspCandidate& c : r.candidates) {
                const GripperBody body = g->body(c, cfg);
                QVERIFY(!body.empty());
                const Isometry T = g->pose(c);
                for (const BodyPart& part : body.parts) {
                    std::vector<std::pair<Vec3, double>> pts; // gripper frame, stroke or -back
                    for (double s : {0.0, 0.5, 1.0})
                        for (const Vec3& q : pointsIn(part, s, clearance + 1e-6, 5))
                            pts.emplace_back(q, s);
                    for (const Vec3& q : pointsIn(part, 0.0, clearance + 1e-6, 3))
                        for (double back : {0.01, 0.03, 0.1})
                            pts.emplace_back(q - Vec3::UnitZ() * back, -back);
                    for (const auto& [q, at] : pts) {
                        const Vec3 w = T * q;
                        if (insideMesh(m, w))
                            QFAIL(qPrintable(QString("%1 candidate %2 (%8 at %9, contacts %10 "
                                                     "%11): %3 inside the mesh at "
                                                     "(%4, %5, %6) %7")
                                                 .arg(type.c_str())
                                                 .arg(c.id)
                                                 .arg(part.role.c_str())
                                                 .arg(w.x())
                                                 .arg(w.y())
                                                 .arg(w.z())
                                                 .arg(at)
                                                 .arg(c.mode.c_str())
                                                 .arg(c.width)
                                                 .arg(c.contacts[0].x())
                                                 .arg(c.contacts.back().x())));
                        ++checked;
                    }
                }
            }
            QVERIFY(checked > 1000);
        }
    }

    void bodyShapes() {
        // Parallel jaw: two finger boxes of the configured size with their pads on the contacts,
        // palm, wrist; squeeze fingers open to max_width, expand fingers start at the centre.
        const ParallelJawGripper g;
        Config cfg;
        GraspCandidate c;
        c.contacts = {Vec3(-0.02, 0, 0), Vec3(0.02, 0, 0)};
        c.normals = {-Vec3::UnitX(), Vec3::UnitX()};
        c.center = Vec3::Zero();
        c.axis = Vec3::UnitX();
        c.approach = Vec3::UnitZ();
        c.width = 0.04;
        c.mode = "squeeze";
        const GripperBody b = g.body(c, cfg);
        QCOMPARE(int(b.parts.size()), 4);
        std::map<std::string, BodyPart> byRole;
        for (const BodyPart& p : b.parts)
            byRole[p.role] = p;
        const auto& pj = cfg.gripper.parallel_jaw;
        for (int k = 0; k < 2; ++k) {
            const BodyPart& f = byRole["finger" + std::to_string(k)];
            QCOMPARE(f.contact, k);
            QVERIFY((f.size - Vec3(pj.finger_thickness, pj.finger_width, pj.jaw_depth)).norm() <
                    1e-15);
            // Pad face on the contact: the contact in the finger frame at x = thickness / 2 (the
            // closing direction is the finger's x), y = 0, z = jaw_depth / 2 - finger_reach.
            const Vec3 q = f.pose.inverse() * c.contacts[std::size_t(k)];
            QVERIFY((q - Vec3(0.5 * pj.finger_thickness, 0, 0.5 * pj.jaw_depth - pj.finger_reach))
                        .norm() < 1e-12);
            // Opened by (max_width - width) / 2 against its closing direction.
            QVERIFY(std::abs(f.open.norm() - 0.5 * (pj.max_width - c.width)) < 1e-12);
            QVERIFY(f.open.dot(f.pose.linear().col(0)) < 0);
        }
        QVERIFY(!byRole["palm"].finger());
        QVERIFY(byRole["palm"].open.norm() == 0);
        QVERIFY(std::abs(byRole["palm"].size.x() - (pj.max_width + 2 * pj.finger_thickness)) <
                1e-15);
        c.mode = "expand";
        const GripperBody e = g.body(c, cfg);
        // Expand: the fingers' outer faces on the contacts, starting together at the centre.
        for (int k = 0; k < 2; ++k) {
            const BodyPart& f = e.parts[std::size_t(k)];
            QVERIFY(std::abs(std::abs(f.at(0.0).translation().x()) - 0.5 * pj.finger_thickness) <
                    1e-12);
            const Vec3 q = f.pose.inverse() * c.contacts[std::size_t(k)];
            QVERIFY(std::abs(q.x() - 0.5 * pj.finger_thickness) < 1e-12);
        }

        // The mesh of the body: closed boxes, outward; volume = sum of the parts'.
        const BodyMesh mesh = bodyMesh(b);
        QCOMPARE(int(mesh.faces.size()), 4 * 12);
        double vol = 0;
        for (const auto& f : mesh.faces)
            vol += mesh.vertices[std::size_t(f[0])].dot(
                       mesh.vertices[std::size_t(f[1])].cross(mesh.vertices[std::size_t(f[2])])) /
                   6.0;
        double expect = 0;
        for (const BodyPart& p : b.parts)
            expect += p.size.prod();
        QVERIFY(std::abs(vol - expect) < 1e-12);
        // insidePart agrees with the part's extent.
        const BodyPart& f0 = byRole["finger0"];
        QVERIFY(insidePart(f0, f0.pose.translation()));
        QVERIFY(!insidePart(f0, f0.pose.translation() + Vec3(0.006, 0, 0)));
        QVERIFY(insidePart(f0, f0.at(0).translation(), 0.0));
        QVERIFY(!insidePart(f0, f0.pose.translation(), 1.0, 0.006));

        // A cylinder's mesh: closed, its volume close to pi r^2 h.
        GripperBody cyl;
        BodyPart p;
        p.shape = BodyShape::Cylinder;
        p.size = Vec3(0.01, 0.01, 0.05);
        cyl.parts.push_back(p);
        const BodyMesh cm = bodyMesh(cyl, 1.0, 64);
        double cv = 0;
        for (const auto& f : cm.faces)
            cv += cm.vertices[std::size_t(f[0])].dot(
                      cm.vertices[std::size_t(f[1])].cross(cm.vertices[std::size_t(f[2])])) /
                  6.0;
        const double exact = kPi * 0.01 * 0.01 * 0.05;
        QVERIFY(cv > 0.99 * exact && cv < exact);
    }

    void physicsUsesTheFingerBoxes() {
        // The trial's fingertips are the body's finger boxes: same extent and orientation, their
        // pads 1 mm outside the contacts.
        for (const std::string type : {"parallel_jaw", "three_finger"}) {
            const Gripper* g = findGripper(type);
            Config cfg;
            cfg.gripper.type = type;
            GraspCandidate c;
            if (type == "parallel_jaw") {
                c.contacts = {Vec3(-0.02, 0, 0), Vec3(0.02, 0, 0)};
                c.normals = {-Vec3::UnitX(), Vec3::UnitX()};
                c.axis = Vec3::UnitX();
                c.approach = Vec3::UnitZ();
                c.width = 0.04;
                c.mode = "squeeze";
            } else {
                for (int k = 0; k < 3; ++k) {
                    const Vec3 d(std::cos(2 * kPi * k / 3), std::sin(2 * kPi * k / 3), 0);
                    c.contacts.push_back(0.02 * d);
                    c.normals.push_back(d);
                }
                c.axis = Vec3::UnitZ();
                c.approach = Vec3::UnitZ();
            }
            c.center = Vec3::Zero();
            const GripperBody b = g->body(c, cfg);
            const PhysicsHand h = g->physicsHand(c, cfg);
            QCOMPARE(int(h.fingers.size()), int(c.contacts.size()));
            const Isometry T = g->pose(c);
            int k = 0;
            for (const BodyPart& p : b.parts) {
                if (!p.finger())
                    continue;
                const PhysicsFingertip& f = h.fingers[std::size_t(k)];
                QVERIFY((f.extent - p.size).norm() < 1e-15);
                const Isometry closed = T * p.pose;
                QVERIFY((f.start.linear() - closed.linear()).norm() < 1e-12);
                QVERIFY(std::abs((closed.translation() - f.start.translation()).norm() - 0.001) <
                        1e-12);
                // Its closing direction points from the contact into the object.
                QVERIFY(f.closing().dot(c.normals[std::size_t(p.contact)]) < -0.99);
                ++k;
            }
            QCOMPARE(k, int(c.contacts.size()));
        }
    }

    void sweepBoxesCoverTheStrokeAndRejectOddMotions() {
        // A finger 1 x 2 x 5 cm closing 1 cm along +x onto its pad at the origin's side: its
        // closing box spans the open and the closed position, its approach box runs from its
        // leading (+z) face back past `behind`, both shrunk by the clearance.
        GripperBody b;
        BodyPart f;
        f.role = "finger0";
        f.contact = 0;
        f.size = Vec3(0.01, 0.02, 0.05);
        f.open = Vec3(-0.01, 0, 0);
        b.parts.push_back(f);
        const double cl = 0.0005, behind = 0.3;
        const auto boxes = selection::sweepBoxes(b, cl, behind);
        QCOMPARE(int(boxes.size()), 2);
        const OrientedBox& closing = boxes[0];
        QVERIFY((closing.frame.translation() - Vec3(-0.005, 0, 0)).norm() < 1e-15);
        QVERIFY((closing.half - Vec3(0.01 - cl, 0.01 - cl, 0.025 - cl)).norm() < 1e-15);
        const OrientedBox& approach = boxes[1];
        QVERIFY((approach.frame.translation() - Vec3(-0.01, 0, -0.15)).norm() < 1e-15);
        QVERIFY((approach.half - Vec3(0.005 - cl, 0.01 - cl, 0.175 - cl)).norm() < 1e-15);
        // Its leading face stays where the finger's is, clearance inside.
        QVERIFY(std::abs(approach.frame.translation().z() + approach.half.z() - (0.025 - cl)) <
                1e-15);
        // A clearance wider than a side leaves a face, never a negative extent.
        for (const OrientedBox& x : selection::sweepBoxes(b, 0.008, behind))
            QVERIFY(x.half.minCoeff() >= 0);
        // A finger moving diagonally to its box has no box sweep.
        b.parts[0].open = Vec3(-0.01, -0.01, 0);
        QVERIFY_THROWS_EXCEPTION(Error, selection::sweepBoxes(b, cl, behind));
    }

    void badBodyOptionsAreNamed() {
        const ParallelJawGripper g;
        Config cfg;
        cfg.gripper.parallel_jaw.finger_reach = cfg.gripper.parallel_jaw.jaw_depth;
        GraspCandidate c;
        c.contacts = {Vec3(-0.02, 0, 0), Vec3(0.02, 0, 0)};
        c.normals = {-Vec3::UnitX(), Vec3::UnitX()};
        c.width = 0.04;
        try {
            g.body(c, cfg);
            QFAIL("no error");
        } catch (const ConfigError& e) {
            QVERIFY(std::string(e.what()).find("gripper.parallel_jaw.finger_reach") !=
                    std::string::npos);
        }
    }
};

QTEST_APPLESS_MAIN(TestBodies)
#include "test_bodies.moc"
