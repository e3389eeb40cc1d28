// The dense simplex LP behind the hull-free force-closure test (core/grasp/internal/ClosureLp.h),
// tested alone on wrench sets whose answers are known in closed form: scaled copies of the fixed
// simplex, the cross-polytope, shifted and flat sets.
#include "core/grasp/internal/ClosureLp.h"

#include <QTest>

#include <cmath>

using namespace gf;
using namespace gf::wrench;

namespace {

std::vector<Wrench> scaledSimplex(double c, const Wrench& shift = Wrench::Zero()) {
    std::vector<Wrench> w;
    for (const Wrench& v : simplexVertices())
        w.push_back(c * v + shift);
    return w;
}

std::vector<Wrench> crossPolytope(double c) {
    std::vector<Wrench> w;
    for (int k = 0; k < kDim; ++k) {
        w.push_back(c * Wrench::Unit(k));
        w.push_back(-c * Wrench::Unit(k));
    }
    return w;
}

/// The exact margin: every ray from the phase-1 basis, run to optimality.
double exactMargin(ClosureLp& lp) {
    double m = kInf;
    for (int j = 0; j < kRows; ++j) {
        double r = -1;
        if (lp.ray(j, kInf, r) != ClosureLp::Ray::AtMost)
            return -1;
        m = std::min(m, r);
    }
    return m;
}

} // namespace

class TestClosureLp : public QObject {
    Q_OBJECT

private slots:
    void simplexVerticesAreRegular() {
        const auto& v = simplexVertices();
        Wrench sum = Wrench::Zero();
        for (int i = 0; i < kRows; ++i) {
            QVERIFY(std::abs(v[std::size_t(i)].norm() - 1.0) < 1e-14);
            sum += v[std::size_t(i)];
            for (int j = i + 1; j < kRows; ++j) // all pairwise distances equal
                QVERIFY(std::abs((v[std::size_t(i)] - v[std::size_t(j)]).norm() -
                                 std::sqrt(2.0 + 2.0 / 6.0)) < 1e-12);
        }
        QVERIFY(sum.norm() < 1e-14);
    }

    /// conv(c S) holds r S exactly up to r = c: every ray meets its own vertex.
    void scaledSimplexMarginIsItsScale() {
        for (double c : {1e-3, 0.25, 1.0, 40.0}) {
            ClosureLp lp;
            lp.reset(scaledSimplex(c));
            QCOMPARE(lp.scale(), c);
            QCOMPARE(int(lp.phase1(0.0)), int(ClosureLp::Origin::Inside));
            double m = 0;
            QVERIFY(lp.simplexMargin(m));
            QVERIFY2(std::abs(m - 1.0) < 1e-9, qPrintable(QString::number(m))); // scaled units
            QVERIFY(std::abs(exactMargin(lp) - 1.0) < 1e-9);
        }
    }

    /// Cross-polytope {+-c e_k}: the ray t v leaves it at t = c / |v|_1.
    void crossPolytopeRays() {
        ClosureLp lp;
        lp.reset(crossPolytope(2.0));
        QCOMPARE(int(lp.phase1(0.0)), int(ClosureLp::Origin::Inside));
        double expected = kInf;
        for (int j = 0; j < kRows; ++j) {
            const Wrench& v = simplexVertices()[std::size_t(j)];
            double r = -1;
            QCOMPARE(int(lp.ray(j, kInf, r)), int(ClosureLp::Ray::AtMost));
            const double want = 1.0 / v.lpNorm<1>(); // scaled: c = 1
            QVERIFY2(std::abs(r - want) < 1e-9, qPrintable(QString("%1 vs %2").arg(r).arg(want)));
            expected = std::min(expected, want);
        }
        QVERIFY(std::abs(exactMargin(lp) - expected) < 1e-9);
    }

    /// A ray with a finite stop decides: Above when the margin exceeds it, AtMost otherwise.
    void raysStopAtTheThreshold() {
        ClosureLp lp;
        lp.reset(scaledSimplex(1.0));
        QCOMPARE(int(lp.phase1(0.0)), int(ClosureLp::Origin::Inside));
        double r = 0;
        QCOMPARE(int(lp.ray(0, 0.5, r)), int(ClosureLp::Ray::Above));
        QVERIFY(r > 0.5 && r <= 1.0 + 1e-9);
        QCOMPARE(int(lp.ray(0, 1.5, r)), int(ClosureLp::Ray::AtMost));
        QVERIFY(std::abs(r - 1.0) < 1e-9);
    }

    /// The origin outside (the simplex shifted by more than its inradius 1/6) or on a flat
    /// (5-D) set: NotInside, with a checked hyperplane.
    void originOutsideOrFlat() {
        ClosureLp lp;
        lp.reset(scaledSimplex(1.0, Wrench::Constant(0.5)));
        QCOMPARE(int(lp.phase1(0.0)), int(ClosureLp::Origin::NotInside));

        std::vector<Wrench> flat = crossPolytope(1.0);
        for (Wrench& w : flat)
            w[5] = 0; // every wrench in the hyperplane x6 = 0
        lp.reset(flat);
        QCOMPARE(int(lp.phase1(0.0)), int(ClosureLp::Origin::NotInside));
    }

    /// Shifting the simplex towards a facet shrinks the margin linearly until the origin leaves:
    /// the shift by s along a facet normal moves that facet (at distance 1/6) to 1/6 - s.
    void marginShrinksWithShift() {
        const auto& v = simplexVertices();
        const Wrench n = -v[0]; // the facet opposite v_0 has outward normal -v_0
        double last = kInf;
        for (double s : {0.0, 0.05, 0.1, 0.15}) {
            ClosureLp lp;
            lp.reset(scaledSimplex(1.0, -s * n));
            QCOMPARE(int(lp.phase1(0.0)), int(ClosureLp::Origin::Inside));
            const double m = exactMargin(lp) * lp.scale();
            QVERIFY(m > 0 && m < last);
            last = m;
        }
        ClosureLp lp;
        lp.reset(scaledSimplex(1.0, -0.2 * n)); // beyond the inradius 1/6: outside
        QCOMPARE(int(lp.phase1(0.0)), int(ClosureLp::Origin::NotInside));
    }
};

QTEST_APPLESS_MAIN(TestClosureLp)
#include "test_closure_lp.moc"
