// A metric is a plug-in of the evaluation stage (docs/DESIGN.md 3.4): a name, a one-line
// definition, a range, what it needs of the gripper (a contact model, never a list of gripper
// names: a new gripper gets every metric its contacts allow), and an evaluation of one candidate.
// New metrics are one class plus one line in MetricRegistry.cpp (and the name in
// metrics.enabled's choices in core/options/Options.def).
#pragma once

#include "core/common/Task.h"
#include "core/grasp/Candidate.h"
#include "core/grasp/Hand.h"
#include "core/grippers/Gripper.h"
#include "core/mesh/Mesh.h"
#include "core/options/Config.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace gf {

class RayScene;
class CollisionModel;

/// What a metric needs of a gripper's contact model to apply to it.
struct MetricRequirement {
    enum class Contacts { Any, Fingers, Suction };
    Contacts kind = Contacts::Any;
    int minContacts = 1, maxContacts = 3;
    bool accepts(const ContactModel& m) const {
        const bool kindOk = kind == Contacts::Any ||
                            (kind == Contacts::Fingers && m.kind == ContactKind::Fingers) ||
                            (kind == Contacts::Suction && m.kind == ContactKind::Suction);
        return kindOk && m.contacts >= minContacts && m.contacts <= maxContacts;
    }
    /// Any gripper.
    static MetricRequirement any() { return {}; }
    /// Frictional fingers with minContacts..maxContacts contacts.
    static MetricRequirement fingers(int minContacts, int maxContacts = 3) {
        return {Contacts::Fingers, minContacts, maxContacts};
    }
    /// A suction cup.
    static MetricRequirement suction() { return {Contacts::Suction, 1, 3}; }
};

struct MetricInfo {
    std::string name;
    std::string definition;
    double min = 0, max = 1;
    bool higherIsBetter = true;
    std::string unit;
    MetricRequirement needs; ///< what it needs of the gripper
    /// The registered grippers whose contact model it accepts (filled by Metric::info(), in
    /// registry order; the dataset catalogue's "grippers").
    std::vector<std::string> grippers;
};

struct MetricContext {
    const PreparedMesh& mesh;
    const RayScene& scene;
    const Config& config;
    std::uint64_t seed = 0; ///< per-object metric seed; per-candidate streams derive from it
    /// The object's collision model for physics metrics; null when none is enabled.
    const CollisionModel* physics = nullptr;
    /// The gripper of the candidates; null = the registered config.gripper.type
    /// (evaluateMetrics sets it).
    const Gripper* gripper = nullptr;
};

/// The context's gripper (ctx.gripper, else the registered config.gripper.type). Throws
/// ConfigError naming the type when it is not registered.
const Gripper& contextGripper(const MetricContext& ctx);

class Metric {
public:
    virtual ~Metric() = default;
    /// The metric's declaration (name, definition, range, unit, requirement); `grippers` empty.
    virtual MetricInfo describe() const = 0;
    /// describe() with `grippers` filled from the gripper registry.
    MetricInfo info() const;
    /// Whether it applies to `g` (its requirement accepts g's contact model).
    bool appliesTo(const Gripper& g) const { return describe().needs.accepts(g.contactModel()); }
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

/// Whether `cfg` enables a metric that needs the physics collision model for `gripper` (false for
/// an unregistered gripper).
bool needsPhysics(const Config& cfg, const std::string& gripper);

/// All registered metrics, in catalogue order.
const std::vector<std::unique_ptr<Metric>>& metricRegistry();
const Metric* findMetric(const std::string& name);

/// Evaluate every enabled metric that applies to the registered gripper `gripper` on every
/// candidate (TBB-parallel over candidates; deterministic). Fills candidate.metrics. Throws
/// ConfigError for an unknown metric or gripper.
void evaluateMetrics(std::vector<GraspCandidate>& candidates, const std::string& gripper,
                     const MetricContext& ctx, const TaskContext& task = noTask());

} // namespace gf
