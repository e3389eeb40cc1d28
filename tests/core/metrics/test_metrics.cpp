// Analytic metrics (docs/DESIGN.md 3.4) against hand-derived values: friction cones, the
// Ferrari-Canny epsilon (closed form and an independent brute-force facet enumeration), force
// closure, minimum friction, robust force closure and the COM lever; the registry and the
// evaluation loop. The hull-free force-closure LP and nearest-facet epsilon against Qhull's full
// hull on thousands of random wrench sets, degenerate ones included.
#include "core/common/Error.h"
#include "core/common/Rng.h"
#include "core/geometry/RayScene.h"
#include "core/grasp/Wrench.h"
#include "core/grippers/Gripper.h"
#include "core/mesh/Mesh.h"
#include "core/mesh/Primitives.h"
#include "core/metrics/AnalyticMetrics.h"
#include "core/metrics/Metric.h"
#include "core/options/Options.h"

// TBB before Qt: Qt's `emit` macro breaks TBB's headers.
#include <tbb/task_arena.h>

#include <Eigen/LU>
#include <QtTest>

#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

using namespace gf;

namespace {

// Independent inradius of conv(points) around the origin, without Qhull: every facet hyperplane
// h.x = 1 (the origin is inside, so no facet passes through it) is spanned by 6 affinely
// independent points with every other point on the inner side. Enumerate all 6-subsets, keep the
// supporting hyperplanes, return min 1/|h|. O(C(n,6)), fine for ~20 points.
double bruteForceInradius(std::vector<Wrench> pts) {
    // Drop duplicates (the torsional generators of the two contacts coincide).
    std::vector<Wrench> u;
    for (const Wrench& p : pts) {
        bool dup = false;
        for (const Wrench& q : u)
            dup = dup || (p - q).norm() < 1e-12;
        if (!dup)
            u.push_back(p);
    }
    const int n = int(u.size());
    double best = std::numeric_limits<double>::infinity();
    int idx[6];
    std::function<void(int, int)> rec = [&](int start, int depth) {
        if (depth == 6) {
            Eigen::Matrix<double, 6, 6> M;
            for (int r = 0; r < 6; ++r)
                M.row(r) = u[std::size_t(idx[r])].transpose();
            Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(M);
            lu.setThreshold(1e-10);
            if (lu.rank() < 6)
                return;
            const Wrench h = lu.solve(Wrench::Ones());
            for (const Wrench& p : u)
                if (p.dot(h) > 1 + 1e-9)
                    return; // not a supporting hyperplane
            best = std::min(best, 1.0 / h.norm());
            return;
        }
        for (int i = start; i <= n - (6 - depth); ++i) {
            idx[depth] = i;
            rec(i + 1, depth + 1);
        }
    };
    rec(0, 0);
    return std::isfinite(best) ? best : 0.0;
}

PreparedMesh preparedSphere(double r) {
    return prepareMesh(primitives::sphere(r, 3), PrepareOptions{}, "sphere");
}

GraspCandidate pairCandidate(const Vec3& p1, const Vec3& n1, const Vec3& p2, const Vec3& n2,
                             int id = 0) {
    GraspCandidate c;
    c.id = id;
    c.contacts = {p1, p2};
    c.normals = {n1.normalized(), n2.normalized()};
    c.samples = {-1, -1};
    c.center = 0.5 * (p1 + p2);
    c.axis = (p2 - p1).normalized();
    c.width = (p2 - p1).norm();
    c.mode = "squeeze";
    return c;
}

Vec3 rotZ(const Vec3& v, double deg) {
    return Eigen::AngleAxisd(degToRad(deg), Vec3::UnitZ()) * v;
}

// ---- Random wrench sets for the hull-free tests -------------------------------------------------

Vec3 gaussian3(Rng& rng) {
    return Vec3(rng.normal(), rng.normal(), rng.normal());
}

double largestNorm(const std::vector<Wrench>& w) {
    double s = 0;
    for (const Wrench& x : w)
        s = std::max(s, x.norm());
    return s;
}

/// `count` contacts on a sphere of radius 3 cm (or its equator when `planar`: positions and
/// normals in z = 0), inward normals -u tilted by `noise`, COM near the centre.
struct ContactSet {
    std::vector<Vec3> p, n;
    Vec3 com = Vec3::Zero();
};
ContactSet randomContacts(Rng& rng, int count, double noise, bool planar) {
    ContactSet c;
    for (int k = 0; k < count; ++k) {
        Vec3 u = gaussian3(rng);
        if (planar)
            u.z() = 0;
        u.normalize();
        Vec3 in = -u + noise * gaussian3(rng);
        if (planar)
            in.z() = 0;
        c.p.push_back(0.03 * u);
        c.n.push_back(in.normalized());
    }
    c.com = Vec3(0.001 * rng.normal(), 0.001 * rng.normal(), 0);
    return c;
}

/// Contacts at 120 deg on a great circle, inward normals tilted within the plane by `tilt`
/// radians (the grasp loses closure near the friction limit atan mu).
ContactSet greatCircle(double tilt) {
    ContactSet c;
    for (int k = 0; k < 3; ++k) {
        const double a = 2 * kPi * k / 3;
        const Vec3 u(std::cos(a), std::sin(a), 0), t(-u.y(), u.x(), 0);
        c.p.push_back(0.03 * u);
        c.n.push_back(-u * std::cos(tilt) + t * std::sin(tilt));
    }
    return c;
}

struct WrenchFamily {
    std::string name;
    bool grasp; ///< wrenches of point contacts: no Qhull fallback is acceptable
    std::function<std::vector<Wrench>(Rng&)> make;
};

std::vector<WrenchFamily> hardFingerFamilies() {
    auto contacts = [](int count, double noise, bool planar, double L, int edges) {
        return [=](Rng& rng) {
            const ContactSet c = randomContacts(rng, count, noise, planar);
            return contactWrenches(c.p, c.n, rng.uniform(0.0, 1.0), edges, c.com, L);
        };
    };
    return {
        {"three contacts", true, contacts(3, 0.5, false, 0.03, 8)},
        {"all contacts and normals on one plane", true, contacts(3, 0.5, true, 0.03, 8)},
        {"nearly radial normals", true, contacts(3, 0.05, false, 0.03, 8)},
        {"four contacts, 6-edge cones", true, contacts(4, 0.5, false, 0.03, 6)},
        {"tiny torque length", true, contacts(3, 0.5, false, 0.0003, 8)},
        {"huge torque length", true, contacts(3, 0.5, false, 30.0, 8)},
        {"two contacts (flat: no torque about the axis)", true, contacts(2, 0.2, false, 0.03, 8)},
        {"frictionless (flat)", true,
         [](Rng& rng) {
             const ContactSet c = randomContacts(rng, 3, 0.3, false);
             return contactWrenches(c.p, c.n, 0.0, 8, c.com, 0.03);
         }},
        {"friction 1e-2 .. 1e-10 (nearly flat)", true,
         [](Rng& rng) {
             const ContactSet c = randomContacts(rng, 3, 0.05, true);
             return contactWrenches(c.p, c.n, std::pow(10.0, rng.uniform(-10, -2)), 8, c.com, 0.03);
         }},
        {"great circle at the friction limit", true,
         [](Rng& rng) {
             const double mu = rng.uniform(0.05, 1.0);
             const ContactSet c = greatCircle(std::atan(mu) * rng.uniform(0.85, 1.15));
             return contactWrenches(c.p, c.n, mu, 8, Vec3::Zero(), 0.03);
         }},
        {"box T grasp", true,
         [](Rng& rng) {
             const double a = 0.05, z = 0.02 * rng.uniform(-1, 1), y = 0.02 * rng.uniform(-1, 1);
             const std::vector<Vec3> p = {Vec3(a, y, z), Vec3(0, a, z), Vec3(0, -a, z)};
             const std::vector<Vec3> n = {-Vec3::UnitX(), -Vec3::UnitY(), Vec3::UnitY()};
             return contactWrenches(p, n, rng.uniform(0.2, 1.0), 8, Vec3::Zero(), 0.05);
         }},
        {"generic 6-D points", true,
         [](Rng& rng) {
             std::vector<Wrench> w(std::size_t(rng.uniform(7, 37)));
             Wrench shift;
             for (int k = 0; k < 6; ++k)
                 shift[k] = rng.uniform(-0.5, 0.5);
             for (Wrench& x : w) {
                 for (int k = 0; k < 6; ++k)
                     x[k] = rng.normal();
                 x += shift;
             }
             return w;
         }},
        // Near-degenerate sets whose answers may fall into the tolerance band; Qhull may decide
        // some (the LP's checks fail when the hull is flatter than ~1e-8).
        {"nearly flat 6-D points (one axis x 1e-16 .. 1)", false,
         [](Rng& rng) {
             std::vector<Wrench> w(std::size_t(rng.uniform(7, 37)));
             const double f = std::pow(10.0, rng.uniform(-16, 0));
             for (Wrench& x : w) {
                 for (int k = 0; k < 6; ++k)
                     x[k] = rng.normal();
                 x[5] *= f;
             }
             return w;
         }},
        {"origin on a facet, shifted by up to 5e-7", false,
         [](Rng& rng) {
             Wrench h;
             for (int k = 0; k < 6; ++k)
                 h[k] = rng.normal();
             h.normalize();
             std::vector<Wrench> w(20);
             for (std::size_t i = 0; i < w.size(); ++i) {
                 for (int k = 0; k < 6; ++k)
                     w[i][k] = rng.normal();
                 w[i] -= h * h.dot(w[i]); // on the hyperplane h . x = 0 ...
                 if (i >= 6)
                     w[i] -= h * std::abs(rng.normal()); // ... or behind it
             }
             const double shift = rng.uniform(-5e-7, 5e-7) * std::pow(10.0, rng.uniform(-8, 0));
             for (Wrench& x : w)
                 x -= shift * h;
             return w;
         }},
    };
}

std::vector<WrenchFamily> softFingerFamilies() {
    auto contacts = [](int count, double noise, bool planar) {
        return [=](Rng& rng) {
            const ContactSet c = randomContacts(rng, count, noise, planar);
            const double mu = rng.uniform(0.1, 1.0);
            return softFingerWrenches(c.p, c.n, mu, 8, c.com, 0.03, kSoftFingerPadRadius * mu);
        };
    };
    return {
        {"three soft fingers", true, contacts(3, 0.5, false)},
        {"three soft fingers, nearly radial", true, contacts(3, 0.1, false)},
        {"three soft fingers on one plane", true, contacts(3, 0.5, true)},
        {"four soft fingers", true, contacts(4, 0.5, false)},
        {"two soft fingers (parallel jaw)", true, contacts(2, 0.15, false)},
        {"exact antipodal pair (duplicate torsion wrenches)", true,
         [](Rng& rng) {
             const double mu = rng.uniform(0.1, 1.0);
             return softFingerWrenches({Vec3(-0.03, 0, 0), Vec3(0.03, 0, 0)},
                                       {Vec3::UnitX(), -Vec3::UnitX()}, mu, int(rng.uniform(3, 13)),
                                       Vec3::Zero(), 0.03, kSoftFingerPadRadius * mu);
         }},
        {"great circle, hard fingers", true,
         [](Rng& rng) {
             const double mu = rng.uniform(0.05, 1.0);
             const ContactSet c = greatCircle(std::atan(mu) * rng.uniform(0.0, 1.15));
             return contactWrenches(c.p, c.n, mu, 8, Vec3::Zero(), 0.03);
         }},
        {"hypercube corners (many coplanar points)", true,
         [](Rng& rng) {
             std::vector<Wrench> w;
             const double shift = rng.uniform(-0.15, 0.15);
             for (int i = 0; i < 64; ++i) {
                 Wrench x;
                 for (int k = 0; k < 6; ++k)
                     x[k] = ((i >> k) & 1) ? 1.0 : -1.0;
                 if (rng.uniform() < 0.5)
                     w.push_back(x + Wrench::Constant(shift));
             }
             return w;
         }},
    };
}

} // namespace

