// Per-vertex curvature of the prepare stage (docs/DESIGN.md 3.1, 3.2): mean and Gaussian
// curvature, for curvature sampling.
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

/// Meyer, Desbrun, Schroeder, Barr, "Discrete Differential-Geometry Operators for Triangulated
/// 2-Manifolds" (2003): cotangent Laplace-Beltrami for the mean curvature normal, angle deficit
/// for the Gaussian curvature, both over the mixed Voronoi area. Vertices on boundary or
/// non-manifold edges have no closed one-ring; they get the average of their interior
/// neighbours (0 when they have none).
void curvature(const std::vector<Vec3>& v, const std::vector<Face>& faces,
               const std::vector<Vec3>& normals, const std::vector<char>& border,
               std::vector<double>& H, std::vector<double>& K) {
    const std::size_t nv = v.size();
    std::vector<Vec3> lap(nv, Vec3::Zero());
    std::vector<double> amix(nv, 0.0), angleSum(nv, 0.0);
    for (const Face& fc : faces) {
        const Vec3* p[3] = {&v[fc[0]], &v[fc[1]], &v[fc[2]]};
        const double area2 = (*p[1] - *p[0]).cross(*p[2] - *p[0]).norm();
        if (area2 <= 0) {
            continue;
        }
        double cot[3], ang[3];
        for (int i = 0; i < 3; ++i) {
            const Vec3 u = *p[(i + 1) % 3] - *p[i];
            const Vec3 w = *p[(i + 2) % 3] - *p[i];
            const double cr = u.cross(w).norm();
            const double dt = u.dot(w);
            cot[i] = dt / cr;
            ang[i] = std::atan2(cr, dt);
        }
        const double area = 0.5 * area2;
        const bool obtuse = ang[0] > kPi / 2 || ang[1] > kPi / 2 || ang[2] > kPi / 2;
        for (int i = 0; i < 3; ++i) {
            const int j = (i + 1) % 3, k = (i + 2) % 3;
            const int vi = fc[i];
            // Edge (i,j) is opposite k, edge (i,k) opposite j.
            lap[vi] += cot[k] * (*p[i] - *p[j]) + cot[j] * (*p[i] - *p[k]);
            angleSum[vi] += ang[i];
            if (!obtuse) {
                amix[vi] += ((*p[i] - *p[j]).squaredNorm() * cot[k] +
                             (*p[i] - *p[k]).squaredNorm() * cot[j]) /
                            8.0;
            } else {
                amix[vi] += ang[i] > kPi / 2 ? area / 2 : area / 4;
            }
        }
    }
    H.assign(nv, 0.0);
    K.assign(nv, 0.0);
    for (std::size_t i = 0; i < nv; ++i) {
        if (border[i] || amix[i] <= 0) {
            continue;
        }
        // lap / (2 A) = 2 H n (Meyer et al. eq. 8). On a convex surface the neighbours lie below
        // the tangent plane, so the sum of cot-weighted (x_i - x_j) points along the outward
        // normal: H > 0 for a sphere with outward faces (H = 1/r).
        const Vec3 kn = lap[i] / (2.0 * amix[i]);
        const double mag = 0.5 * kn.norm();
        H[i] = kn.dot(normals[i]) >= 0 ? mag : -mag;
        K[i] = (2.0 * kPi - angleSum[i]) / amix[i];
    }
    // Border vertices: average of interior neighbours (one pass, reading interior values only).
    std::vector<double> sumH(nv, 0.0), sumK(nv, 0.0);
    std::vector<int> cnt(nv, 0);
    for (const Face& fc : faces) {
        for (int i = 0; i < 3; ++i) {
            const int a = fc[i];
            if (!border[a]) {
                continue;
            }
            for (int j = 1; j < 3; ++j) {
                const int b = fc[(i + j) % 3];
                if (!border[b] && amix[b] > 0) {
                    sumH[a] += H[b];
                    sumK[a] += K[b];
                    ++cnt[a];
                }
            }
        }
    }
    for (std::size_t i = 0; i < nv; ++i) {
        if (border[i] && cnt[i] > 0) {
            H[i] = sumH[i] / cnt[i];
            K[i] = sumK[i] / cnt[i];
        }
    }
}

} // namespace gf::detail
