// The physics collision model (CollisionModel::build, docs/PHYSICS.md "The collision model"): build
// time, the kind of model, its pieces and how much volume they hold, per object. Objects: the
// demo shapes, analytic concave shapes (L, U, torus), synthetic box-like "scans" (a subdivided
// box and a can with vertex noise and a shallow dent, closed), and real scans from CGAL's data
// set fit to 0.1 m (anchor, fandisk, mushroom, pinion, rotor, elephant, homer,
// ChineseDragon-10kv, and bunny00 with 75k triangles).
//
//   build/bench/bench_collision [--reps N] [--threads N] [--only NAME,...] [--set KEY=VALUE]...
//                               [--cpu-time] [--cancel-latency]
//
// Every repetition builds the model from scratch with the disk cache off; "cached_s" is one load
// from a fresh cache folder (decompositions only). vol/hull = mesh volume over its hull's; depth =
// the deepest vertex inside the hull over the largest extent (the two box-like measures); pcs/mesh
// = summed volume of the pieces over the mesh's volume; out_mm = how far the mesh's surface pokes
// out of the pieces (99th percentile over its vertices and triangle centroids); convex_s, decim_s,
// decomp_s = the time of each phase of the build (from its progress reports).
#include "BenchUtil.h"

#include "core/common/Error.h"
#include "core/common/Rng.h"
#include "core/mesh/Primitives.h"
#include "core/options/Options.h"
#include "core/physics/Physics.h"
#include "core/pipeline/ObjectSession.h"

#include <tbb/global_control.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

using namespace gf;
using gf::bench::cgalMesh;
using gf::bench::median;

namespace {

/// Wall-clock seconds, or with --cpu-time the CPU seconds of the process (all threads): on a
/// machine shared with other work, CPU time shows the work itself.
bool gCpuTime = false;

double now() {
    if (gCpuTime)
        return double(std::clock()) / CLOCKS_PER_SEC;
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

double extentOf(const PreparedMesh& m) {
    return (m.mesh.bboxMax() - m.mesh.bboxMin()).maxCoeff();
}

/// How far the mesh's surface pokes out of the collision model: over the vertices and the
/// triangle centroids, the distance outside the union of the pieces (max over a piece's face
/// planes of n.p - d, min over the pieces; 0 inside), as the 99th percentile, in mm. Thinning the
/// pieces' vertices and decimating the mesh move the model inside the surface.
double outsideP99(const PreparedMesh& mesh, const CollisionModel& model) {
    struct Plane {
        Vec3 n;
        double d;
    };
    std::vector<std::vector<Plane>> pieces;
    for (const CollisionModel::Piece& p : model.pieces()) {
        std::vector<Plane> planes;
        for (const Face& f : p.faces) {
            const Vec3 n =
                (p.vertices[f[1]] - p.vertices[f[0]]).cross(p.vertices[f[2]] - p.vertices[f[0]]);
            if (n.norm() > 0)
                planes.push_back({n.normalized(), n.normalized().dot(p.vertices[f[0]])});
        }
        pieces.push_back(std::move(planes));
    }
    std::vector<Vec3> points = mesh.mesh.vertices;
    for (const Face& f : mesh.mesh.faces)
        points.push_back(
            (mesh.mesh.vertices[f[0]] + mesh.mesh.vertices[f[1]] + mesh.mesh.vertices[f[2]]) / 3.0);
    std::vector<double> out;
    out.reserve(points.size());
    for (const Vec3& q : points) {
        double best = std::numeric_limits<double>::infinity();
        for (const auto& planes : pieces) {
            double d = -std::numeric_limits<double>::infinity();
            for (const Plane& pl : planes)
                d = std::max(d, pl.n.dot(q) - pl.d);
            best = std::min(best, d);
        }
        out.push_back(std::max(0.0, best));
    }
    std::sort(out.begin(), out.end());
    return out.empty() ? 0.0 : 1000.0 * out[std::size_t(0.99 * double(out.size() - 1))];
}

/// A "scanned" shape: every vertex moved along its normal by Gaussian noise of `sigma`, and
/// pushed in by up to `dent` inside a disc of radius `dentRadius` around `dentAt` (a shallow
/// press mark), as box-like objects from a turntable scanner look.
TriMesh scanned(TriMesh m, double sigma, double dent, const Vec3& dentAt, double dentRadius,
                std::uint64_t seed) {
    m.updateDerived();
    std::vector<Vec3> n(m.vertices.size(), Vec3::Zero());
    for (std::size_t f = 0; f < m.faces.size(); ++f)
        for (int k = 0; k < 3; ++k)
            n[m.faces[f][k]] += m.faceNormals[f] * m.faceAreas[f];
    Rng rng(seed);
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
        const Vec3 ni = n[i].normalized();
        double d = rng.normal(0.0, sigma);
        const double r = (m.vertices[i] - dentAt).norm();
        if (r < dentRadius)
            d -= dent * 0.5 * (1 + std::cos(kPi * r / dentRadius));
        m.vertices[i] += d * ni;
    }
    return m;
}

/// A U: a base bar with two prongs (outer 0.08 x 0.06, bars 0.015 thick, 0.03 deep).
TriMesh uShape() {
    TriMesh u;
    const double w = 0.08, h = 0.06, t = 0.015, d = 0.03;
    const std::vector<std::array<double, 2>> outline = {{0, 0},     {w, 0}, {w, h}, {w - t, h},
                                                        {w - t, t}, {t, t}, {t, h}, {0, h}};
    const int n = (int)outline.size();
    for (int k = 0; k < n; ++k)
        u.vertices.push_back(Vec3(outline[k][0] - w / 2, outline[k][1] - h / 2, -d / 2));
    for (int k = 0; k < n; ++k)
        u.vertices.push_back(Vec3(outline[k][0] - w / 2, outline[k][1] - h / 2, d / 2));
    // Caps: the outline split into three convex quads (bottom bar, left and right prongs).
    const std::vector<std::array<int, 4>> quads = {{0, 1, 4, 5}, {0, 5, 6, 7}, {1, 2, 3, 4}};
    for (const auto& q : quads) {
        u.faces.push_back({q[0], q[2], q[1]});
        u.faces.push_back({q[0], q[3], q[2]});
        u.faces.push_back({q[0] + n, q[1] + n, q[2] + n});
        u.faces.push_back({q[0] + n, q[2] + n, q[3] + n});
    }
    for (int k = 0; k < n; ++k) {
        const int a = k, b = (k + 1) % n;
        u.faces.push_back({a, b, b + n});
        u.faces.push_back({a, b + n, a + n});
    }
    return u;
}

} // namespace

