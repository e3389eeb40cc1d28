// Analytic grasp metrics (docs/DESIGN.md 3.4): force closure, minimum friction, Ferrari-Canny
// epsilon with soft fingers, robust force closure under perturbations, and the COM lever.
#include "core/metrics/AnalyticMetrics.h"

#include "core/common/Error.h"
#include "core/common/Rng.h"
#include "core/grasp/Wrench.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gf {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<Vec3> inward(const GraspCandidate& c) {
    std::vector<Vec3> out;
    out.reserve(c.normals.size());
    for (const Vec3& n : c.normals)
        out.push_back(-n.normalized());
    return out;
}

// Force closure of point contacts with friction at the metrics' cone linearization, the cones
// oriented by the grasp's approach (docs/METRICS.md).
bool forceClosure(const std::vector<Vec3>& contacts, const std::vector<Vec3>& inwardNormals,
                  double mu, const Vec3& approach, const PreparedMesh& mesh, const Config& cfg) {
    return pointContactForceClosure(contacts, inwardNormals, mu, cfg.metrics.epsilon.cone_edges,
                                    mesh.mass.com, torqueLength(mesh), approach);
}

// The friction coefficient the metrics evaluate at: the gripper's pads'.
double padFriction(const MetricContext& ctx) {
    return contextGripper(ctx).friction(ctx.config);
}

class ForceClosureMetric : public Metric {
public:
    MetricInfo describe() const override {
        return {"force_closure",
                "1 when the point contacts with friction mu (the gripper's) are in force "
                "closure, else 0. Two contacts: the segment p1p2 lies in both friction cones "
                "(angle of each inward normal to the axis <= atan(mu), Nguyen 1988); three or "
                "more: the origin strictly inside the convex hull of the epsilon metric's cone "
                "wrenches without the torsional ones (docs/METRICS.md)",
                0,
                1,
                true,
                "",
                MetricRequirement::fingers(2),
                {}};
    }
    double evaluate(const GraspCandidate& c, const MetricContext& ctx) const override {
        return forceClosure(c.contacts, inward(c), padFriction(ctx), c.approach, ctx.mesh,
                            ctx.config)
                   ? 1.0
                   : 0.0;
    }
};

class MinFrictionMetric : public Metric {
public:
    MetricInfo describe() const override {
        return {"min_friction",
                "Smallest friction coefficient that gives two-contact force closure: tan of the "
                "larger angle between a contact normal and the grasp axis (GraspNet's label)",
                0,
                kInf,
                false,
                "",
                MetricRequirement::fingers(2, 2),
                {}};
    }
    double evaluate(const GraspCandidate& c, const MetricContext&) const override {
        if (c.contacts.size() != 2 || c.normals.size() != 2)
            return kInf;
        return twoContactMinFriction(c.contacts[0], -c.normals[0], c.contacts[1], -c.normals[1]);
    }
};

class EpsilonMetric : public Metric {
public:
    MetricInfo describe() const override {
        return {"epsilon",
                "Ferrari-Canny L1 quality: distance from the origin to the nearest facet of the "
                "convex hull of the contact wrenches (0 without force closure). Per contact p "
                "with inward unit normal n: m = metrics.epsilon.cone_edges unit forces "
                "f_k = normalize(n + mu (cos(2 pi k/m) u + sin(2 pi k/m) v)), u = the grasp's "
                "approach made perpendicular to n, v = n x u, wrenches (f_k, (p - c) x f_k / L), "
                "and two torsional wrenches (0, +-mu r n / L); mu = the gripper's friction, "
                "r = metrics.epsilon.pad_radius, c = center_of_mass, L = characteristic_length "
                "(docs/METRICS.md)",
                0,
                1,
                true,
                "",
                MetricRequirement::fingers(2),
                {}};
    }
    double evaluate(const GraspCandidate& c, const MetricContext& ctx) const override {
        if (c.contacts.size() < 2 || c.normals.size() != c.contacts.size())
            return 0.0;
        const double mu = padFriction(ctx);
        return epsilonQuality(softFingerWrenches(
            c.contacts, inward(c), mu, ctx.config.metrics.epsilon.cone_edges, ctx.mesh.mass.com,
            torqueLength(ctx.mesh), ctx.config.metrics.epsilon.pad_radius * mu, c.approach));
    }
};

