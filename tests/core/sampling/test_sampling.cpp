// Surface sampling (docs/DESIGN.md 3.2): random, Poisson-disk (sample elimination) and curvature
// importance sampling on analytic shapes with known answers.
#include "core/common/Error.h"
#include "core/mesh/Mesh.h"
#include "core/mesh/Primitives.h"
#include "core/sampling/Sampler.h"

// TBB before Qt: Qt's `emit` macro breaks tbb/profiling.h.
#include <tbb/task_arena.h>

#include <QtTest>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>

using namespace gf;

namespace {

/// Primitives go through the real prepare stage, so normals and curvature are the pipeline's.
PreparedMesh prepared(TriMesh m) {
    return prepareMesh(std::move(m), PrepareOptions{}, "test");
}

Config::sampling_t cfgFor(const std::string& method, int count) {
    Config::sampling_t c;
    c.method = method;
    c.count = count;
    return c;
}

bool identical(const SampleSet& a, const SampleSet& b) {
    if (a.samples.size() != b.samples.size())
        return false;
    for (std::size_t i = 0; i < a.samples.size(); ++i) {
        const auto &x = a.samples[i], &y = b.samples[i];
        if (x.position != y.position || x.normal != y.normal || x.face != y.face ||
            x.curvature != y.curvature)
            return false;
    }
    return a.minSpacing == b.minSpacing && a.meanNearest == b.meanNearest &&
           a.poissonRadius == b.poissonRadius;
}

/// Barycentric coordinates of p in its face, and the distance of p from the face plane.
void onFace(const TriMesh& m, const SurfaceSample& s, double& minBary, double& planeDist) {
    const Face& f = m.faces[std::size_t(s.face)];
    const Vec3 a = m.vertices[std::size_t(f[0])], b = m.vertices[std::size_t(f[1])],
               c = m.vertices[std::size_t(f[2])];
    const Vec3 n = (b - a).cross(c - a);
    const double n2 = n.squaredNorm();
    const Vec3 d = s.position - a;
    planeDist = std::abs(d.dot(n)) / std::sqrt(n2);
    const double l1 = (d.cross(c - a)).dot(n) / n2;   // weight of b
    const double l2 = ((b - a).cross(d)).dot(n) / n2; // weight of c
    minBary = std::min({1.0 - l1 - l2, l1, l2});
}

/// Closed cylinder along z whose caps are split into `capRings` concentric rings (outward).
TriMesh cappedCylinder(double R, double H, int seg, int rings, int capRings) {
    TriMesh m;
    auto add = [&](const Vec3& p) {
        m.vertices.push_back(p);
        return int(m.vertices.size()) - 1;
    };
    auto circle = [&](double rad, double z) {
        std::vector<int> idx(std::size_t(seg), 0);
        for (int s = 0; s < seg; ++s) {
            const double a = 2 * kPi * s / seg;
            idx[std::size_t(s)] = add(Vec3(rad * std::cos(a), rad * std::sin(a), z));
        }
        return idx;
    };
    std::vector<std::vector<int>> side;
    for (int r = 0; r <= rings; ++r)
        side.push_back(circle(R, -H / 2 + H * r / rings));
    auto at = [&](const std::vector<int>& c, int s) { return c[std::size_t(s % seg)]; };
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < seg; ++s) {
            m.faces.push_back({at(side[r], s), at(side[r], s + 1), at(side[r + 1], s + 1)});
            m.faces.push_back({at(side[r], s), at(side[r + 1], s + 1), at(side[r + 1], s)});
        }
    for (int top = 0; top < 2; ++top) {
        const double z = top ? H / 2 : -H / 2;
        std::vector<std::vector<int>> ring;
        for (int k = 1; k < capRings; ++k)
            ring.push_back(circle(R * k / capRings, z));
        ring.push_back(top ? side.back() : side.front());
        const int c = add(Vec3(0, 0, z));
        auto tri = [&](int a, int b, int d) {
            if (top)
                m.faces.push_back({a, b, d});
            else
                m.faces.push_back({a, d, b});
        };
        for (int s = 0; s < seg; ++s)
            tri(c, at(ring[0], s), at(ring[0], s + 1));
        for (std::size_t k = 0; k + 1 < ring.size(); ++k)
            for (int s = 0; s < seg; ++s) {
                tri(at(ring[k], s), at(ring[k + 1], s), at(ring[k + 1], s + 1));
                tri(at(ring[k], s), at(ring[k + 1], s + 1), at(ring[k], s + 1));
            }
    }
    m.updateDerived();
    return m;
}