int main(int argc, char** argv) {
    int reps = 3, threads = 2;
    bool cancelLatency = false;
    std::set<std::string> only;
    Config base;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--reps" && i + 1 < argc)
            reps = std::max(1, std::atoi(argv[++i]));
        else if (a == "--cpu-time")
            gCpuTime = true;
        else if (a == "--cancel-latency")
            cancelLatency = true;
        else if (a == "--threads" && i + 1 < argc)
            threads = std::max(1, std::atoi(argv[++i]));
        else if (a == "--only" && i + 1 < argc) {
            std::string s = argv[++i];
            std::size_t p = 0;
            while (p <= s.size()) {
                const std::size_t q = std::min(s.find(',', p), s.size());
                only.insert(s.substr(p, q - p));
                p = q + 1;
            }
        } else if (a == "--set" && i + 1 < argc) {
            if (!bench::applySet(base, argv[++i]))
                return 2;
        } else {
            std::fprintf(
                a == "--help" || a == "-h" ? stdout : stderr,
                "usage: bench_collision [--reps N] [--threads N] [--only NAME,...] "
                "[--set KEY=VALUE]... [--cpu-time] [--cancel-latency]\n"
                "  --reps N      builds per object, the median is reported (default 3)\n"
                "  --threads N   TBB threads (default 2)\n"
                "  --only LIST   objects to run (names as printed)\n"
                "  --set K=V     override an option, e.g. --set physics.collision=hacd\n"
                "  --cpu-time    report CPU seconds of the process instead of wall time\n");
            return a == "--help" || a == "-h" ? 0 : 2;
        }
    }
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);

    // The disk cache stays out of the timed builds; a fresh folder serves the one cached load.
    const std::filesystem::path cacheDir =
        std::filesystem::temp_directory_path() / "graspforge-bench-collision-cache";
    std::filesystem::remove_all(cacheDir);
    setenv("GRASPFORGE_CACHE_DIR", cacheDir.c_str(), 1);

    std::vector<std::pair<std::string, std::function<TriMesh()>>> generated = {
        {"lshape", [] { return primitives::lShape(0.08, 0.02, 0.03); }},
        {"ushape", [] { return uShape(); }},
        {"torus", [] { return primitives::torus(0.04, 0.01, 48, 24); }},
        {"noisy_box",
         [] {
             return scanned(primitives::box(0.08, 0.06, 0.03, 40), 0.0003, 0.001, Vec3(0, 0, 0.015),
                            0.02, 7);
         }},
        {"noisy_can",
         [] {
             return scanned(primitives::cylinder(0.035, 0.11, 160, 40), 0.0003, 0.001,
                            Vec3(0.035, 0, 0), 0.02, 11);
         }},
    };
    std::vector<std::pair<std::string, std::string>> scans = {
        {"anchor", "anchor.off"},     {"fandisk", "fandisk.off"},
        {"mushroom", "mushroom.off"}, {"pinion", "pinion.off"},
        {"rotor", "rotor.off"},       {"elephant", "elephant.off"},
        {"homer", "homer.off"},       {"ChineseDragon-10kv", "ChineseDragon-10kv.off"},
        {"bunny00", "bunny00.off"},
    };

    std::printf("collision model, %d threads, median of %d builds (disk cache off), %s seconds\n",
                threads, reps, gCpuTime ? "CPU" : "wall");
    std::printf("%-20s %6s %6s %8s %7s %-13s %6s %5s %8s %6s %9s %9s %9s %9s %9s\n", "object",
                "tris", "closed", "vol/hull", "depth", "kind", "pieces", "maxv", "pcs/mesh",
                "out_mm", "build_s", "convex_s", "decim_s", "decomp_s", "cached_s");

    auto run = [&](const std::string& name, const PreparedMesh& mesh, Config cfg) {
        cfg.physics.collision_cache = false;
        std::vector<double> times;
        std::map<std::string, std::vector<double>> phases;
        std::shared_ptr<const CollisionModel> model;
        for (int r = 0; r < reps; ++r) {
            // Phase times from the progress reports: a phase lasts from its first report to the
            // first report of the next one.
            std::string phase;
            std::map<std::string, double> spent;
            double mark = now();
            TaskContext task;
            task.onProgress = [&](double f) {
                const std::string current = collisionBuildPhase(f);
                if (current != phase) {
                    if (!phase.empty())
                        spent[phase] += now() - mark;
                    mark = now();
                    phase = current;
                }
            };
            const double t0 = now();
            model = CollisionModel::build(mesh, cfg, task);
            times.push_back(now() - t0);
            if (!phase.empty())
                spent[phase] += now() - mark;
            for (const char* k : {"convexity test", "decimation", "decomposition"})
                phases[k].push_back(spent[k]);
        }
        cfg.physics.collision_cache = true;
        CollisionModel::build(mesh, cfg); // writes the cache entry (a decomposition only)
        const double tc = now();
        CollisionModel::build(mesh, cfg);
        const double cached = now() - tc;
        std::size_t maxv = 0;
        for (const CollisionModel::Piece& p : model->pieces())
            maxv = std::max(maxv, p.vertices.size());
        std::printf("%-20s %6zu %6s %8.3f %7.4f %-13s %6zu %5zu %8.3f %6.2f %9.3f %9.3f %9.3f "
                    "%9.3f %9.4f\n",
                    name.c_str(), mesh.mesh.faces.size(),
                    mesh.report.closed ? "yes" : (model->volume() > 0 ? "holes" : "no"),
                    model->volumeRatio(), model->concavityDepth() / extentOf(mesh),
                    model->kind().c_str(), model->pieces().size(), maxv, model->piecesVolumeRatio(),
                    outsideP99(mesh, *model), median(times), median(phases["convexity test"]),
                    median(phases["decimation"]), median(phases["decomposition"]), cached);
        if (cancelLatency && median(times) > 0.05) {
            // Cancel from another thread at 5..95 % of the build's time; the latency is from
            // setting the flag to the exception reaching the caller (wall clock).
            cfg.physics.collision_cache = false;
            double worst = 0;
            std::string where;
            for (int k = 0; k < 10; ++k) {
                std::atomic<bool> flag{false};
                TaskContext task;
                task.cancelFlag = &flag;
                std::string phase;
                task.onProgress = [&](double f) { phase = collisionBuildPhase(f); };
                const double at = median(times) * (0.05 + 0.1 * k);
                std::chrono::steady_clock::time_point set;
                std::thread canceller([&] {
                    std::this_thread::sleep_for(std::chrono::duration<double>(at));
                    set = std::chrono::steady_clock::now();
                    flag = true;
                });
                try {
                    CollisionModel::build(mesh, cfg, task);
                    canceller.join();
                    continue; // finished before the flag was set
                } catch (const Cancelled&) {
                }
                const auto caught = std::chrono::steady_clock::now();
                canceller.join();
                const double latency = std::chrono::duration<double>(caught - set).count();
                if (latency > worst) {
                    worst = latency;
                    where = phase;
                }
            }
            std::printf("%-20s cancel latency: worst %.4f s of 10 cancels (in %s)\n", "", worst,
                        where.c_str());
        }
        std::fflush(stdout);
    };

    for (const ObjectSource& s : demoObjects()) {
        if (!only.empty() && !only.count(s.name))
            continue;
        ObjectSession session(s);
        run(s.name, session.prepared(base)->mesh, base);
    }
    for (const auto& [name, make] : generated) {
        if (!only.empty() && !only.count(name))
            continue;
        PrepareOptions po;
        po.density = base.physics.density;
        run(name, prepareMesh(make(), po, name), base);
    }
    for (const auto& [name, file] : scans) {
        if (!only.empty() && !only.count(name))
            continue;
        const std::filesystem::path path = cgalMesh(file);
        if (path.empty()) {
            std::printf("%-20s skipped: %s not found in libcgal-dev's data.tar.gz\n", name.c_str(),
                        file.c_str());
            continue;
        }
        Config cfg = base;
        cfg.mesh.fit_size = 0.1;
        ObjectSession session(ObjectSource{name, path, ""});
        run(name, session.prepared(cfg)->mesh, cfg);
    }
    std::filesystem::remove_all(cacheDir);
    return 0;
}