class TestMetrics : public QObject {
    Q_OBJECT

private slots:
    void frictionConeEdgesLieOnTheCone() {
        const Vec3 n = Vec3(1, 2, -0.5).normalized();
        for (double mu : {0.2, 0.5, 1.0}) {
            const auto e = frictionConeEdges(n, mu, 8);
            QCOMPARE(int(e.size()), 8);
            Vec3 sum = Vec3::Zero();
            for (const Vec3& f : e) {
                QVERIFY(std::abs(f.norm() - 1) < 1e-12);
                // angle(f, n) = atan(mu) for every edge
                QVERIFY(std::abs(std::acos(std::clamp(f.dot(n), -1.0, 1.0)) - std::atan(mu)) <
                        1e-9);
                sum += f;
            }
            // The edges are evenly spread: their sum points along the normal.
            QVERIFY((sum.normalized() - n).norm() < 1e-9);
        }
        QVERIFY(frictionConeEdges(n, 0.5, 0).empty());
    }

    // The first edge of each cone lies in the plane of the normal and the tangent reference, on
    // the reference's side; with no usable reference the frame's anyPerpendicular decides.
    void coneFollowsTheTangentReference() {
        Rng rng(5);
        for (int i = 0; i < 50; ++i) {
            const Vec3 n = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
            const Vec3 ref(rng.normal(), rng.normal(), rng.normal());
            const auto e = frictionConeEdges(n, 0.4, 7, ref);
            const Vec3 t0 = e[0] - n * n.dot(e[0]);
            const Vec3 tr = ref - n * n.dot(ref);
            QVERIFY(t0.normalized().dot(tr.normalized()) > 1 - 1e-12);
            // Edge k is edge 0 turned by 2 pi k / m about n (right-handed).
            const Eigen::AngleAxisd turn(2 * kPi * 3 / 7, n);
            QVERIFY((turn * e[0] - e[3]).norm() < 1e-12);
        }
        const Vec3 n = Vec3(0.3, -0.2, 0.9).normalized();
        QCOMPARE(frictionConeEdges(n, 0.5, 8, 2.0 * n), frictionConeEdges(n, 0.5, 8));
        QCOMPARE(frictionConeEdges(n, 0.5, 8, Vec3::Zero()), frictionConeEdges(n, 0.5, 8));
    }

