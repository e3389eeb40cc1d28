// Basic geometric types shared by every stage. Public core headers speak Eigen and these names.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <vector>

namespace gf {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Isometry = Eigen::Isometry3d;
using Face = std::array<int, 3>;

constexpr double kPi = 3.14159265358979323846;
inline double degToRad(double d) {
    return d * kPi / 180.0;
}
inline double radToDeg(double r) {
    return r * 180.0 / kPi;
}

/// Any unit vector perpendicular to n (n must be unit length). Deterministic.
inline Vec3 anyPerpendicular(const Vec3& n) {
    // Pick the world axis least aligned with n; the cross product is then well conditioned.
    const Vec3 ref = std::abs(n.x()) < 0.57   ? Vec3::UnitX()
                     : std::abs(n.y()) < 0.57 ? Vec3::UnitY()
                                              : Vec3::UnitZ();
    return n.cross(ref).normalized();
}

} // namespace gf
