// Mass properties of the prepare stage (docs/DESIGN.md 3.1): volume integrals of closed meshes
// by the divergence theorem, and a thin shell for open ones.
#include "core/mesh/Mesh.h"
#include "internal/MeshInternal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

namespace gf::detail {
namespace {

/// Shell thickness used for the mass and inertia of open meshes, which enclose no volume:
/// they are treated as a uniform thin shell of this thickness (mass = density * area * t).
constexpr double kShellThickness = 1e-3; // m

} // namespace

/// Eberly, "Polyhedral Mass Properties (Revisited)" (2002), after Mirtich (1996): integrals of
/// 1, x, y, z, x^2, y^2, z^2, xy, yz, zx over the enclosed volume from a sum over faces (the
/// divergence theorem), i.e. over signed tetrahedra (ref, v0, v1, v2).
std::array<double, 10> volumeIntegrals(const std::vector<Vec3>& vin, const std::vector<Face>& faces,
                                       const Vec3& ref) {
    auto sub = [](double w0, double w1, double w2, double& f1, double& f2, double& f3, double& g0,
                  double& g1, double& g2) {
        const double t0 = w0 + w1;
        f1 = t0 + w2;
        const double t1 = w0 * w0;
        const double t2 = t1 + w1 * t0;
        f2 = t2 + w2 * f1;
        f3 = w0 * t1 + w1 * t2 + w2 * f2;
        g0 = f2 + w0 * (f1 + w0);
        g1 = f2 + w1 * (f1 + w1);
        g2 = f2 + w2 * (f1 + w2);
    };
    std::array<double, 10> in{};
    for (const Face& fc : faces) {
        const Vec3 p0 = vin[fc[0]] - ref, p1 = vin[fc[1]] - ref, p2 = vin[fc[2]] - ref;
        const Vec3 d = (p1 - p0).cross(p2 - p0);
        double f1x, f2x, f3x, g0x, g1x, g2x, f1y, f2y, f3y, g0y, g1y, g2y, f1z, f2z, f3z, g0z, g1z,
            g2z;
        sub(p0.x(), p1.x(), p2.x(), f1x, f2x, f3x, g0x, g1x, g2x);
        sub(p0.y(), p1.y(), p2.y(), f1y, f2y, f3y, g0y, g1y, g2y);
        sub(p0.z(), p1.z(), p2.z(), f1z, f2z, f3z, g0z, g1z, g2z);
        in[0] += d.x() * f1x;
        in[1] += d.x() * f2x;
        in[2] += d.y() * f2y;
        in[3] += d.z() * f2z;
        in[4] += d.x() * f3x;
        in[5] += d.y() * f3y;
        in[6] += d.z() * f3z;
        in[7] += d.x() * (p0.y() * g0x + p1.y() * g1x + p2.y() * g2x);
        in[8] += d.y() * (p0.z() * g0y + p1.z() * g1y + p2.z() * g2y);
        in[9] += d.z() * (p0.x() * g0z + p1.x() * g1z + p2.x() * g2z);
    }
    static constexpr double mult[10] = {1.0 / 6,  1.0 / 24, 1.0 / 24,  1.0 / 24,  1.0 / 60,
                                        1.0 / 60, 1.0 / 60, 1.0 / 120, 1.0 / 120, 1.0 / 120};
    for (int i = 0; i < 10; ++i) {
        in[i] *= mult[i];
    }
    return in;
}

MassProperties volumeMass(const std::vector<Vec3>& v, const std::vector<Face>& faces,
                          const Vec3& ref, double density) {
    std::array<double, 10> in = volumeIntegrals(v, faces, ref);
    if (in[0] < 0) {
        for (double& x : in) {
            x = -x; // inward-facing shell: same body, opposite sign
        }
    }
    const double vol = in[0];
    const Vec3 c(in[1] / vol, in[2] / vol, in[3] / vol); // relative to ref
    // Second moments about the centre of mass (parallel axis theorem), then the inertia tensor.
    const double sxx = in[4] - vol * c.x() * c.x();
    const double syy = in[5] - vol * c.y() * c.y();
    const double szz = in[6] - vol * c.z() * c.z();
    const double sxy = in[7] - vol * c.x() * c.y();
    const double syz = in[8] - vol * c.y() * c.z();
    const double szx = in[9] - vol * c.z() * c.x();
    MassProperties mp;
    mp.comMethod = "volume";
    mp.com = ref + c;
    mp.mass = density * vol;
    Mat3 I;
    I << syy + szz, -sxy, -szx, -sxy, sxx + szz, -syz, -szx, -syz, sxx + syy;
    mp.inertia = density * I;
    return mp;
}

/// Thin shell of thickness kShellThickness: per triangle, the integral of p p^T over its area
/// is A/12 (sum_i v_i v_i^T + s s^T), s = v0+v1+v2 (exact for linear triangles).
MassProperties surfaceMass(const std::vector<Vec3>& v, const std::vector<Face>& faces,
                           const Vec3& ref, double density) {
    double area = 0;
    Vec3 first = Vec3::Zero();
    Mat3 second = Mat3::Zero();
    for (const Face& fc : faces) {
        const Vec3 a = v[fc[0]] - ref, b = v[fc[1]] - ref, c = v[fc[2]] - ref;
        const double ar = 0.5 * (b - a).cross(c - a).norm();
        const Vec3 s = a + b + c;
        area += ar;
        first += ar * s / 3.0;
        second += ar / 12.0 *
                  (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
    }
    MassProperties mp;
    mp.comMethod = "surface";
    if (area <= 0) {
        mp.com = ref;
        mp.mass = 0;
        mp.inertia = Mat3::Zero();
        return mp;
    }
    const Vec3 c = first / area;
    const double sigma = density * kShellThickness; // kg / m^2
    const Mat3 C = sigma * (second - area * c * c.transpose());
    mp.com = ref + c;
    mp.mass = sigma * area;
    mp.inertia = C.trace() * Mat3::Identity() - C;
    return mp;
}

} // namespace gf::detail