    // The same grasp in a rotated object frame has the same epsilon when the cones follow the
    // grasp's approach; with the frame's own perpendicular (the earlier definition) it does not.
    void epsilonDoesNotDependOnTheObjectFrame() {
        Rng rng(11);
        int frameDependent = 0;
        double worst = 0;
        for (int i = 0; i < 200; ++i) {
            const int nc = 2 + i % 2;
            std::vector<Vec3> p, n;
            const Vec3 approach = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
            for (int k = 0; k < nc; ++k) {
                // Contacts around the approach axis, inward normals tilted within the cone.
                const double a = 2 * kPi * k / nc + rng.uniform(-0.2, 0.2);
                const Vec3 u = anyPerpendicular(approach), v = approach.cross(u);
                const Vec3 radial = std::cos(a) * u + std::sin(a) * v;
                p.push_back(0.03 * radial + rng.uniform(-0.005, 0.005) * approach);
                n.push_back(
                    (-radial + Vec3(rng.normal(), rng.normal(), rng.normal()) * 0.15).normalized());
            }
            const Vec3 com(rng.uniform(-0.005, 0.005), rng.uniform(-0.005, 0.005), 0.0);
            const double mu = 0.5, L = 0.05, tors = 0.01 * mu;
            const Eigen::Matrix3d R =
                Eigen::AngleAxisd(rng.uniform(0.0, 2 * kPi),
                                  Vec3(rng.normal(), rng.normal(), rng.normal()).normalized())
                    .toRotationMatrix();
            std::vector<Vec3> pr, nr;
            for (int k = 0; k < nc; ++k) {
                pr.push_back(R * p[std::size_t(k)]);
                nr.push_back(R * n[std::size_t(k)]);
            }
            const double e =
                epsilonQuality(softFingerWrenches(p, n, mu, 8, com, L, tors, approach));
            const double er =
                epsilonQuality(softFingerWrenches(pr, nr, mu, 8, R * com, L, tors, R * approach));
            worst = std::max(worst, std::abs(e - er));
            QVERIFY2(std::abs(e - er) <= 1e-9 * std::max(1e-3, e),
                     qPrintable(QString("%1 vs %2").arg(e).arg(er)));
            const double f = epsilonQuality(softFingerWrenches(p, n, mu, 8, com, L, tors));
            const double fr = epsilonQuality(softFingerWrenches(pr, nr, mu, 8, R * com, L, tors));
            if (std::abs(f - fr) > 1e-4 * std::max(1e-3, f))
                ++frameDependent;
        }
        qInfo() << "largest frame difference" << worst
                << "; frame-dependent without the rule:" << frameDependent << "of 200";
        QVERIFY(frameDependent > 20);
    }

    // The epsilon metric equals what docs/METRICS.md writes down, rebuilt here from the formula
    // (own cone edges, own wrenches) and measured with Qhull's full hull (another algorithm).
    void epsilonMatchesItsWrittenDefinition() {
        const PreparedMesh mesh = preparedSphere(0.05);
        const RayScene scene(mesh.mesh);
        Config cfg;
        const MetricContext ctx{mesh, scene, cfg, 1};
        const double mu = cfg.gripper.parallel_jaw.friction;
        const double r = cfg.metrics.epsilon.pad_radius, L = mesh.mass.characteristicLength;
        const int m = cfg.metrics.epsilon.cone_edges;
        const Vec3 c = mesh.mass.com;
        Rng rng(3);
        int closed = 0;
        for (int i = 0; i < 40; ++i) {
            const Vec3 axis = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
            const Vec3 off = 0.01 * Vec3(rng.normal(), rng.normal(), rng.normal());
            GraspCandidate g = pairCandidate(
                off - 0.04 * axis, (-axis + 0.2 * Vec3(rng.normal(), rng.normal(), rng.normal())),
                off + 0.04 * axis, (axis + 0.2 * Vec3(rng.normal(), rng.normal(), rng.normal())),
                i);
            g.approach = anyPerpendicular(axis);
            std::vector<Wrench> w;
            for (std::size_t k = 0; k < 2; ++k) {
                const Vec3 n = -g.normals[k]; // inward
                Vec3 u = g.approach - n * n.dot(g.approach);
                u.normalize();
                const Vec3 v = n.cross(u);
                for (int j = 0; j < m; ++j) {
                    const double t = 2 * kPi * j / m;
                    const Vec3 f = (n + mu * (std::cos(t) * u + std::sin(t) * v)).normalized();
                    Wrench x;
                    x << f, (g.contacts[k] - c).cross(f) / L;
                    w.push_back(x);
                }
                for (double sgn : {1.0, -1.0}) {
                    Wrench x = Wrench::Zero();
                    x.tail<3>() = sgn * mu * r * n / L;
                    w.push_back(x);
                }
            }
            const double expected = epsilonQualityHull(w);
            const double got = findMetric("epsilon")->evaluate(g, ctx);
            closed += expected > 0 ? 1 : 0;
            QVERIFY2(std::abs(got - expected) < 1e-9,
                     qPrintable(QString("%1 vs %2").arg(got).arg(expected)));
        }
        QVERIFY(closed > 10);
    }

