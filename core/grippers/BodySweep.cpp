// Ray grids sampling a gripper body's approach and closing sweeps (definitions in
// internal/BodySweep.h).
#include "internal/BodySweep.h"

#include "core/common/Error.h"
#include "core/geometry/RayScene.h"

#include <algorithm>
#include <cmath>

namespace gf::selection {
namespace {

/// Coarse-to-fine rank of grid index i of n: the ends and every fourth point first, then every
/// second, then the rest.
int rank(int i, int n) {
    if (i == 0 || i == n - 1 || i % 4 == 0)
        return 0;
    return i % 2 == 0 ? 1 : 2;
}

/// Grid positions over [-h, h] (h = half extent minus clearance) at most `spacing` apart, at
/// least `least` of them; the centre alone when nothing is left after the inset.
std::vector<double> grid(double h, double spacing, int least) {
    if (!(h > 0))
        return {0.0};
    const int n = std::max({2, least, int(std::ceil(2.0 * h / spacing)) + 1});
    std::vector<double> v;
    for (int k = 0; k < n; ++k)
        v.push_back(-h + 2.0 * h * double(k) / double(n - 1));
    return v;
}

struct Ranked {
    SweepRay ray;
    int rank = 0;
};

/// Rays along `d` (unit, gripper frame) covering part `p` at stroke position `s`, starting on its
/// face opposite to d (inset by clearance), `length` long beyond that face; `length` < 0 = to the
/// part's far face minus clearance plus `extra`.
void partRays(const BodyPart& p, double s, const Vec3& d, double length, double extra,
              double spacing, double cl, int minAlong, std::vector<Ranked>& out) {
    const Isometry f = p.at(s);
    const Mat3 R = f.linear();
    const Vec3 c = f.translation();
    if (p.shape == BodyShape::Cylinder) {
        const Vec3 ax = R.col(2);
        if (std::abs(ax.dot(d)) < 1.0 - 1e-6)
            throw Error("gripper body part '" + p.role + "': a cylinder must sweep along its axis");
        const double hz = 0.5 * p.size.z() - cl;
        const double len = length >= 0 ? length : std::max(0.0, 2.0 * hz) + extra;
        const Vec3 e1 = R.col(0), e2 = R.col(1);
        const Vec3 o = c - d * std::max(0.0, hz);
        const double rr = p.size.x() - cl;
        const int rings = rr > 0 ? std::max(1, int(std::ceil(rr / spacing))) : 0;
        out.push_back({{o, d, len}, 0});
        for (int m = 1; m <= rings; ++m) {
            const double rho = rr * double(m) / double(rings);
            const int n = std::max(6, int(std::ceil(2.0 * kPi * rho / spacing)));
            for (int k = 0; k < n; ++k) {
                const double t = 2.0 * kPi * double(k) / double(n);
                out.push_back({{o + rho * (std::cos(t) * e1 + std::sin(t) * e2), d, len},
                               m == rings ? rank(k, n + 1) : 1 + (k % 2)});
            }
        }
        return;
    }
    int k = -1;
    for (int a = 0; a < 3; ++a)
        if (std::abs(R.col(a).dot(d)) >= 1.0 - 1e-6)
            k = a;
    if (k < 0)
        throw Error("gripper body part '" + p.role + "': a box must sweep along one of its axes");
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double hk = 0.5 * p.size[k] - cl;
    const double len = length >= 0 ? length : std::max(0.0, 2.0 * hk) + extra;
    if (!(len > 0))
        return;
    const bool iLong = p.size[i] >= p.size[j];
    const std::vector<double> gi = grid(0.5 * p.size[i] - cl, spacing, iLong ? minAlong : 1);
    const std::vector<double> gj = grid(0.5 * p.size[j] - cl, spacing, iLong ? 1 : minAlong);
    const Vec3 o = c - d * std::max(0.0, hk);
    for (std::size_t a = 0; a < gi.size(); ++a)
        for (std::size_t b = 0; b < gj.size(); ++b)
            out.push_back({{o + R.col(i) * gi[a] + R.col(j) * gj[b], d, len},
                           std::max(rank(int(a), int(gi.size())), rank(int(b), int(gj.size())))});
}

} // namespace

std::vector<SweepRay> sweepRays(const GripperBody& body, double spacing, double clearance,
                                int minAlong) {
    if (!(spacing > 0))
        throw Error("body sweep: the ray spacing must be > 0");
    std::vector<Ranked> r;
    const double inf = 1e30;
    for (const BodyPart& p : body.parts)
        partRays(p, 0.0, -Vec3::UnitZ(), inf, 0, spacing, clearance, minAlong, r);
    for (const BodyPart& p : body.parts) {
        const double travel = p.open.norm();
        if (!(travel > 0))
            continue;
        partRays(p, 0.0, -p.open / travel, -1, travel, spacing, clearance, minAlong, r);
    }
    std::stable_sort(r.begin(), r.end(),
                     [](const Ranked& a, const Ranked& b) { return a.rank < b.rank; });
    std::vector<SweepRay> out;
    out.reserve(r.size());
    for (const Ranked& x : r)
        out.push_back(x.ray);
    return out;
}

bool sweepFree(const std::vector<SweepRay>& rays, const Isometry& T, const RayScene& scene) {
    // Packets of 16 parallel rays; the coarse rays come first, so a blocked pose usually stops in
    // the first packets.
    const Mat3 R = T.linear();
    constexpr int kBlock = 64;
    Vec3 o[kBlock], d[kBlock];
    double len[kBlock];
    for (std::size_t base = 0; base < rays.size(); base += kBlock) {
        const int n = int(std::min<std::size_t>(kBlock, rays.size() - base));
        for (int k = 0; k < n; ++k) {
            const SweepRay& r = rays[base + std::size_t(k)];
            o[k] = T * r.origin;
            d[k] = R * r.dir;
            len[k] = r.length;
        }
        if (scene.anyOccluded(o, d, len, n))
            return false;
    }
    return true;
}

} // namespace gf::selection
