// The analytic (closed-form and wrench-space) metrics of docs/DESIGN.md 3.4. Each factory returns
// one metric; MetricRegistry.cpp lists them in catalogue order.
#pragma once

#include "core/metrics/Metric.h"

#include <memory>

namespace gf {

std::unique_ptr<Metric> makeForceClosureMetric();       ///< "force_closure"
std::unique_ptr<Metric> makeMinFrictionMetric();        ///< "min_friction"
std::unique_ptr<Metric> makeEpsilonMetric();            ///< "epsilon"
std::unique_ptr<Metric> makeRobustForceClosureMetric(); ///< "robust_force_closure"
std::unique_ptr<Metric> makeComDistanceMetric();        ///< "com_distance"

/// Friction coefficient of the configured gripper's pads (the mu the metrics evaluate at): the
/// registered gripper's friction(). Throws ConfigError for an unregistered gripper.type.
double gripperFriction(const Config& config);

} // namespace gf
