// Suction-cup metrics (docs/DESIGN.md 3.4): seal quality from the contact ring, and the resistance
// of the cup's seal to the gravity torque. Definitions in VacuumMetrics.h.
#include "core/metrics/VacuumMetrics.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace gf {
namespace {

class SealQualityMetric : public Metric {
public:
    MetricInfo describe() const override {
        return {"seal_quality",
                "exp(-mean squared distance of the ring hits from their fitted plane / "
                "max_plane_deviation^2) x ring deformation ratio clamp(1 - mean |t_k - "
                "compliance| / compliance, 0, 1) (t_k: ring ray hit distances; 1 = flat face, "
                "0 = a ring ray misses)",
                0,
                1,
                true,
                "",
                MetricRequirement::suction(),
                {}};
    }
    double evaluate(const GraspCandidate& c, const MetricContext& ctx) const override {
        if (c.contacts.empty() || c.normals.empty())
            return 0.0;
        const std::optional<SealMeasurement> seal =
            contextGripper(ctx).seal(c, ctx.scene, ctx.config);
        if (!seal || !seal->sealed || seal->ringDistance.empty())
            return 0.0;
        double dev = 0;
        for (double t : seal->ringDistance)
            dev += std::abs(t - seal->compliance);
        dev /= double(seal->ringDistance.size());
        const double ratio = std::clamp(1.0 - dev / seal->compliance, 0.0, 1.0);
        const double d2 = seal->maxPlaneDeviation * seal->maxPlaneDeviation;
        const double fit = d2 > 0 ? std::exp(-seal->meanSquaredResidual / d2)
                                  : (seal->meanSquaredResidual > 0 ? 0 : 1);
        return fit * ratio;
    }
};

class WrenchResistanceMetric : public Metric {
public:
    MetricInfo describe() const override {
        return {"wrench_resistance",
                "1 - min(1, m g |com - p1| / (suction_force x cup_radius)): the worst-case "
                "gravity torque about the cup (gravity perpendicular to the lever) against the "
                "cup's torque limit; 1 = no torque, 0 = the seal peels off",
                0,
                1,
                true,
                "",
                MetricRequirement::suction(),
                {}};
    }
    double evaluate(const GraspCandidate& c, const MetricContext& ctx) const override {
        if (c.contacts.empty())
            return 0.0;
        const std::optional<SuctionCup> cup = contextGripper(ctx).suctionCup(ctx.config);
        if (!cup)
            return 0.0;
        const double limit = cup->torqueLimit();
        const double torque =
            ctx.mesh.mass.mass * kGravity * (ctx.mesh.mass.com - c.contacts[0]).norm();
        if (!(limit > 0))
            return 0.0;
        return 1.0 - std::min(1.0, torque / limit);
    }
};

} // namespace

std::unique_ptr<Metric> makeSealQualityMetric() {
    return std::make_unique<SealQualityMetric>();
}
std::unique_ptr<Metric> makeWrenchResistanceMetric() {
    return std::make_unique<WrenchResistanceMetric>();
}

} // namespace gf
