// A metric is a plug-in of the evaluation stage (docs/DESIGN.md 3.4): a name, a one-line
// definition, a range, the grippers it applies to, and an evaluation of one candidate. New metrics
// are one class plus one line in MetricRegistry.cpp (and the name in metrics.enabled's choices in
// core/options/Options.def).
#pragma once

#include "core/common/Task.h"
#include "core/grasp/Candidate.h"
#include "core/mesh/Mesh.h"
#include "core/options/Config.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace gf {

class RayScene;
class CollisionModel;

struct MetricInfo {
    std::string name;
    std::string definition;
    double min = 0, max = 1;
    bool higherIsBetter = true;
    std::string unit;
    std::vector<std::string> grippers; ///< gripper types it applies to
};

struct MetricContext {
    const PreparedMesh& mesh;
    const RayScene& scene;
    const Config& config;
    std::uint64_t seed = 0; ///< per-object metric seed; per-candidate streams derive from it
    /// The object's collision model for physics metrics; null when none is enabled.
    const CollisionModel* physics = nullptr;
};

class Metric {
public:
    virtual ~Metric() = default;
    virtual MetricInfo info() const = 0;
    /// `rng` seed is deriveSeed(ctx.seed, candidate.id) so results never depend on thread count.
    virtual double evaluate(const GraspCandidate& c, const MetricContext& ctx) const = 0;
    /// The value, with any per-candidate details the metric records on the candidate (the
    /// physics trials of simulated_success). Defaults to evaluate().
    virtual double evaluateInto(GraspCandidate& c, const MetricContext& ctx) const {
        return evaluate(c, ctx);
    }
    /// Costly metrics (physics) are scheduled one candidate per task.
    virtual bool expensive() const { return false; }
};

/// Whether `cfg` enables a metric that needs the physics collision model for `gripper`.
bool needsPhysics(const Config& cfg, const std::string& gripper);

/// All registered metrics, in catalogue order.
const std::vector<std::unique_ptr<Metric>>& metricRegistry();
const Metric* findMetric(const std::string& name);

/// Evaluate every enabled metric that applies to `gripper` on every candidate (TBB-parallel over
/// candidates; deterministic). Fills candidate.metrics.
void evaluateMetrics(std::vector<GraspCandidate>& candidates, const std::string& gripper,
                     const MetricContext& ctx, const TaskContext& task = noTask());

} // namespace gf
