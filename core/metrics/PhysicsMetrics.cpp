// simulated_success: the Bullet trials of core/physics as a metric.
#include "core/metrics/PhysicsMetrics.h"

#include "core/common/Error.h"
#include "core/physics/Physics.h"

namespace gf {

namespace {

class SimulatedSuccessMetric final : public Metric {
public:
    MetricInfo describe() const override {
        return {"simulated_success",
                "Fraction of physics trials (Bullet; one per gravity direction, "
                "physics.gravity_directions) in which the gripped object stays within "
                "physics.max_translation and physics.max_rotation of where the grip left it, "
                "relative to the hand, through the gravity hold and the shake (when "
                "physics.shake_time > 0; docs/PHYSICS.md)",
                0.0,
                1.0,
                true,
                "",
                MetricRequirement::any(),
                {}};
    }
    bool expensive() const override { return true; }
    double evaluate(const GraspCandidate& c, const MetricContext& ctx) const override {
        GraspCandidate copy = c;
        return evaluateInto(copy, ctx);
    }
    double evaluateInto(GraspCandidate& c, const MetricContext& ctx) const override {
        if (!ctx.physics)
            throw Error("simulated_success: no collision model was built for this object");
        const std::vector<TrialRun> runs =
            runTrials(c, contextGripper(ctx).physicsHand(c, ctx.config), *ctx.physics, ctx.config);
        c.trials.clear();
        int held = 0;
        for (const TrialRun& r : runs) {
            c.trials.push_back(r.outcome);
            held += r.outcome.success ? 1 : 0;
        }
        return runs.empty() ? 0.0 : double(held) / double(runs.size());
    }
};

} // namespace

std::unique_ptr<Metric> makeSimulatedSuccessMetric() {
    return std::make_unique<SimulatedSuccessMetric>();
}

} // namespace gf
