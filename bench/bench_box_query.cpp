// bench_box_query: exact box/mesh overlap queries (core/geometry/BoxQuery.h), the collision check
// of gripper bodies. Per object: the index's build time, and queries per second on one thread
// for finger-sized boxes (2 x 1 x 4 cm) and long boxes (30 x 2 x 1 cm, a part's sweep back along
// the approach) at random orientations near the surface (posesNear: the box's lowest corner
// within 5 mm above or below a random surface point), with the share of poses that hit.
// "overlaps" is the query over all poses, "misses" over the poses that touch nothing (the
// expensive case: nothing ends the search early, and the case of every kept candidate), "count"
// is countOverlapping (visits every triangle that touches), "all tris" the same count answered
// by testing every triangle (no tree).
//
//   build/bench/bench_box_query [--reps N] [--queries N] [FILE ...]
//
// Objects: a generated torus (15360 triangles, 10 cm across) and the CGAL scans
// ChineseDragon-10kv and bunny00 fitted to 0.1 m (or the FILEs given). Never a pass/fail test:
// results go to docs/PERFORMANCE.md by hand.
#include "BenchUtil.h"

#include "core/common/Rng.h"
#include "core/geometry/BoxQuery.h"
#include "core/mesh/Primitives.h"
#include "core/options/Options.h"
#include "core/pipeline/ObjectSession.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

using namespace gf;
namespace fs = std::filesystem;
using gf::bench::median;
using gf::bench::seconds;

namespace {

/// Boxes of half extents `half` at random orientations, each placed over a random point of the
/// surface (area-uniform) so that its lowest corner along the face's normal lies `gap` above the
/// point, gap uniform in [-5, +5] mm: the near misses and shallow hits a clearance check sees.
std::vector<OrientedBox> posesNear(const TriMesh& m, const Vec3& half, int n, std::uint64_t seed) {
    Rng rng(seed);
    std::vector<double> cumulative(m.faces.size());
    double total = 0;
    for (std::size_t f = 0; f < m.faces.size(); ++f)
        cumulative[f] = total += m.faceAreas[f];
    std::vector<OrientedBox> boxes;
    boxes.reserve(std::size_t(n));
    for (int k = 0; k < n; ++k) {
        const std::size_t fi = std::size_t(
            std::lower_bound(cumulative.begin(), cumulative.end(), rng.uniform() * total) -
            cumulative.begin());
        const Face& f = m.faces[std::min(fi, m.faces.size() - 1)];
        double a = rng.uniform(), b = rng.uniform();
        if (a + b > 1) {
            a = 1 - a;
            b = 1 - b;
        }
        const Vec3 p0 = m.vertices[std::size_t(f[0])], p1 = m.vertices[std::size_t(f[1])],
                   p2 = m.vertices[std::size_t(f[2])];
        const Vec3 onSurface = p0 + a * (p1 - p0) + b * (p2 - p0);
        const Vec3 normal = (p1 - p0).cross(p2 - p0).normalized();
        Eigen::Quaterniond q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
        OrientedBox box;
        box.frame = Isometry::Identity();
        box.frame.linear() = q.normalized().toRotationMatrix();
        const double reach = half.dot((box.frame.linear().transpose() * normal).cwiseAbs());
        box.frame.translation() = onSurface + (reach + rng.uniform(-0.005, 0.005)) * normal;
        box.half = half;
        boxes.push_back(box);
    }
    return boxes;
}

struct Rates {
    double overlaps = 0, misses = 0, count = 0, brute = 0, hitShare = 0;
};

Rates measure(const TriMesh& m, const TriangleBoxIndex& index,
              const std::vector<OrientedBox>& boxes, int reps) {
    volatile long long sink = 0;
    // Queries per second over the first n boxes of `set`, median of `reps` passes.
    auto rate = [&](const std::vector<OrientedBox>& set, auto&& one, std::size_t n) {
        std::vector<double> t;
        for (int k = 0; k < reps; ++k)
            t.push_back(seconds([&] {
                long long s = 0;
                for (std::size_t i = 0; i < n; ++i)
                    s += one(set[i]);
                sink = sink + s;
            }));
        return double(n) / median(t);
    };
    Rates r;
    std::vector<OrientedBox> missing;
    for (const OrientedBox& b : boxes)
        if (!index.overlaps(b))
            missing.push_back(b);
    r.hitShare = 1.0 - double(missing.size()) / double(boxes.size());
    const auto overlaps = [&](const OrientedBox& b) { return index.overlaps(b) ? 1 : 0; };
    r.overlaps = rate(boxes, overlaps, boxes.size());
    r.misses = rate(missing, overlaps, missing.size());
    r.count = rate(
        boxes, [&](const OrientedBox& b) { return index.countOverlapping(b); }, boxes.size());
    // Every triangle for every box: a fiftieth of the poses is enough to time it.
    r.brute = rate(
        boxes,
        [&](const OrientedBox& b) {
            int n = 0;
            for (const Face& f : m.faces)
                n += triangleOverlapsBox(m.vertices[std::size_t(f[0])],
                                         m.vertices[std::size_t(f[1])],
                                         m.vertices[std::size_t(f[2])], b);
            return n;
        },
        std::max<std::size_t>(1, boxes.size() / 50));
    return r;
}

} // namespace