double coefficientOfVariation(const std::vector<double>& v) {
    double mean = 0;
    for (double x : v)
        mean += x;
    mean /= double(v.size());
    double var = 0;
    for (double x : v)
        var += (x - mean) * (x - mean);
    var /= double(v.size() - 1);
    return std::sqrt(var) / mean;
}

/// Index of the box face a point lies on (0..5 = +x,-x,+y,-y,+z,-z) from its face normal.
int boxSide(const Vec3& n) {
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    return 2 * axis + (n[axis] > 0 ? 0 : 1);
}

} // namespace

class TestSampling : public QObject {
    Q_OBJECT

private slots:
    void randomAndPoissonLieOnSphere();
    void samplesLieOnBoxFaces();
    void sameSeedSameSamples();
    void independentOfThreadCount();
    void poissonSpacing();
    void spacingStatsMatchesBruteForce();
    void randomIsAreaUniform();
    void randomNearestNeighbourMatchesPoissonProcess();
    void curvatureHighPrefersCubeEdges();
    void curvatureLowPrefersCylinderCaps();
    void curvatureStrengthZeroIsUniform();
    void curvatureValuesOnSphere();
    void interpolatedNormals();
    void errors();
    void progressAndCancel();
    void timings();
};

void TestSampling::randomAndPoissonLieOnSphere() {
    const double r = 0.05;
    const PreparedMesh pm = prepared(primitives::sphere(r, 3));
    // A point inside a triangle is at least as far from the centre as the triangle's plane.
    double minPlane = r;
    for (std::size_t f = 0; f < pm.mesh.faces.size(); ++f)
        minPlane = std::min(minPlane, std::abs(pm.mesh.faceNormals[f].dot(
                                          pm.mesh.vertices[std::size_t(pm.mesh.faces[f][0])])));
    QVERIFY(minPlane > 0.99 * r);
    for (const char* method : {"random", "poisson", "curvature"}) {
        const SampleSet s = sampleSurface(pm, cfgFor(method, 1000), 42);
        QCOMPARE(s.samples.size(), std::size_t(1000));
        QCOMPARE(s.method, std::string(method));
        QVERIFY(s.seconds >= 0);
        for (const auto& p : s.samples) {
            QVERIFY(p.face >= 0 && p.face < int(pm.mesh.faces.size()));
            double minBary, planeDist;
            onFace(pm.mesh, p, minBary, planeDist);
            QVERIFY2(minBary > -1e-12, method);
            QVERIFY(planeDist < 1e-15);
            const double d = p.position.norm();
            QVERIFY(d <= r * (1 + 1e-12) && d >= minPlane * (1 - 1e-12));
            QVERIFY(std::abs(p.normal.norm() - 1) < 1e-12);
            QVERIFY(p.normal.dot(p.position) > 0.99 * d); // outward, nearly radial
            QCOMPARE(p.normal, pm.mesh.faceNormals[std::size_t(p.face)]);
        }
    }
}

void TestSampling::samplesLieOnBoxFaces() {
    const Vec3 size(0.1, 0.05, 0.02);
    const PreparedMesh pm = prepared(primitives::box(size.x(), size.y(), size.z(), 2));
    for (const char* method : {"random", "poisson"}) {
        const SampleSet s = sampleSurface(pm, cfgFor(method, 2000), 7);
        QCOMPARE(s.samples.size(), std::size_t(2000));
        for (const auto& p : s.samples) {
            int axis = 0;
            p.normal.cwiseAbs().maxCoeff(&axis);
            QCOMPARE(std::abs(p.normal[axis]), 1.0);
            // Exactly on the face plane (the constant coordinate is reproduced to rounding) and
            // inside the box on the other axes.
            QVERIFY(std::abs(std::abs(p.position[axis]) - size[axis] / 2) < 1e-12);
            QVERIFY(p.position[axis] * p.normal[axis] > 0); // outward
            for (int k = 0; k < 3; ++k)
                QVERIFY(std::abs(p.position[k]) <= size[k] / 2 + 1e-12);
        }
    }
}

