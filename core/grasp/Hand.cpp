#include "core/grasp/Hand.h"

#include <algorithm>
#include <cmath>

namespace gf {

Isometry frameWithX(const Vec3& x, const Vec3& zHint, const Vec3& origin) {
    Vec3 z = zHint - zHint.dot(x) * x;
    if (z.norm() < 1e-6)
        z = anyPerpendicular(x);
    z.normalize();
    Isometry t = Isometry::Identity();
    t.linear().col(0) = x;
    t.linear().col(1) = z.cross(x);
    t.linear().col(2) = z;
    t.translation() = origin;
    return t;
}

PhysicsHand fingertipHand(const GraspCandidate& c, const std::vector<Vec3>& closing, double size,
                          double friction) {
    PhysicsHand hand;
    hand.friction = friction;
    if (c.contacts.empty() || c.contacts.size() != c.normals.size() ||
        closing.size() != c.contacts.size())
        return hand;
    // The gap keeps a fingertip from starting in contact; the physics walks it farther out while
    // it overlaps the collision model (whose pieces may bulge past the mesh).
    const double h = 0.5 * size;
    const double gap = 0.001;
    double span = 0;
    for (const Vec3& p : c.contacts)
        span = std::max(span, (p - c.center).norm());
    for (std::size_t i = 0; i < c.contacts.size(); ++i) {
        PhysicsFingertip f;
        f.start = frameWithX(closing[i], c.approach, c.contacts[i] - closing[i] * (h + gap));
        f.extent = Vec3::Constant(size);
        f.travel = gap + 2.0 * span + 2.0 * h;
        hand.fingers.push_back(f);
    }
    return hand;
}

Isometry BodyPart::at(double s) const {
    Isometry t = pose;
    t.translation() += (1.0 - s) * open;
    return t;
}

namespace {

/// The box a part occupies (a cylinder's bounding box for the physics: the built-in grippers'
/// fingers are boxes).
Vec3 boxExtent(const BodyPart& p) {
    return p.shape == BodyShape::Box ? p.size : Vec3(2 * p.size.x(), 2 * p.size.x(), p.size.z());
}

void addBox(BodyMesh& m, const Isometry& f, const Vec3& size) {
    const int base = int(m.vertices.size());
    for (int k = 0; k < 8; ++k) {
        const Vec3 q(k & 1 ? 0.5 : -0.5, k & 2 ? 0.5 : -0.5, k & 4 ? 0.5 : -0.5);
        m.vertices.push_back(f * Vec3(q.cwiseProduct(size)));
    }
    // Corner k has bit 0 = +x, bit 1 = +y, bit 2 = +z; each face as two triangles whose normal
    // (right-hand rule) points out of the box.
    static const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                    {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads) {
        m.faces.push_back({base + q[0], base + q[1], base + q[2]});
        m.faces.push_back({base + q[0], base + q[2], base + q[3]});
    }
}

void addCylinder(BodyMesh& m, const Isometry& f, double r, double h, int n) {
    const int base = int(m.vertices.size());
    for (int k = 0; k < n; ++k) {
        const double t = 2.0 * kPi * double(k) / double(n);
        m.vertices.push_back(f * Vec3(r * std::cos(t), r * std::sin(t), -0.5 * h));
        m.vertices.push_back(f * Vec3(r * std::cos(t), r * std::sin(t), 0.5 * h));
    }
    const int bottom = int(m.vertices.size());
    m.vertices.push_back(f * Vec3(0, 0, -0.5 * h));
    m.vertices.push_back(f * Vec3(0, 0, 0.5 * h));
    for (int k = 0; k < n; ++k) {
        const int a0 = base + 2 * k, a1 = a0 + 1;
        const int b0 = base + 2 * ((k + 1) % n), b1 = b0 + 1;
        m.faces.push_back({a0, b0, b1});
        m.faces.push_back({a0, b1, a1});
        m.faces.push_back({bottom, b0, a0});
        m.faces.push_back({bottom + 1, a1, b1});
    }
}

} // namespace

BodyMesh bodyMesh(const GripperBody& body, double s, int segments) {
    BodyMesh m;
    for (const BodyPart& p : body.parts) {
        if (p.shape == BodyShape::Box)
            addBox(m, p.at(s), p.size);
        else
            addCylinder(m, p.at(s), p.size.x(), p.size.z(), std::max(3, segments));
    }
    return m;
}

bool insidePart(const BodyPart& part, const Vec3& p, double s, double margin) {
    const Vec3 q = part.at(s).inverse() * p;
    if (part.shape == BodyShape::Box)
        return std::abs(q.x()) <= 0.5 * part.size.x() - margin &&
               std::abs(q.y()) <= 0.5 * part.size.y() - margin &&
               std::abs(q.z()) <= 0.5 * part.size.z() - margin;
    return std::hypot(q.x(), q.y()) <= part.size.x() - margin &&
           std::abs(q.z()) <= 0.5 * part.size.z() - margin;
}

PhysicsHand bodyHand(const GraspCandidate& c, const GripperBody& body,
                     const Isometry& T_object_gripper, double friction) {
    PhysicsHand hand;
    hand.friction = friction;
    if (c.contacts.empty() || c.contacts.size() != c.normals.size())
        return hand;
    // The same gap and travel as fingertipHand; the finger starts at its closed pose (its pad on
    // the contact) minus the gap, and the physics walks it farther out while it overlaps the
    // collision model.
    const double gap = 0.001;
    double span = 0;
    for (const Vec3& p : c.contacts)
        span = std::max(span, (p - c.center).norm());
    for (const BodyPart& part : body.parts) {
        if (!part.finger())
            continue;
        PhysicsFingertip f;
        f.start = T_object_gripper * part.pose;
        // On the candidate's own contact (the body places it there; a hand-made candidate
        // whose contacts moved keeps its fingers on them, as fingertipHand does).
        if (part.contact < int(c.contacts.size()))
            f.start.translation() +=
                c.contacts[std::size_t(part.contact)] - T_object_gripper * part.pad;
        f.start.translation() -= f.closing() * gap;
        f.extent = boxExtent(part);
        f.travel = gap + 2.0 * span + f.extent.x();
        hand.fingers.push_back(f);
    }
    return hand;
}

PhysicsHand suctionHand(const GraspCandidate& c, const SuctionCup& cup, double lipFriction) {
    PhysicsHand hand;
    hand.friction = lipFriction;
    if (c.contacts.empty() || c.contacts.size() != c.normals.size())
        return hand;
    PhysicsCup a;
    a.normal = c.normals[0].normalized();
    a.contact = c.contacts[0];
    a.attach = frameWithX(-a.normal, c.approach, a.contact);
    a.cup = cup;
    hand.cup = a;
    return hand;
}

} // namespace gf