    void contactWrenchesHaveScaledTorques() {
        const std::vector<Vec3> p = {Vec3(0.1, 0, 0)}, n = {Vec3(-1, 0, 0)};
        const auto w = contactWrenches(p, n, 0.5, 4, Vec3::Zero(), 0.2);
        QCOMPARE(int(w.size()), 4);
        for (const Wrench& x : w) {
            const Vec3 f = x.head<3>();
            QVERIFY((x.tail<3>() - Vec3(0.1, 0, 0).cross(f) / 0.2).norm() < 1e-12);
        }
        const auto s = softFingerWrenches(p, n, 0.5, 4, Vec3::Zero(), 0.2, 0.003);
        QCOMPARE(int(s.size()), 6);
        QVERIFY((s[4].tail<3>() - Vec3(-0.003 / 0.2, 0, 0)).norm() < 1e-12);
        QVERIFY(s[4].head<3>().norm() == 0);
        QVERIFY((s[5] + s[4]).norm() < 1e-15);
    }

    // Two point contacts cannot resist a torque about the line through them: all point-contact
    // wrenches have zero torque about the axis, the hull is flat in 6-D, epsilon is 0.
    void twoPointContactsHaveZeroEpsilon() {
        const std::vector<Vec3> p = {Vec3(-1, 0, 0), Vec3(1, 0, 0)};
        const std::vector<Vec3> n = {Vec3(1, 0, 0), Vec3(-1, 0, 0)};
        const auto w = contactWrenches(p, n, 0.5, 8, Vec3::Zero(), 1.0);
        for (const Wrench& x : w)
            QVERIFY(std::abs(x[3]) < 1e-15);
        QCOMPARE(epsilonQuality(w), 0.0);
        // Degenerate inputs never crash and give 0.
        QCOMPARE(epsilonQuality({}), 0.0);
        QCOMPARE(epsilonQuality(std::vector<Wrench>(10, Wrench::Zero())), 0.0);
        std::vector<Wrench> bad(10, Wrench::Ones());
        bad[3][2] = std::nan("");
        QCOMPARE(epsilonQuality(bad), 0.0);
    }

    // Closed form for the soft-finger antipodal grasp, contacts at (+-r, 0, 0), COM at 0, L = r
    // (so rho = r / L = 1), inward normals +-x, m cone edges, torsion gamma = tau / L:
    //   Contact 1 edges: (c, s, 0, rho s_z, -rho s_y) with c = 1/sqrt(1+mu^2), |s| = mu c;
    //   contact 2: (-c, s, 0, -rho s_z, rho s_y). In the orthonormal coordinates
    //   A = (fy - tz)/sqrt2, B = (fy + tz)/sqrt2, C = (fz + ty)/sqrt2, D = (fz - ty)/sqrt2 the
    //   contact-1 edges are (fx = c, (A, C) = regular m-gon of radius R = sqrt2 mu c) and the
    //   contact-2 edges (fx = -c, (B, D) = the same m-gon): a 5-D polytope Q in tx = 0.
    //   Its inradius: minimise max(c u0 + R k |a|, -c u0 + R k |b|) over unit (u0, a, b) with
    //   k = cos(pi/m) (the m-gon's worst support); the optimum has a = 0 and gives
    //   1/d_Q^2 = 1/c^2 + 4/(R k)^2 = (1 + mu^2)(1 + 2/(mu^2 k^2)).
    //   The torsional generators +-gamma e_tx make the hull a bipyramid over Q, whose facets
    //   through a facet of Q at distance d have distance 1/sqrt(1/d^2 + 1/gamma^2). So
    //   epsilon = 1 / sqrt((1 + mu^2)(1 + 2/(mu^2 k^2)) + 1/gamma^2).
    void epsilonMatchesClosedFormAndBruteForce() {
        const double r = 0.05, mu = 0.5, tau = kSoftFingerPadRadius * mu;
        const int m = 8;
        const std::vector<Vec3> p = {Vec3(-r, 0, 0), Vec3(r, 0, 0)};
        const std::vector<Vec3> n = {Vec3(1, 0, 0), Vec3(-1, 0, 0)};
        const auto w = softFingerWrenches(p, n, mu, m, Vec3::Zero(), r, tau);
        const double k = std::cos(kPi / m), gamma = tau / r;
        const double expected =
            1.0 / std::sqrt((1 + mu * mu) * (1 + 2 / (mu * mu * k * k)) + 1 / (gamma * gamma));
        const double eps = epsilonQuality(w);
        QVERIFY2(std::abs(eps - expected) < 1e-9,
                 qPrintable(QString("eps %1 expected %2").arg(eps).arg(expected)));
        QVERIFY(std::abs(bruteForceInradius(w) - expected) < 1e-9);

        // Without torsion limits (huge gamma) the value tends to d_Q.
        const auto w2 = softFingerWrenches(p, n, mu, m, Vec3::Zero(), r, 1e6);
        const double dQ = 1.0 / std::sqrt((1 + mu * mu) * (1 + 2 / (mu * mu * k * k)));
        QVERIFY(std::abs(epsilonQuality(w2) - dQ) < 1e-6);

        // rho != 1 (no closed form here): epsilon agrees with the brute-force enumeration.
        for (double L : {0.5 * r, 2.0 * r, 4.0 * r}) {
            const auto wl = softFingerWrenches(p, n, mu, m, Vec3::Zero(), L, tau);
            const double a = epsilonQuality(wl), b = bruteForceInradius(wl);
            QVERIFY2(a > 0 && std::abs(a - b) < 1e-9,
                     qPrintable(QString("L %1: epsilon %2 brute %3").arg(L).arg(a).arg(b)));
        }
        // An off-centre, tilted grasp: still the same answer both ways.
        const std::vector<Vec3> p3 = {Vec3(-r, 0.01, 0.004), Vec3(r, 0.012, 0.0)};
        const std::vector<Vec3> n3 = {rotZ(Vec3(1, 0, 0), 8), rotZ(Vec3(-1, 0, 0), -5)};
        const auto w3 = softFingerWrenches(p3, n3, mu, 6, Vec3(0.001, 0, 0), r, tau);
        QVERIFY(std::abs(epsilonQuality(w3) - bruteForceInradius(w3)) < 1e-9);
    }

