// Bullet-side pieces shared by the physics .cpp files (never included outside core/physics).
#pragma once

#include "core/physics/Physics.h"

#include <btBulletDynamicsCommon.h>

#include <memory>
#include <vector>

namespace gf {

struct CollisionModel::Impl {
    /// The object's shape in its body frame (centre of mass, principal axes). Bullet's convex
    /// and compound shapes are only read during collision queries, so one instance serves every
    /// trial on every thread.
    std::unique_ptr<btCollisionShape> shape;
    std::vector<std::unique_ptr<btConvexHullShape>> children; ///< owned pieces of a compound
};

inline btVector3 toBt(const Vec3& v) {
    return btVector3(v.x(), v.y(), v.z());
}
inline Vec3 fromBt(const btVector3& v) {
    return Vec3(v.x(), v.y(), v.z());
}
inline btTransform toBt(const Isometry& t) {
    const Mat3 r = t.linear();
    btMatrix3x3 m(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2));
    return btTransform(m, toBt(t.translation()));
}
inline Isometry fromBt(const btTransform& t) {
    Isometry out = Isometry::Identity();
    const btMatrix3x3& m = t.getBasis();
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            out.linear()(i, j) = m[i][j];
    out.translation() = fromBt(t.getOrigin());
    return out;
}

} // namespace gf
