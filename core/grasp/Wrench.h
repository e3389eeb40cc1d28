// Grasp wrench space tools shared by the force-closure-style metrics (docs/DESIGN.md 3.4):
// linearized friction cones, the Ferrari-Canny L1 epsilon quality (the nearest facet of the 6-D
// convex hull of the contact wrenches, found without building the whole hull; Qhull as the
// reference and fallback) and an exact, hull-free force-closure test (small linear programs).
#pragma once

#include "core/common/Types.h"

#include <vector>

namespace gf {

using Wrench = Eigen::Matrix<double, 6, 1>;

/// Unit force directions on the boundary of the friction cone at a contact whose inward normal
/// (the direction the finger pushes) is `inward`, linearized with `edges` edges:
/// f_k = normalize(n + mu (cos t_k u + sin t_k v)), t_k = 2 pi k / edges, n = unit inward,
/// v = n x u. The first edge's tangent u is the part of `tangentRef` perpendicular to n,
/// normalized (the metrics pass the grasp's approach direction, so a grasp's cones turn with the
/// grasp and its quality does not depend on the object frame's axes; docs/METRICS.md). When
/// tangentRef is zero or within 1e-6 of parallel to n, u = anyPerpendicular(n), which depends on
/// the frame's axes.
std::vector<Vec3> frictionConeEdges(const Vec3& inward, double mu, int edges,
                                    const Vec3& tangentRef = Vec3::Zero());

/// Contact wrenches of all cone edges of all contacts: (f, (p - com) x f / length), the cones
/// oriented by `tangentRef` (frictionConeEdges).
std::vector<Wrench> contactWrenches(const std::vector<Vec3>& contacts,
                                    const std::vector<Vec3>& inwardNormals, double mu, int edges,
                                    const Vec3& com, double length,
                                    const Vec3& tangentRef = Vec3::Zero());

/// Soft-finger contact wrenches: the cone-edge wrenches of contactWrenches() plus, per contact,
/// the two pure torsional wrenches (0, +-torsional * inward / length). `torsional` is the largest
/// moment about the normal per unit normal force (metres), e.g. pad radius x mu. Two point
/// contacts can never resist a torque about the line through them, so the Ferrari-Canny quality
/// of every two-finger grasp is 0 without this term (Dex-Net and GraspIt use soft fingers too).
std::vector<Wrench> softFingerWrenches(const std::vector<Vec3>& contacts,
                                       const std::vector<Vec3>& inwardNormals, double mu, int edges,
                                       const Vec3& com, double length, double torsional,
                                       const Vec3& tangentRef = Vec3::Zero());

/// Default pad radius of the soft-finger torsional friction model used by the epsilon metric (m),
/// the default of metrics.epsilon.pad_radius: moment limit = pad radius * mu per unit normal force.
constexpr double kSoftFingerPadRadius = 0.01;

/// Ferrari-Canny L1 quality: radius of the largest ball around the origin inside the convex hull
/// of the wrenches, i.e. the distance from the origin to the hull's nearest facet; 0 when the
/// origin is not strictly inside (no force closure) or the hull is degenerate (fewer than 6
/// dimensions). Without building the hull: a phase-1 LP finds a simplex of wrenches around the
/// origin, and an expanding-polytope search grows it towards the nearest facet until a facet
/// supports every wrench (then it is a facet of the hull, and the nearest one). Same value as
/// epsilonQualityHull() up to round-off (1e-12 relative to the largest wrench; values below
/// ~1e-11 of it, the origin on the boundary up to round-off, are 0), 10-50x faster on grasp
/// wrenches (three soft fingers: ~0.1 ms, Qhull ~1 ms). `usedHull`, when given, is set when a
/// numerical check failed and Qhull decided.
double epsilonQuality(const std::vector<Wrench>& wrenches, bool* usedHull = nullptr);

/// The same quality from the full 6-D convex hull (Qhull, "Q0", retried with "Qt" on a precision
/// error): the reference implementation, and the fallback of epsilonQuality().
double epsilonQualityHull(const std::vector<Wrench>& wrenches);

/// Tolerance of wrenchForceClosure(), relative to the largest wrench norm (unit forces: about
/// 1e-9 in wrench units). Far below any epsilon a real grasp has (1e-4 and up).
constexpr double kForceClosureTolerance = 1e-9;

/// Force-closure margin of a wrench set W: the largest r such that the regular 6-simplex of
/// circumradius r centred at the origin (one fixed orientation) lies inside conv(W); 0 when the
/// origin is not strictly inside (outside, on the boundary, or the hull is flat). That simplex
/// holds the ball of radius r / 6 and lies in the ball of radius r, so
///   epsilonQuality(W) <= forceClosureMargin(W) <= 6 epsilonQuality(W).
/// Computed without a hull: one phase-1 simplex LP finds the origin as a convex combination of
/// the wrenches, then one LP per simplex vertex v_j (7) shoots the ray r v_j from that basis.
/// Every answer is checked against the input (a convex combination for "inside", a separating
/// or supporting hyperplane for "not inside"); if a check fails the value comes from the Qhull
/// hull's facets instead (never observed on grasp wrenches; see test_metrics).
double forceClosureMargin(const std::vector<Wrench>& wrenches, bool* usedHull = nullptr);

/// Force closure of a wrench set (the origin strictly inside the convex hull of the wrenches),
/// exact up to a documented band: true iff forceClosureMargin(W) > kForceClosureTolerance * s,
/// s = max |w_i|. Hence epsilonQuality(W) > tol * s implies true, and true implies
/// epsilonQuality(W) > tol * s / 6 (up to the certificates' 1e-11 s): answers differ from the
/// hull test "epsilonQualityHull(W) > 0" only when epsilon is within (0, 1e-9 s]. Stops as soon
/// as the threshold is passed (usually the phase-1 simplex alone shows it), so a test of three
/// 8-edge contacts costs 2-4 us (a Qhull hull of those 24 wrenches: 0.5-1 ms).
/// `usedHull`, when given, is set when the Qhull fallback decided.
bool wrenchForceClosure(const std::vector<Wrench>& wrenches, bool* usedHull = nullptr);

/// Two frictional point contacts are in force closure iff the segment p1p2 lies inside both
/// friction cones (Nguyen 1988): both angles between the inward normals and the axis <= atan(mu).
bool twoContactForceClosure(const Vec3& p1, const Vec3& n1, const Vec3& p2, const Vec3& n2,
                            double mu);

/// Smallest mu that gives force closure for two contacts: tan(max axis angle); infinity when a
/// normal points away from the other contact.
double twoContactMinFriction(const Vec3& p1, const Vec3& n1, const Vec3& p2, const Vec3& n2);

/// Force closure of point contacts with friction (hard fingers): closed form for two contacts
/// (Nguyen 1988); for three or more, the origin strictly inside the convex hull of the contact
/// wrenches with `edges`-edge cones: wrenchForceClosure() (small LPs, no hull; exact up to
/// kForceClosureTolerance relative to the largest wrench), the cones oriented by `tangentRef`.
bool pointContactForceClosure(const std::vector<Vec3>& contacts,
                              const std::vector<Vec3>& inwardNormals, double mu, int edges,
                              const Vec3& com, double length,
                              const Vec3& tangentRef = Vec3::Zero());

} // namespace gf
