// The physics metric of docs/DESIGN.md 3.4:
//   simulated_success = held directions / gravity directions: the fraction of physics trials
//                       (core/physics) in which the squeezed (or sucked) object stays within
//                       physics.max_translation and physics.max_rotation of where the grip left
//                       it while gravity pulls along one direction for physics.hold_time. The
//                       per-direction outcomes are recorded on the candidate (dataset "trials").
#pragma once

#include "core/metrics/Metric.h"

#include <memory>

namespace gf {

std::unique_ptr<Metric> makeSimulatedSuccessMetric(); ///< "simulated_success"

} // namespace gf
