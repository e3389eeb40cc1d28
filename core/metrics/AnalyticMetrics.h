// The analytic (closed-form and wrench-space) metrics of DESIGN.md 3.4. Each factory returns one
// metric; MetricRegistry.cpp lists them in catalogue order.
#pragma once

#include "core/metrics/Metric.h"

#include <memory>

namespace gf {

std::unique_ptr<Metric> makeForceClosureMetric();       ///< "force_closure"
std::unique_ptr<Metric> makeMinFrictionMetric();        ///< "min_friction"
std::unique_ptr<Metric> makeEpsilonMetric();            ///< "epsilon"
std::unique_ptr<Metric> makeRobustForceClosureMetric(); ///< "robust_force_closure"
std::unique_ptr<Metric> makeComDistanceMetric();        ///< "com_distance"

/// Force closure of point contacts with friction (hard fingers): closed form for two contacts
/// (Nguyen 1988); for three or more, the origin strictly inside the convex hull of the contact
/// wrenches with `edges`-edge cones: wrenchForceClosure() (small LPs, no hull; exact up to
/// kForceClosureTolerance relative to the largest wrench, see Wrench.h).
bool pointContactForceClosure(const std::vector<Vec3>& contacts,
                              const std::vector<Vec3>& inwardNormals, double mu, int edges,
                              const Vec3& com, double length);

/// Friction coefficient of the configured gripper's pads (the mu the metrics evaluate at).
double gripperFriction(const Config& config);

/// Torque scaling length of the Ferrari-Canny wrenches: mesh.mass.characteristicLength, or half
/// the bounding-box diagonal when that is not set.
double torqueLength(const PreparedMesh& mesh);

} // namespace gf