void TestSampling::sameSeedSameSamples() {
    const PreparedMesh pm = prepared(primitives::torus(0.05, 0.015, 48, 24));
    for (const char* method : {"random", "poisson", "curvature"}) {
        const auto cfg = cfgFor(method, 500);
        const SampleSet a = sampleSurface(pm, cfg, 123), b = sampleSurface(pm, cfg, 123),
                        c = sampleSurface(pm, cfg, 124);
        QVERIFY2(identical(a, b), method);
        QVERIFY2(!identical(a, c), method);
        // Different seeds give different points, not a permutation of the same ones.
        int same = 0;
        for (std::size_t i = 0; i < a.samples.size(); ++i)
            same += a.samples[i].position == c.samples[i].position;
        QCOMPARE(same, 0);
    }
}

void TestSampling::independentOfThreadCount() {
    const PreparedMesh pm = prepared(primitives::sphere(0.05, 4));
    for (const char* method : {"random", "poisson", "curvature"}) {
        const auto cfg = cfgFor(method, 3000);
        SampleSet one, two;
        tbb::task_arena a1(1), a2(2);
        a1.execute([&] { one = sampleSurface(pm, cfg, 99); });
        a2.execute([&] { two = sampleSurface(pm, cfg, 99); });
        QVERIFY2(identical(one, two), method);
    }
    // Large enough that the neighbour weights (60k candidates) and the spacing statistics (60k
    // samples) run in parallel.
    // Poisson at 25000 samples (125k candidates) recomputes neighbour lists during elimination
    // instead of storing them.
    for (auto [method, count] :
         {std::pair{"poisson", 12000}, std::pair{"poisson", 25000}, std::pair{"random", 60000}}) {
        const auto cfg = cfgFor(method, count);
        SampleSet one, two;
        tbb::task_arena a1(1), a2(2);
        a1.execute([&] { one = sampleSurface(pm, cfg, 99); });
        a2.execute([&] { two = sampleSurface(pm, cfg, 99); });
        QVERIFY2(identical(one, two), method);
        QCOMPARE(one.samples.size(), std::size_t(count));
        QVERIFY(one.minSpacing > 0);
        if (one.poissonRadius > 0)
            QVERIFY(one.minSpacing > 0.5 * one.poissonRadius);
    }
}

void TestSampling::poissonSpacing() {
    const double r = 0.05;
    const PreparedMesh pm = prepared(primitives::sphere(r, 4));
    const int n = 1000;
    const SampleSet poisson = sampleSurface(pm, cfgFor("poisson", n), 5);
    const SampleSet random = sampleSurface(pm, cfgFor("random", n), 5);
    // r_max = sqrt(A / (2 sqrt(3) N)) (Yuksel 2015, 2-D hexagonal packing).
    const double area = pm.mesh.area();
    QVERIFY(std::abs(poisson.poissonRadius - std::sqrt(area / (2 * std::sqrt(3.0) * n))) < 1e-15);
    QCOMPARE(random.poissonRadius, 0.0);
    const double rmax = poisson.poissonRadius;
    qInfo("poisson: r_max %.4g  min %.4g  mean %.4g | random: min %.4g  mean %.4g", rmax,
          poisson.minSpacing, poisson.meanNearest, random.minSpacing, random.meanNearest);
    QVERIFY(poisson.minSpacing > 0.5 * rmax);
    QVERIFY(poisson.minSpacing > 3 * random.minSpacing);
    // Hexagonal packing spaces points 2 r_max apart; elimination gets close to that.
    QVERIFY(poisson.meanNearest > 1.4 * rmax && poisson.meanNearest < 2.0 * rmax);
    const double cvP = coefficientOfVariation(nearestNeighbourDistances(poisson.samples));
    const double cvR = coefficientOfVariation(nearestNeighbourDistances(random.samples));
    qInfo("nearest-neighbour CV: poisson %.3f random %.3f", cvP, cvR);
    // A 2-D Poisson process has Rayleigh nearest-neighbour distances, CV = sqrt(4/pi - 1) = 0.523.
    QVERIFY(std::abs(cvR - 0.523) < 0.06);
    QVERIFY(cvP < 0.2);
    QVERIFY(cvP < 0.4 * cvR);
}