    // Scaling the whole grasp (positions, COM, characteristic length and the torsional moment,
    // which is a length) by k leaves every wrench, hence epsilon, unchanged; scaling L alone
    // changes it (torques shrink as L grows, here lowering the torsion-limited epsilon).
    void epsilonScalesWithCharacteristicLength() {
        const double mu = 0.5;
        const std::vector<Vec3> p = {Vec3(-0.03, 0.002, 0), Vec3(0.03, 0, 0.001)};
        const std::vector<Vec3> n = {Vec3(1, 0, 0), rotZ(Vec3(-1, 0, 0), 4)};
        const Vec3 com(0.001, 0.002, -0.001);
        const double e1 = epsilonQuality(softFingerWrenches(p, n, mu, 8, com, 0.04, 0.005));
        for (double k : {0.1, 3.0, 10.0}) {
            const std::vector<Vec3> pk = {k * p[0], k * p[1]};
            const double ek =
                epsilonQuality(softFingerWrenches(pk, n, mu, 8, k * com, k * 0.04, k * 0.005));
            QVERIFY(std::abs(ek - e1) < 1e-9);
        }
        // Torsion-limited regime (gamma = tau / L small): epsilon ~ gamma = tau / L, so doubling
        // L about halves epsilon.
        const double a = epsilonQuality(softFingerWrenches(p, n, mu, 8, com, 0.04, 0.0005));
        const double b = epsilonQuality(softFingerWrenches(p, n, mu, 8, com, 0.08, 0.0005));
        QVERIFY(a > 0 && b > 0);
        QVERIFY(std::abs(a / b - 2.0) < 0.02);
    }

    // The LP force-closure test against Qhull's hull ("epsilonQualityHull > 0") on random wrench
    // sets: identical answers except when Qhull's epsilon is within the documented band
    // (0, 2 kForceClosureTolerance s]; the margin within [epsilon, 6 epsilon]; no Qhull fallback
    // on any grasp-like family.
    void forceClosureLpMatchesHull() {
        Rng rng(20261213);
        const int perFamily = 120;
        for (const WrenchFamily& fam : hardFingerFamilies()) {
            int yes = 0, no = 0, band = 0, fallbacks = 0;
            for (int i = 0; i < perFamily; ++i) {
                const std::vector<Wrench> w = fam.make(rng);
                const double s = largestNorm(w), tol = kForceClosureTolerance * s;
                const double eps = epsilonQualityHull(w);
                bool hull1 = false, hull2 = false;
                const bool fc = wrenchForceClosure(w, &hull1);
                const double margin = forceClosureMargin(w, &hull2);
                fallbacks += hull1 || hull2;
                const QString where = QString("%1 #%2: qhull eps %3, lp %4, margin %5")
                                          .arg(QString::fromStdString(fam.name))
                                          .arg(i)
                                          .arg(eps, 0, 'g', 17)
                                          .arg(fc)
                                          .arg(margin, 0, 'g', 17);
                if (eps > 0 && eps <= 2 * tol) {
                    ++band;
                    continue;
                }
                QVERIFY2(fc == (eps > 0), qPrintable(where));
                (fc ? yes : no)++;
                if (eps > 0) {
                    QVERIFY2(margin >= eps * (1 - 1e-9) && margin <= 6 * eps * (1 + 1e-9),
                             qPrintable(where));
                    QVERIFY2(margin > tol, qPrintable(where));
                } else {
                    QVERIFY2(margin <= tol, qPrintable(where));
                }
            }
            if (fam.grasp)
                QVERIFY2(fallbacks == 0, qPrintable(QString::fromStdString(fam.name)));
            qInfo("%-50s closure %3d, none %3d, in the band %2d, Qhull fallbacks %d",
                  fam.name.c_str(), yes, no, band, fallbacks);
        }
    }