class RobustForceClosureMetric : public Metric {
public:
    MetricInfo describe() const override {
        return {"robust_force_closure",
                "Fraction of metrics.robust_force_closure.samples perturbed copies of the grasp "
                "in force closure (the force_closure test). Per copy and contact: the position "
                "moved in the tangent plane by a 2-D Gaussian of std position_sigma, the normal "
                "tilted by a Gaussian angle of std normal_sigma about a uniformly random tangent "
                "axis; per copy: mu drawn from N(mu, friction_sigma), clipped at 0; one seeded "
                "stream per candidate (docs/METRICS.md)",
                0,
                1,
                true,
                "",
                MetricRequirement::fingers(2),
                {}};
    }
    double evaluate(const GraspCandidate& c, const MetricContext& ctx) const override {
        const auto& rc = ctx.config.metrics.robust_force_closure;
        const std::size_t nc = c.contacts.size();
        if (nc < 2 || c.normals.size() != nc || rc.samples <= 0)
            return 0.0;
        const double mu = padFriction(ctx);
        const double sigmaN = degToRad(rc.normal_sigma);
        // One stream per candidate: the value depends on the seed and the id only.
        Rng rng(deriveSeed(ctx.seed, std::uint64_t(std::max<CandidateId>(0, c.id))));
        std::vector<Vec3> p(nc), n(nc);
        int kept = 0;
        for (int s = 0; s < rc.samples; ++s) {
            // Fixed draw order per contact: two tangent offsets, the rotation axis angle, the
            // rotation angle; then the friction.
            for (std::size_t k = 0; k < nc; ++k) {
                const Vec3 nk = c.normals[k].normalized();
                const Vec3 t1 = anyPerpendicular(nk);
                const Vec3 t2 = nk.cross(t1);
                const double g1 = rng.normal(), g2 = rng.normal();
                p[k] = c.contacts[k] + rc.position_sigma * (g1 * t1 + g2 * t2);
                const double phi = rng.uniform(0.0, 2.0 * kPi);
                const double theta = rng.normal(0.0, sigmaN);
                const Vec3 axis = std::cos(phi) * t1 + std::sin(phi) * t2;
                // Rodrigues' rotation of nk about a unit axis perpendicular to it.
                n[k] = -(nk * std::cos(theta) + axis.cross(nk) * std::sin(theta)).normalized();
            }
            const double m = std::max(0.0, rng.normal(mu, rc.friction_sigma));
            if (forceClosure(p, n, m, c.approach, ctx.mesh, ctx.config))
                ++kept;
        }
        return double(kept) / double(rc.samples);
    }
};

class ComDistanceMetric : public Metric {
public:
    MetricInfo describe() const override {
        return {"com_distance",
                "Distance from the centre of mass to the grasp axis line (parallel jaw), the cup "
                "axis (vacuum: the normal line through the contact) or the approach axis through "
                "the contacts' centroid (three finger): the lever arm of gravity",
                0,
                kInf,
                false,
                "m",
                MetricRequirement::any(),
                {}};
    }
    double evaluate(const GraspCandidate& c, const MetricContext& ctx) const override {
        const double len = c.axis.norm();
        const Vec3 d = ctx.mesh.mass.com - c.center;
        if (!(len > 0))
            return d.norm();
        const Vec3 a = c.axis / len;
        return (d - a * a.dot(d)).norm();
    }
};

} // namespace

double gripperFriction(const Config& config) {
    const Gripper* g = findGripper(config.gripper.type);
    if (!g)
        throw ConfigError("gripper.type: no gripper named \"" + config.gripper.type +
                          "\" is registered");
    return g->friction(config);
}

std::unique_ptr<Metric> makeForceClosureMetric() {
    return std::make_unique<ForceClosureMetric>();
}
std::unique_ptr<Metric> makeMinFrictionMetric() {
    return std::make_unique<MinFrictionMetric>();
}
std::unique_ptr<Metric> makeEpsilonMetric() {
    return std::make_unique<EpsilonMetric>();
}
std::unique_ptr<Metric> makeRobustForceClosureMetric() {
    return std::make_unique<RobustForceClosureMetric>();
}
std::unique_ptr<Metric> makeComDistanceMetric() {
    return std::make_unique<ComDistanceMetric>();
}

} // namespace gf