void TestSampling::spacingStatsMatchesBruteForce() {
    const PreparedMesh pm = prepared(primitives::torus(0.05, 0.01, 48, 24));
    for (const char* method : {"random", "poisson"}) {
        const SampleSet s = sampleSurface(pm, cfgFor(method, 700), 3);
        double mn = std::numeric_limits<double>::infinity(), sum = 0;
        const std::vector<double> nn = nearestNeighbourDistances(s.samples);
        for (std::size_t i = 0; i < s.samples.size(); ++i) {
            double best = std::numeric_limits<double>::infinity();
            for (std::size_t j = 0; j < s.samples.size(); ++j)
                if (j != i)
                    best = std::min(best, (s.samples[i].position - s.samples[j].position).norm());
            QCOMPARE(nn[i], best);
            mn = std::min(mn, best);
            sum += best;
        }
        QCOMPARE(s.minSpacing, mn);
        QVERIFY(std::abs(s.meanNearest - sum / double(s.samples.size())) < 1e-15);
    }
    // Degenerate inputs.
    double mn = -1, mean = -1;
    spacingStats({}, mn, mean);
    QCOMPARE(mn, 0.0);
    QCOMPARE(mean, 0.0);
    SurfaceSample a, b;
    a.position = Vec3(1, 2, 3);
    b.position = Vec3(1, 2, 3);
    spacingStats({a}, mn, mean);
    QCOMPARE(mn, 0.0);
    spacingStats({a, b}, mn, mean);
    QCOMPARE(mn, 0.0);
    QCOMPARE(mean, 0.0);
    b.position = Vec3(1, 2, 3.5);
    spacingStats({a, b}, mn, mean);
    QCOMPARE(mn, 0.5);
    QCOMPARE(mean, 0.5);
}

void TestSampling::randomIsAreaUniform() {
    // Box 0.1 x 0.05 x 0.02: each side's sample count is binomial(n, side area / total area).
    const Vec3 size(0.1, 0.05, 0.02);
    const PreparedMesh pm = prepared(primitives::box(size.x(), size.y(), size.z(), 3));
    const int n = 20000;
    const SampleSet s = sampleSurface(pm, cfgFor("random", n), 11);
    int counts[6] = {0, 0, 0, 0, 0, 0};
    for (const auto& p : s.samples)
        ++counts[boxSide(p.normal)];
    const double total = 2 * (size.x() * size.y() + size.y() * size.z() + size.z() * size.x());
    for (int side = 0; side < 6; ++side) {
        const int axis = side / 2;
        const double sideArea = size[(axis + 1) % 3] * size[(axis + 2) % 3];
        const double p = sideArea / total;
        const double expected = n * p, sigma = std::sqrt(n * p * (1 - p));
        qInfo("side %d: %d samples, expected %.1f +- %.1f", side, counts[side], expected, sigma);
        QVERIFY(std::abs(counts[side] - expected) < 3 * sigma);
    }
    // Within one side, uniform in both coordinates: quadrant counts on the +z side.
    int quad[4] = {0, 0, 0, 0};
    int onTop = 0;
    for (const auto& p : s.samples)
        if (boxSide(p.normal) == 4) {
            ++onTop;
            ++quad[(p.position.x() > 0) + 2 * (p.position.y() > 0)];
        }
    for (int q : quad) {
        const double e = onTop / 4.0, sigma = std::sqrt(onTop * 0.25 * 0.75);
        QVERIFY(std::abs(q - e) < 3 * sigma);
    }
}

void TestSampling::randomNearestNeighbourMatchesPoissonProcess() {
    // For a 2-D Poisson process of intensity lambda, E[nearest distance] = 1 / (2 sqrt(lambda)).
    const double r = 0.05;
    const PreparedMesh pm = prepared(primitives::sphere(r, 4));
    const int n = 2000;
    const SampleSet s = sampleSurface(pm, cfgFor("random", n), 17);
    const double expected = 0.5 * std::sqrt(pm.mesh.area() / n);
    qInfo("random mean nearest %.5g, Poisson-process expectation %.5g", s.meanNearest, expected);
    QVERIFY(std::abs(s.meanNearest / expected - 1) < 0.05);
}

