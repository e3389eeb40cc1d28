// Grasp wrench space tools shared by the force-closure-style metrics (DESIGN.md 3.4): linearized
// friction cones, the convex hull of contact wrenches (Qhull, 6-D), force closure and the
// Ferrari-Canny L1 epsilon quality.
#pragma once

#include "core/common/Types.h"

#include <vector>

namespace gf {

using Wrench = Eigen::Matrix<double, 6, 1>;

/// Unit force directions on the boundary of the friction cone at a contact whose inward normal
/// (the direction the finger pushes) is `inward`, linearized with `edges` edges:
/// f_k = inward + mu (cos t_k u + sin t_k v), normalized.
std::vector<Vec3> frictionConeEdges(const Vec3& inward, double mu, int edges);

/// Contact wrenches of all cone edges of all contacts: (f, (p - com) x f / length).
std::vector<Wrench> contactWrenches(const std::vector<Vec3>& contacts,
                                    const std::vector<Vec3>& inwardNormals, double mu, int edges,
                                    const Vec3& com, double length);

/// Soft-finger contact wrenches: the cone-edge wrenches of contactWrenches() plus, per contact,
/// the two pure torsional wrenches (0, +-torsional * inward / length). `torsional` is the largest
/// moment about the normal per unit normal force (metres), e.g. pad radius x mu. Two point
/// contacts can never resist a torque about the line through them, so the Ferrari-Canny quality
/// of every two-finger grasp is 0 without this term (Dex-Net and GraspIt use soft fingers too).
std::vector<Wrench> softFingerWrenches(const std::vector<Vec3>& contacts,
                                       const std::vector<Vec3>& inwardNormals, double mu, int edges,
                                       const Vec3& com, double length, double torsional);

/// Default pad radius of the soft-finger torsional friction model used by the epsilon metric (m),
/// the default of metrics.epsilon.pad_radius: moment limit = pad radius * mu per unit normal force.
constexpr double kSoftFingerPadRadius = 0.01;

/// Ferrari-Canny L1 quality: radius of the largest ball around the origin inside the convex hull
/// of the wrenches; 0 when the origin is not strictly inside (no force closure) or the hull is
/// degenerate (fewer than 6 dimensions).
double epsilonQuality(const std::vector<Wrench>& wrenches);

/// Two frictional point contacts are in force closure iff the segment p1p2 lies inside both
/// friction cones (Nguyen 1988): both angles between the inward normals and the axis <= atan(mu).
bool twoContactForceClosure(const Vec3& p1, const Vec3& n1, const Vec3& p2, const Vec3& n2,
                            double mu);

/// Smallest mu that gives force closure for two contacts: tan(max axis angle); infinity when a
/// normal points away from the other contact.
double twoContactMinFriction(const Vec3& p1, const Vec3& n1, const Vec3& p2, const Vec3& n2);

} // namespace gf