    // Wrench sets with known answers: a regular simplex (margin = circumradius, epsilon = 1/6 of
    // it), a cross-polytope shifted towards one facet (epsilon = (a - t) / sqrt 6), the grasps of
    // the tests below, and degenerate inputs.
    void forceClosureKnownAnswers() {
        // The simplex of the LP's own directions: recover them as the hull of the 7 points
        // a v_j, whose epsilon is a / 6 and whose margin is a (the simplex itself).
        const double a = 0.7;
        Wrench v0 = Wrench::Zero();
        std::vector<Wrench> simplex;
        {
            // Regular 6-simplex inscribed in the sphere of radius a, any orientation.
            std::vector<Wrench> p(7);
            for (int k = 0; k < 6; ++k)
                p[std::size_t(k)] = Wrench::Unit(k);
            p[6] = Wrench::Constant((1.0 - std::sqrt(7.0)) / 6.0);
            Wrench g = Wrench::Zero();
            for (const Wrench& x : p)
                g += x / 7.0;
            for (Wrench& x : p)
                simplex.push_back(a * (x - g).normalized());
            v0 = simplex[0] / a; // unit
        }
        QVERIFY(std::abs(epsilonQualityHull(simplex) - a / 6) < 1e-12);
        QVERIFY(std::abs(epsilonQuality(simplex) - a / 6) < 1e-12);
        QVERIFY(std::abs(forceClosureMargin(simplex) - a) < 1e-9);
        QVERIFY(wrenchForceClosure(simplex));
        // Shifted along v0: relative to the simplex the origin moves to -0.1 a v0, towards the
        // facet opposite v0 (at a / 6 along -v0), so epsilon = a / 6 - 0.1 a; at -0.3 a v0 it is
        // outside.
        std::vector<Wrench> out = simplex;
        for (Wrench& x : out)
            x += 0.1 * a * v0;
        QVERIFY(wrenchForceClosure(out));
        QVERIFY(std::abs(epsilonQuality(out) - a * (1.0 / 6 - 0.1)) < 1e-12);
        for (Wrench& x : out)
            x += 0.2 * a * v0;
        QVERIFY(!wrenchForceClosure(out));
        QCOMPARE(forceClosureMargin(out), 0.0);
        QCOMPARE(epsilonQuality(out), 0.0);

        // Cross-polytope {|x|_1 <= c} shifted by t e_1: epsilon (c - t) / sqrt 6 for t < c.
        const double c = 0.5;
        for (double t : {0.0, 0.3, 0.49, 0.4999999, 0.5, 0.5000001, 0.8}) {
            std::vector<Wrench> w;
            for (int k = 0; k < 6; ++k)
                for (double sgn : {1.0, -1.0})
                    w.push_back(sgn * c * Wrench::Unit(k) + t * Wrench::Unit(0));
            const double expected = t < c ? (c - t) / std::sqrt(6.0) : 0.0;
            QVERIFY2(std::abs(epsilonQualityHull(w) - expected) < 1e-12,
                     qPrintable(QString::number(t)));
            QVERIFY2(std::abs(epsilonQuality(w) - expected) < 1e-12,
                     qPrintable(QString::number(t)));
            QCOMPARE(wrenchForceClosure(w), t < c);
            const double m = forceClosureMargin(w);
            QVERIFY(m >= expected * (1 - 1e-9) && m <= 6 * expected + 1e-12);
        }

        // Three contacts at 120 deg on a great circle: closure with friction, not without; at
        // mu 0.5 an in-plane normal tilt of 0.8 atan(mu) keeps it, 1.05 atan(mu) loses it.
        const double mu = 0.5;
        ContactSet g = greatCircle(0.0);
        QVERIFY(wrenchForceClosure(contactWrenches(g.p, g.n, mu, 8, Vec3::Zero(), 0.03)));
        QVERIFY(!wrenchForceClosure(contactWrenches(g.p, g.n, 0.0, 8, Vec3::Zero(), 0.03)));
        g = greatCircle(0.8 * std::atan(mu));
        QVERIFY(wrenchForceClosure(contactWrenches(g.p, g.n, mu, 8, Vec3::Zero(), 0.03)));
        g = greatCircle(1.05 * std::atan(mu));
        QVERIFY(!wrenchForceClosure(contactWrenches(g.p, g.n, mu, 8, Vec3::Zero(), 0.03)));
        // An antipodal pair plus a third contact: with friction at the third, force closure;
        // frictionless there, the pair still balances (the origin is in the hull) but the third
        // finger's single wrench resists torque about the pair's axis in one sense only, so the
        // origin is on the boundary: not force closure, for the LP and for Qhull alike.
        {
            const std::vector<Vec3> p = {Vec3(-0.03, 0, 0), Vec3(0.03, 0, 0), Vec3(0, 0.03, 0)};
            const std::vector<Vec3> n = {Vec3::UnitX(), -Vec3::UnitX(), -Vec3::UnitY()};
            const Vec3 com(0, 0, 0.001);
            QVERIFY(wrenchForceClosure(contactWrenches(p, n, mu, 8, com, 0.03)));
            auto w = contactWrenches({p[0], p[1]}, {n[0], n[1]}, mu, 8, com, 0.03);
            for (const Wrench& x : contactWrenches({p[2]}, {n[2]}, 0.0, 8, com, 0.03))
                w.push_back(x);
            QCOMPARE(epsilonQualityHull(w), 0.0);
            QCOMPARE(epsilonQuality(w), 0.0);
            QVERIFY(!wrenchForceClosure(w));
            QCOMPARE(forceClosureMargin(w), 0.0);
        }
        // Three contacts on one face pushing the same way: the origin is outside.
        {
            std::vector<Vec3> p, n;
            for (int k = 0; k < 3; ++k) {
                const double t = 2 * kPi * k / 3;
                p.push_back(Vec3(0.02 * std::cos(t), 0.02 * std::sin(t), 0.05));
                n.push_back(-Vec3::UnitZ());
            }
            QVERIFY(!wrenchForceClosure(contactWrenches(p, n, mu, 8, Vec3::Zero(), 0.05)));
        }
        // Two point contacts never (the hull is flat), whatever the friction.
        QVERIFY(!wrenchForceClosure(contactWrenches({Vec3(-0.03, 0, 0), Vec3(0.03, 0, 0)},
                                                    {Vec3::UnitX(), -Vec3::UnitX()}, 2.0, 8,
                                                    Vec3::Zero(), 0.03)));
        // Degenerate inputs: fewer than 7 wrenches, zeros, NaN.
        QVERIFY(!wrenchForceClosure({}));
        QVERIFY(!wrenchForceClosure(std::vector<Wrench>(simplex.begin(), simplex.begin() + 6)));
        QVERIFY(!wrenchForceClosure(std::vector<Wrench>(10, Wrench::Zero())));
        std::vector<Wrench> bad = simplex;
        bad[2][3] = std::nan("");
        QVERIFY(!wrenchForceClosure(bad));
        QCOMPARE(forceClosureMargin(bad), 0.0);
        // The point-contact test routes three contacts to the LP, two to the closed form.
        QVERIFY(pointContactForceClosure(greatCircle(0.0).p, greatCircle(0.0).n, mu, 8,
                                         Vec3::Zero(), 0.03));
        QVERIFY(pointContactForceClosure({Vec3(-0.03, 0, 0), Vec3(0.03, 0, 0)},
                                         {Vec3::UnitX(), -Vec3::UnitX()}, mu, 8, Vec3::Zero(),
                                         0.03));
    }

