// The suction-cup metrics of docs/DESIGN.md 3.4. Each factory returns one metric;
// MetricRegistry.cpp lists them in catalogue order.
//   seal_quality      = exp(-mean squared ring residual / max_plane_deviation^2)
//                       x ring deformation ratio, where the residuals are the ring hits'
//                       distances from their least-squares plane and the ratio is
//                       clamp(1 - mean_k |t_k - compliance| / compliance, 0, 1) with t_k the ring
//                       ray hit distances (compliance exactly on a flat face: the cup's lip needs
//                       no extra compression or stretch). 1 = a perfect seal on a flat face;
//                       0 when a ring ray misses.
//   wrench_resistance = 1 - min(1, m g |com - p1| / (suction_force x cup_radius)): the worst
//                       gravity torque about the cup (gravity perpendicular to the lever from the
//                       cup to the centre of mass) against the cup's torque limit.
#pragma once

#include "core/metrics/Metric.h"

#include <memory>

namespace gf {

std::unique_ptr<Metric> makeSealQualityMetric();      ///< "seal_quality"
std::unique_ptr<Metric> makeWrenchResistanceMetric(); ///< "wrench_resistance"

/// Standard gravity (m/s^2) of the wrench_resistance metric.
constexpr double kGravity = 9.81;

} // namespace gf