void TestSampling::curvatureHighPrefersCubeEdges() {
    const double a = 0.05, h = a / 2;
    const PreparedMesh pm = prepared(primitives::box(a, a, a, 8));
    // Per side: band within 2 mm of an edge, interior more than 10 mm from every edge.
    const double band = 0.002, inner = 0.010;
    const double bandArea = 6 * (a * a - (a - 2 * band) * (a - 2 * band));
    const double innerArea = 6 * (a - 2 * inner) * (a - 2 * inner);
    auto densities = [&](const SampleSet& s, double& dBand, double& dInner) {
        int nb = 0, ni = 0;
        for (const auto& p : s.samples) {
            int axis = 0;
            p.normal.cwiseAbs().maxCoeff(&axis);
            const double u = std::abs(p.position[(axis + 1) % 3]),
                         v = std::abs(p.position[(axis + 2) % 3]);
            const double toEdge = h - std::max(u, v);
            nb += toEdge < band;
            ni += toEdge > inner;
        }
        dBand = nb / bandArea;
        dInner = ni / innerArea;
    };
    auto cfg = cfgFor("curvature", 4000);
    cfg.curvature.prefer = "high";
    double b, i;
    densities(sampleSurface(pm, cfg, 1), b, i);
    qInfo("cube, prefer high: band density %.4g, interior %.4g per m^2", b, i);
    QVERIFY(b > 2 * i + 1);
    cfg.curvature.prefer = "low";
    densities(sampleSurface(pm, cfg, 1), b, i);
    qInfo("cube, prefer low: band density %.4g, interior %.4g per m^2", b, i);
    QVERIFY(i > 2 * b);
    // A stronger exponent sharpens the preference.
    double b2, i2;
    cfg.curvature.strength = 3;
    densities(sampleSurface(pm, cfg, 1), b2, i2);
    QVERIFY(i2 / b2 > i / b);
    // The largest allowed exponent stays finite and still returns every sample, now only on
    // the edges and corners.
    cfg.curvature.prefer = "high";
    cfg.curvature.strength = 20;
    const SampleSet sharp = sampleSurface(pm, cfg, 1);
    QCOMPARE(sharp.samples.size(), std::size_t(4000));
    densities(sharp, b, i);
    QCOMPARE(i, 0.0);
    for (const auto& p : sharp.samples)
        QVERIFY(std::isfinite(p.position.squaredNorm()) && p.curvature > 0);
    // Random sampling has equal densities (within noise).
    densities(sampleSurface(pm, cfgFor("random", 4000), 1), b, i);
    QVERIFY(std::abs(b / i - 1) < 0.2);
}

void TestSampling::curvatureLowPrefersCylinderCaps() {
    // primitives::cylinder closes its caps with a fan whose only inner vertex is the centre, so
    // interpolated curvature rises linearly to the rim there; this cylinder has concentric cap
    // rings, so the cap is flat (kappa = 0) out to 3R/4.
    const double R = 0.03, H = 0.08;
    const PreparedMesh pm = prepared(cappedCylinder(R, H, 64, 8, 4));
    QVERIFY(std::abs(pm.mesh.area() - (2 * kPi * R * R + 2 * kPi * R * H)) < 0.01 * pm.mesh.area());
    auto densities = [&](const SampleSet& s, double& dCap, double& dSide) {
        // Cap interior (flat, rho < R/2) versus the middle of the side (curvature 1/R).
        int cap = 0, side = 0;
        for (const auto& p : s.samples) {
            const double rho = std::hypot(p.position.x(), p.position.y());
            if (std::abs(std::abs(p.position.z()) - H / 2) < 1e-12 && rho < R / 2)
                ++cap;
            else if (std::abs(p.position.z()) < H / 4 && std::abs(p.normal.z()) < 1e-9)
                ++side;
        }
        dCap = cap / (2 * kPi * (R / 2) * (R / 2));
        dSide = side / (2 * kPi * R * (H / 2)); // polygon perimeter ~ circle perimeter
    };
    auto cfg = cfgFor("curvature", 4000);
    cfg.curvature.prefer = "low";
    cfg.curvature.strength = 2;
    double cap, side;
    densities(sampleSurface(pm, cfg, 8), cap, side);
    qInfo("cylinder, prefer low: cap interior density %.4g, side %.4g per m^2", cap, side);
    QVERIFY(cap > 1.5 * side);
    cfg.curvature.prefer = "high";
    densities(sampleSurface(pm, cfg, 8), cap, side);
    qInfo("cylinder, prefer high: cap interior density %.4g, side %.4g per m^2", cap, side);
    QVERIFY(side > 10 * cap + 1);
    densities(sampleSurface(pm, cfgFor("random", 4000), 8), cap, side);
    QVERIFY(std::abs(cap / side - 1) < 0.25);
}