    // The nearest-facet epsilon against Qhull's full hull: the same value up to round-off, and
    // Qhull never needed on grasp wrenches.
    void epsilonMatchesHull() {
        Rng rng(777);
        for (const WrenchFamily& fam : softFingerFamilies()) {
            int positive = 0, fallbacks = 0;
            double worst = 0;
            for (int i = 0; i < 120; ++i) {
                const std::vector<Wrench> w = fam.make(rng);
                const double ref = epsilonQualityHull(w);
                bool hull = false;
                const double eps = epsilonQuality(w, &hull);
                fallbacks += hull;
                positive += ref > 0;
                const double err = std::abs(eps - ref);
                worst = std::max(worst, err / largestNorm(w));
                QVERIFY2(err <= 1e-12 * largestNorm(w),
                         qPrintable(QString("%1 #%2: qhull %3, nearest facet %4")
                                        .arg(QString::fromStdString(fam.name))
                                        .arg(i)
                                        .arg(ref, 0, 'g', 17)
                                        .arg(eps, 0, 'g', 17)));
            }
            QVERIFY2(fallbacks == 0, qPrintable(QString::fromStdString(fam.name)));
            qInfo("%-50s epsilon > 0: %3d of 120, largest difference %.1e (relative)",
                  fam.name.c_str(), positive, worst);
        }
    }

    void twoContactClosedForms() {
        const Vec3 p1(0, 0, 0), p2(0.05, 0, 0);
        // inward normals at 10 and 20 degrees from the axis
        const Vec3 n1 = rotZ(Vec3(1, 0, 0), 10), n2 = rotZ(Vec3(-1, 0, 0), 20);
        QVERIFY(std::abs(twoContactMinFriction(p1, n1, p2, n2) - std::tan(degToRad(20))) < 1e-12);
        QVERIFY(twoContactForceClosure(p1, n1, p2, n2, std::tan(degToRad(20)) + 1e-9));
        QVERIFY(!twoContactForceClosure(p1, n1, p2, n2, std::tan(degToRad(19.9))));
        // Expand: both inward normals point away from the other contact.
        QVERIFY(twoContactForceClosure(p1, -n1, p2, -n2, 0.5));
        // Both pushing the same way: never closure, infinite min friction.
        QVERIFY(!twoContactForceClosure(p1, n1, p2, -n2, 5.0));
        QVERIFY(std::isinf(twoContactMinFriction(p1, n1, p2, -n2)));
        QVERIFY(std::isinf(twoContactMinFriction(p1, n1, p1, n2))); // coincident contacts
    }

    void registryMatchesTheOptions() {
        // Every registered metric is a choice of metrics.enabled (and vice versa, in order),
        // with a definition, a range and at least one gripper type that exists.
        const OptionSpec* enabled = findOption("metrics.enabled");
        QVERIFY(enabled);
        const auto& reg = metricRegistry();
        QCOMPARE(reg.size(), enabled->choices.size());
        const auto types = gripperTypes();
        for (std::size_t i = 0; i < reg.size(); ++i) {
            const MetricInfo info = reg[i]->info();
            QCOMPARE(info.name, enabled->choices[i]);
            QVERIFY(!info.definition.empty());
            QVERIFY(info.min < info.max);
            QVERIFY(!info.grippers.empty());
            for (const auto& g : info.grippers)
                QVERIFY2(std::find(types.begin(), types.end(), g) != types.end(), g.c_str());
            QCOMPARE(findMetric(info.name), reg[i].get());
        }
        // The default list enables every metric but simulated_success (physics trials, by far
        // the slowest, are opt-in: Options.def); the parallel-jaw ones are among them.
        std::vector<std::string> defaults;
        for (const std::string& m : enabled->choices)
            if (m != "simulated_success")
                defaults.push_back(m);
        QCOMPARE(Config().metrics.enabled, defaults);
        QVERIFY(findMetric("no_such_metric") == nullptr);
        QVERIFY(!findMetric("min_friction")->info().higherIsBetter);
        QVERIFY(!findMetric("com_distance")->info().higherIsBetter);
        QCOMPARE(findMetric("com_distance")->info().unit, std::string("m"));
    }

    void metricsOnConstructedGrasps() {
        const PreparedMesh mesh = preparedSphere(0.05);
        const RayScene scene(mesh.mesh);
        Config cfg;
        const MetricContext ctx{mesh, scene, cfg, 42};
        const double L = mesh.mass.characteristicLength;
        QVERIFY(std::abs(L - 0.05) < 1e-3);
        const Vec3 com = mesh.mass.com;
        QVERIFY(com.norm() < 1e-6);

        // Antipodal through the COM at distance L: the closed form above with rho = 1.
        const GraspCandidate g = pairCandidate(com - L * Vec3::UnitX(), -Vec3::UnitX(),
                                               com + L * Vec3::UnitX(), Vec3::UnitX());
        const double mu = cfg.gripper.parallel_jaw.friction, k = std::cos(kPi / 8);
        const double gamma = kSoftFingerPadRadius * mu / L;
        const double expected =
            1.0 / std::sqrt((1 + mu * mu) * (1 + 2 / (mu * mu * k * k)) + 1 / (gamma * gamma));
        QVERIFY(std::abs(findMetric("epsilon")->evaluate(g, ctx) - expected) < 1e-9);
        QCOMPARE(findMetric("force_closure")->evaluate(g, ctx), 1.0);
        QVERIFY(findMetric("min_friction")->evaluate(g, ctx) < 1e-12);
        QVERIFY(findMetric("com_distance")->evaluate(g, ctx) < 1e-9);

        // Axis outside the friction cones: normals at 45 degrees with mu = 0.5 (atan 0.5 = 26.6).
        const GraspCandidate bad = pairCandidate(Vec3(-L, 0, 0), rotZ(-Vec3::UnitX(), 45),
                                                 Vec3(L, 0, 0), rotZ(Vec3::UnitX(), -45));
        QCOMPARE(findMetric("force_closure")->evaluate(bad, ctx), 0.0);
        QCOMPARE(findMetric("epsilon")->evaluate(bad, ctx), 0.0);
        QVERIFY(std::abs(findMetric("min_friction")->evaluate(bad, ctx) - 1.0) < 1e-9);

        // min_friction = tan of the larger axis angle (outward normals here).
        const GraspCandidate tilt = pairCandidate(Vec3(-0.02, 0, 0), rotZ(-Vec3::UnitX(), 12),
                                                  Vec3(0.02, 0, 0), rotZ(Vec3::UnitX(), 7));
        QVERIFY(std::abs(findMetric("min_friction")->evaluate(tilt, ctx) - std::tan(degToRad(12))) <
                1e-12);

        // com_distance: a shifted parallel axis is at exactly the shift.
        const GraspCandidate shifted = pairCandidate(Vec3(-0.04, 0.013, 0), -Vec3::UnitX(),
                                                     Vec3(0.04, 0.013, 0), Vec3::UnitX());
        QVERIFY(std::abs(findMetric("com_distance")->evaluate(shifted, ctx) - 0.013) < 1e-6);
        // ... and a skew one at the distance from the COM to the line (0, 0.01, 0) + t (1, 1, 0).
        const GraspCandidate skew =
            pairCandidate(Vec3(0, 0.01, 0), Vec3(-1, -1, 0), Vec3(0.02, 0.03, 0), Vec3(1, 1, 0));
        QVERIFY(std::abs(findMetric("com_distance")->evaluate(skew, ctx) - 0.01 / std::sqrt(2.0)) <
                1e-6);
    }

