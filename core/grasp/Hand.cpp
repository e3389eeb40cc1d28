#include "core/grasp/Hand.h"

#include <algorithm>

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
        f.size = size;
        f.travel = gap + 2.0 * span + 2.0 * h;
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
