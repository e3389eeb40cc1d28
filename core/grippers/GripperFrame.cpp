#include "core/grippers/GripperFrame.h"

#include <cmath>

namespace gf {

Isometry frameFromZ(const Vec3& origin, const Vec3& zIn, const Vec3& xIn) {
    const Vec3 z = zIn.norm() > 0 ? Vec3(zIn.normalized()) : Vec3::UnitZ();
    Vec3 x = xIn - z * z.dot(xIn);
    x = x.norm() > 1e-12 ? Vec3(x.normalized()) : anyPerpendicular(z);
    const Vec3 y = z.cross(x);
    Isometry T = Isometry::Identity();
    T.linear().col(0) = x;
    T.linear().col(1) = y;
    T.linear().col(2) = z;
    T.translation() = origin;
    return T;
}

Vec3 parallelJawApproach(const Vec3& axis, int index, int count) {
    const Vec3 u = axis.normalized();
    const Vec3 e1 = anyPerpendicular(u);
    const Vec3 e2 = u.cross(e1);
    const double t = 2.0 * kPi * double(index) / double(count > 0 ? count : 1);
    return std::cos(t) * e1 + std::sin(t) * e2;
}

} // namespace gf