void TestSampling::curvatureStrengthZeroIsUniform() {
    const PreparedMesh pm = prepared(primitives::box(0.05, 0.05, 0.05, 8));
    auto cfg = cfgFor("curvature", 1500);
    cfg.curvature.strength = 0;
    const SampleSet c = sampleSurface(pm, cfg, 21);
    const SampleSet r = sampleSurface(pm, cfgFor("random", 1500), 21);
    QCOMPARE(c.method, std::string("curvature"));
    QCOMPARE(c.samples.size(), r.samples.size());
    for (std::size_t i = 0; i < c.samples.size(); ++i)
        QCOMPARE(c.samples[i].position, r.samples[i].position);
    // Tiny strength: close to uniform, the six sides get equal shares.
    cfg.curvature.strength = 1e-6;
    cfg.count = 12000;
    const SampleSet t = sampleSurface(pm, cfg, 21);
    int counts[6] = {0, 0, 0, 0, 0, 0};
    for (const auto& p : t.samples)
        ++counts[boxSide(p.normal)];
    const double e = 2000, sigma = std::sqrt(12000 * (1 / 6.0) * (5 / 6.0));
    for (int k : counts)
        QVERIFY(std::abs(k - e) < 3 * sigma);
}

void TestSampling::curvatureValuesOnSphere() {
    // Total curvature |k1|+|k2| = 2/r, mean |H| = 1/r on a sphere, for every method.
    const double r = 0.05;
    const PreparedMesh pm = prepared(primitives::sphere(r, 4));
    for (const char* measure : {"total", "mean"}) {
        const double expected = std::string(measure) == "total" ? 2 / r : 1 / r;
        for (const char* method : {"random", "poisson", "curvature"}) {
            auto cfg = cfgFor(method, 300);
            cfg.curvature.measure = measure;
            const SampleSet s = sampleSurface(pm, cfg, 2);
            double worst = 0;
            for (const auto& p : s.samples)
                worst = std::max(worst, std::abs(p.curvature / expected - 1));
            qInfo("%s, %s: worst relative curvature error %.4f", method, measure, worst);
            QVERIFY2(worst < 0.01, measure);
        }
    }
}

void TestSampling::interpolatedNormals() {
    const double r = 0.05;
    const PreparedMesh pm = prepared(primitives::sphere(r, 3));
    auto cfg = cfgFor("random", 1000);
    cfg.normals = "interpolated";
    const SampleSet s = sampleSurface(pm, cfg, 4);
    cfg.normals = "face";
    const SampleSet f = sampleSurface(pm, cfg, 4);
    double errInterp = 0, errFace = 0;
    for (std::size_t i = 0; i < s.samples.size(); ++i) {
        const auto& p = s.samples[i];
        QCOMPARE(p.position, f.samples[i].position);
        QVERIFY(std::abs(p.normal.norm() - 1) < 1e-12);
        const Vec3 radial = p.position.normalized();
        errInterp += std::acos(std::min(1.0, p.normal.dot(radial)));
        errFace += std::acos(std::min(1.0, f.samples[i].normal.dot(radial)));
    }
    qInfo("mean normal error vs radial: interpolated %.4f rad, face %.4f rad", errInterp / 1000,
          errFace / 1000);
    // Interpolated vertex normals follow the sphere much better than the facets do.
    QVERIFY(errInterp < 0.5 * errFace);
    QVERIFY(errInterp / 1000 < 0.01);
}

