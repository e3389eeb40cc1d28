// The metric catalogue and the evaluation loop (docs/DESIGN.md 3.4).
#include "core/metrics/AnalyticMetrics.h"
#include "core/metrics/Metric.h"
#include "core/metrics/PhysicsMetrics.h"
#include "core/metrics/VacuumMetrics.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>

namespace gf {

// The one list of metrics, in catalogue order. Explicit (no static self-registration) so that
// linking the core as a static library can never drop a metric silently. The names must match
// the choices of metrics.enabled in core/options/Options.def.
const std::vector<std::unique_ptr<Metric>>& metricRegistry() {
    static const std::vector<std::unique_ptr<Metric>> r = [] {
        std::vector<std::unique_ptr<Metric>> v;
        v.push_back(makeForceClosureMetric());
        v.push_back(makeMinFrictionMetric());
        v.push_back(makeEpsilonMetric());
        v.push_back(makeRobustForceClosureMetric());
        v.push_back(makeComDistanceMetric());
        v.push_back(makeSealQualityMetric());
        v.push_back(makeWrenchResistanceMetric());
        v.push_back(makeSimulatedSuccessMetric());
        return v;
    }();
    return r;
}

const Metric* findMetric(const std::string& name) {
    for (const auto& m : metricRegistry())
        if (m->describe().name == name)
            return m.get();
    return nullptr;
}

MetricInfo Metric::info() const {
    MetricInfo info = describe();
    info.grippers.clear();
    for (const std::string& type : gripperTypes())
        if (const Gripper* g = findGripper(type); g && info.needs.accepts(g->contactModel()))
            info.grippers.push_back(type);
    return info;
}

const Gripper& contextGripper(const MetricContext& ctx) {
    if (ctx.gripper)
        return *ctx.gripper;
    const Gripper* g = findGripper(ctx.config.gripper.type);
    if (!g)
        throw ConfigError("gripper.type: no gripper named \"" + ctx.config.gripper.type +
                          "\" is registered");
    return *g;
}

bool needsPhysics(const Config& cfg, const std::string& gripper) {
    const Gripper* g = findGripper(gripper);
    if (!g)
        return false;
    for (const std::string& name : cfg.metrics.enabled) {
        const Metric* m = findMetric(name);
        if (m && m->expensive() && m->appliesTo(*g))
            return true;
    }
    return false;
}

void evaluateMetrics(std::vector<GraspCandidate>& candidates, const std::string& gripper,
                     const MetricContext& context, const TaskContext& task) {
    const Gripper* g = findGripper(gripper);
    if (!g)
        throw ConfigError("gripper.type: no gripper named \"" + gripper + "\" is registered");
    MetricContext ctx = context;
    ctx.gripper = g;
    struct Active {
        const Metric* metric;
        std::string name;
    };
    std::vector<Active> active;
    for (const std::string& name : ctx.config.metrics.enabled) {
        const Metric* m = findMetric(name);
        if (!m)
            throw ConfigError("metrics.enabled: unknown metric '" + name + "'");
        if (!m->appliesTo(*g))
            continue; // its requirement rejects this gripper's contact model
        if (std::none_of(active.begin(), active.end(),
                         [&](const Active& a) { return a.name == name; }))
            active.push_back({m, name});
    }
    if (active.empty() || candidates.empty()) {
        task.progress(1.0);
        return;
    }
    // Each candidate is written by exactly one task and every metric draws from its own
    // per-candidate stream, so the result does not depend on the thread count or the partition.
    const bool expensive = std::any_of(active.begin(), active.end(),
                                       [](const Active& a) { return a.metric->expensive(); });
    std::atomic<long long> done{0};
    const long long total = (long long)candidates.size();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, candidates.size(), expensive ? 1 : 16),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              if (task.cancelled())
                                  return;
                              GraspCandidate& c = candidates[i];
                              for (const Active& a : active)
                                  c.metrics[a.name] = a.metric->evaluateInto(c, ctx);
                          }
                          const long long d =
                              done.fetch_add((long long)r.size()) + (long long)r.size();
                          task.progress(double(d) / double(total));
                      });
    task.checkCancel();
}

} // namespace gf