    void robustForceClosure() {
        const PreparedMesh mesh = preparedSphere(0.05);
        const RayScene scene(mesh.mesh);
        const GraspCandidate g =
            pairCandidate(Vec3(-0.05, 0, 0), -Vec3::UnitX(), Vec3(0.05, 0, 0), Vec3::UnitX(), 3);
        const Metric* m = findMetric("robust_force_closure");
        Config tiny;
        tiny.metrics.robust_force_closure.position_sigma = 1e-5;
        tiny.metrics.robust_force_closure.normal_sigma = 0.1;
        tiny.metrics.robust_force_closure.friction_sigma = 0.001;
        tiny.metrics.robust_force_closure.samples = 200;
        QCOMPARE(m->evaluate(g, MetricContext{mesh, scene, tiny, 7}), 1.0);

        Config big = tiny;
        big.metrics.robust_force_closure.position_sigma = 0.01;
        big.metrics.robust_force_closure.normal_sigma = 30;
        big.metrics.robust_force_closure.friction_sigma = 0.3;
        const double v = m->evaluate(g, MetricContext{mesh, scene, big, 7});
        QVERIFY2(v > 0.05 && v < 0.95, qPrintable(QString::number(v)));
        // Deterministic for a seed (and a multiple of 1/samples).
        QCOMPARE(m->evaluate(g, MetricContext{mesh, scene, big, 7}), v);
        QVERIFY(std::abs(v * 200 - std::round(v * 200)) < 1e-9);
        // Another seed (or another candidate id) draws other perturbations.
        bool differs = false;
        for (std::uint64_t s = 8; s < 16 && !differs; ++s)
            differs = m->evaluate(g, MetricContext{mesh, scene, big, s}) != v;
        QVERIFY(differs);
        // The default sigmas keep a perfect antipodal grasp mostly in closure; a grasp at the
        // friction limit loses about half of its perturbations.
        Config def;
        QVERIFY(m->evaluate(g, MetricContext{mesh, scene, def, 1}) >= 0.9);
        const double lim = std::atan(0.5) * 180 / kPi;
        const GraspCandidate edge = pairCandidate(Vec3(-0.05, 0, 0), rotZ(-Vec3::UnitX(), lim),
                                                  Vec3(0.05, 0, 0), rotZ(Vec3::UnitX(), -lim));
        const double ve = m->evaluate(edge, MetricContext{mesh, scene, def, 1});
        QVERIFY2(ve < 0.8, qPrintable(QString::number(ve)));
    }

    void evaluateMetricsIsDeterministic() {
        const PreparedMesh mesh = preparedSphere(0.05);
        const RayScene scene(mesh.mesh);
        Config cfg;
        std::vector<GraspCandidate> base;
        for (int i = 0; i < 60; ++i) {
            const double a = 0.1 * i;
            const Vec3 dir(std::cos(a), std::sin(a), 0.3 * std::sin(3 * a));
            const Vec3 u = dir.normalized();
            base.push_back(pairCandidate(-0.05 * u, rotZ(-u, (i % 7) * 3.0), 0.05 * u,
                                         rotZ(u, -(i % 5) * 4.0), i));
        }
        const MetricContext ctx{mesh, scene, cfg, 99};
        auto run = [&](int threads) {
            std::vector<GraspCandidate> c = base;
            tbb::task_arena arena(threads);
            arena.execute([&] { evaluateMetrics(c, "parallel_jaw", ctx); });
            return c;
        };
        const auto a = run(1), b = run(2);
        for (std::size_t i = 0; i < a.size(); ++i) {
            QCOMPARE(a[i].metrics.size(), std::size_t(5));
            QVERIFY(a[i].metrics == b[i].metrics);
            QCOMPARE(a[i].metrics.at("force_closure"),
                     findMetric("force_closure")->evaluate(a[i], ctx));
        }
        // Only the enabled metrics that apply to the gripper.
        Config two;
        two.metrics.enabled = {"com_distance", "epsilon"};
        std::vector<GraspCandidate> c = base;
        evaluateMetrics(c, "parallel_jaw", MetricContext{mesh, scene, two, 99});
        QCOMPARE(c[0].metrics.size(), std::size_t(2));
        std::vector<GraspCandidate> v = base;
        evaluateMetrics(v, "vacuum", MetricContext{mesh, scene, two, 99});
        QCOMPARE(v[0].metrics.size(), std::size_t(1)); // com_distance only
        QVERIFY(v[0].metrics.count("com_distance"));
        // Unknown names are a config error naming the metric.
        Config wrong;
        wrong.metrics.enabled = {"nope"};
        bool threw = false;
        try {
            evaluateMetrics(c, "parallel_jaw", MetricContext{mesh, scene, wrong, 99});
        } catch (const ConfigError& e) {
            threw = QString(e.what()).contains("nope");
        }
        QVERIFY(threw);
        // Cancellation is honoured.
        std::atomic<bool> flag{true};
        TaskContext task;
        task.cancelFlag = &flag;
        bool cancelled = false;
        try {
            evaluateMetrics(c, "parallel_jaw", ctx, task);
        } catch (const Cancelled&) {
            cancelled = true;
        }
        QVERIFY(cancelled);
    }
};

QTEST_APPLESS_MAIN(TestMetrics)
#include "test_metrics.moc"