void TestSampling::errors() {
    const PreparedMesh pm = prepared(primitives::sphere(0.05, 2));
    auto cfg = cfgFor("random", 10);
    cfg.method = "bogus";
    QVERIFY_THROWS_EXCEPTION(ConfigError, sampleSurface(pm, cfg, 0));
    cfg = cfgFor("random", 0);
    QVERIFY_THROWS_EXCEPTION(ConfigError, sampleSurface(pm, cfg, 0));
    cfg = cfgFor("random", 10);
    cfg.normals = "smooth";
    QVERIFY_THROWS_EXCEPTION(ConfigError, sampleSurface(pm, cfg, 0));
    cfg = cfgFor("curvature", 10);
    cfg.curvature.prefer = "medium";
    QVERIFY_THROWS_EXCEPTION(ConfigError, sampleSurface(pm, cfg, 0));
    cfg.curvature.strength = 0; // still validated when the weights are all 1
    QVERIFY_THROWS_EXCEPTION(ConfigError, sampleSurface(pm, cfg, 0));
    cfg = cfgFor("curvature", 10);
    cfg.curvature.strength = -1;
    QVERIFY_THROWS_EXCEPTION(ConfigError, sampleSurface(pm, cfg, 0));
    cfg = cfgFor("curvature", 10);
    cfg.curvature.measure = "gauss";
    QVERIFY_THROWS_EXCEPTION(ConfigError, sampleSurface(pm, cfg, 0));

    // Zero area: every triangle degenerate (collinear vertices), and an empty mesh.
    PreparedMesh flat;
    flat.mesh.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
    flat.mesh.faces = {{0, 1, 2}};
    flat.mesh.updateDerived();
    for (const char* method : {"random", "poisson", "curvature"}) {
        try {
            sampleSurface(flat, cfgFor(method, 10), 0);
            QFAIL("expected an error for a zero-area mesh");
        } catch (const Error& e) {
            QVERIFY(std::string(e.what()).find("zero surface area") != std::string::npos);
        }
    }
    QVERIFY_THROWS_EXCEPTION(Error, sampleSurface(PreparedMesh{}, cfgFor("random", 10), 0));
    // A face referencing a missing vertex.
    PreparedMesh bad = pm;
    bad.mesh.faces[3][1] = int(bad.mesh.vertices.size());
    QVERIFY_THROWS_EXCEPTION(MeshError, sampleSurface(bad, cfgFor("random", 10), 0));
    // Curvature sampling without curvature data is refused; the other methods still work and
    // report curvature 0.
    PreparedMesh raw;
    raw.mesh = primitives::sphere(0.05, 2);
    QVERIFY_THROWS_EXCEPTION(MeshError, sampleSurface(raw, cfgFor("curvature", 10), 0));
    const SampleSet s = sampleSurface(raw, cfgFor("poisson", 10), 0);
    QCOMPARE(s.samples.size(), std::size_t(10));
    QCOMPARE(s.samples[0].curvature, 0.0);
}

void TestSampling::progressAndCancel() {
    const PreparedMesh pm = prepared(primitives::sphere(0.05, 3));
    for (const char* method : {"random", "poisson", "curvature"}) {
        std::vector<double> seen;
        TaskContext task;
        task.onProgress = [&](double f) { seen.push_back(f); };
        sampleSurface(pm, cfgFor(method, 2000), 1, task);
        QVERIFY(seen.size() >= 3);
        QCOMPARE(seen.front(), 0.0);
        QCOMPARE(seen.back(), 1.0);
        for (std::size_t i = 1; i < seen.size(); ++i)
            QVERIFY(seen[i] >= seen[i - 1]);

        std::atomic<bool> cancel{true};
        TaskContext cancelled;
        cancelled.cancelFlag = &cancel;
        QVERIFY_THROWS_EXCEPTION(Cancelled, sampleSurface(pm, cfgFor(method, 2000), 1, cancelled));
    }
}

void TestSampling::timings() {
    const PreparedMesh pm = prepared(primitives::sphere(0.05, 5)); // 20480 triangles
    QCOMPARE(pm.mesh.faces.size(), std::size_t(20480));
    for (const char* method : {"random", "poisson", "curvature"}) {
        const SampleSet s = sampleSurface(pm, cfgFor(method, 1000), 1); // warm
        double best = 1e9;
        for (int k = 0; k < 3; ++k)
            best = std::min(best, sampleSurface(pm, cfgFor(method, 1000), 1).seconds);
        qInfo("%s: 1000 samples on 20480 triangles in %.2f ms", method, best * 1e3);
        QCOMPARE(s.samples.size(), std::size_t(1000));
        // Target < 0.03 s; the bound leaves room for a loaded shared machine.
        QVERIFY(best < 0.1);
    }
}

QTEST_APPLESS_MAIN(TestSampling)
#include "test_sampling.moc"