int main(int argc, char** argv) {
    int reps = 5, queries = 20000;
    std::vector<fs::path> files;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--reps" && i + 1 < argc)
            reps = std::max(1, std::atoi(argv[++i]));
        else if (a == "--queries" && i + 1 < argc)
            queries = std::max(10, std::atoi(argv[++i]));
        else if (!a.empty() && a[0] != '-')
            files.push_back(a);
        else {
            std::fprintf(stderr, "usage: bench_box_query [--reps N] [--queries N] [FILE ...]\n");
            return 2;
        }
    }
    std::vector<std::pair<std::string, TriMesh>> objects;
    if (files.empty()) {
        TriMesh torus = primitives::torus(0.035, 0.015, 128, 60);
        torus.updateDerived();
        objects.emplace_back("torus", std::move(torus));
        for (const char* name : {"ChineseDragon-10kv.off", "bunny00.off"})
            if (const fs::path f = gf::bench::cgalMesh(name); !f.empty())
                files.push_back(f);
    }
    Config cfg;
    cfg.mesh.fit_size = 0.1;
    for (const fs::path& file : files) {
        ObjectSession s({file.stem().string(), file, ""});
        objects.emplace_back(file.stem().string(), s.prepared(cfg)->mesh.mesh);
    }
    std::printf("one thread, median of %d; %d poses per box; k queries per second\n\n", reps,
                queries);
    std::printf("%-20s %6s %8s | %-6s %6s %9s %9s %9s %9s\n", "object", "tris", "build_ms", "box",
                "hit", "overlaps", "misses", "count", "all tris");
    for (const auto& [name, mesh] : objects) {
        std::vector<double> tb;
        for (int k = 0; k < reps; ++k)
            tb.push_back(seconds([&] { TriangleBoxIndex tmp(mesh); }));
        const TriangleBoxIndex index(mesh);
        const struct {
            const char* name;
            Vec3 half;
        } shapes[] = {{"finger", Vec3(0.01, 0.005, 0.02)}, {"long", Vec3(0.15, 0.01, 0.005)}};
        bool first = true;
        for (const auto& shape : shapes) {
            const auto boxes = posesNear(mesh, shape.half, queries, 42);
            const Rates r = measure(mesh, index, boxes, reps);
            std::printf(
                "%-20s %6s %8s | %-6s %5.0f%% %9.1f %9.1f %9.1f %9.2f\n", first ? name.c_str() : "",
                first ? std::to_string(mesh.faces.size()).c_str() : "",
                first ? std::to_string(median(tb) * 1e3).substr(0, 5).c_str() : "", shape.name,
                100 * r.hitShare, r.overlaps / 1e3, r.misses / 1e3, r.count / 1e3, r.brute / 1e3);
            first = false;
        }
    }
    return 0;
}
