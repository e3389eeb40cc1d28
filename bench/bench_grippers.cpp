// bench_grippers: selection + metric evaluation time of each gripper on the demo shapes and a
// 20k-triangle scan (CGAL's ChineseDragon-10kv from libcgal-demo's data.tar.gz, scaled to a
// 0.1 m largest extent), 1000 Poisson samples, default parameters and each gripper's own metrics,
// median of N repetitions (default 5). Never a pass/fail test: results go to docs/PERFORMANCE.md.
//   build/bench/bench_grippers [--reps N] [--scan FILE] [--gripper NAME] [--per-metric]
//                              [--set KEY=VALUE]...
// --per-metric adds, per row, the time of each metric evaluated alone on the kept candidates.
// --set changes one option (JSON value, e.g. --set gripper.parallel_jaw.finger_width=0.01).
// The "inside" column counts kept candidates whose body (Gripper::body()) has a point deeper
// than clearance (in/cl) inside the mesh at the open, half-closed or closed stroke (5 x 5 x 5
// points per part, inside by ray parity): 0 for the parallel jaw, whose sweep is exact; the
// three-finger selection checks its finger lines only (ThreeFingerGripper.h).
#include "BenchUtil.h"
#include "core/geometry/RayScene.h"
#include "core/grippers/Gripper.h"
#include "core/options/Options.h"
#include "core/pipeline/ObjectSession.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <malloc.h>
#include <string>
#include <thread>
#include <vector>

using namespace gf;
namespace fs = std::filesystem;
using gf::bench::cgalMesh;
using gf::bench::median;

namespace {

struct BenchGripper {
    std::string type;
    std::vector<std::string> metrics;
};

/// Inside test by ray parity: crossings of a fixed oblique ray (no face of the demo shapes is
/// parallel to it), stepping past each hit.
bool inside(const RayScene& scene, const Vec3& p) {
    const Vec3 d = Vec3(0.5773, 0.5779, 0.5768).normalized();
    int crossings = 0;
    double t = 0;
    for (int k = 0; k < 1000; ++k) {
        const RayHit h = scene.intersect(p, d, t);
        if (!h.hit)
            break;
        ++crossings;
        t = h.t + 1e-9;
    }
    return crossings % 2 == 1;
}

/// Kept candidates with a body point more than `clearance` inside the mesh.
int bodiesInside(const gf::Gripper& g, const std::vector<GraspCandidate>& cands, const Config& cfg,
                 const RayScene& scene, double clearance) {
    int bad = 0;
    for (const GraspCandidate& c : cands) {
        const GripperBody body = g.body(c, cfg);
        const Isometry T = g.pose(c);
        bool in = false;
        for (const BodyPart& part : body.parts) {
            for (double st : {0.0, 0.5, 1.0}) {
                const Isometry f = part.at(st);
                for (int i = 0; i < 5 && !in; ++i)
                    for (int j = 0; j < 5 && !in; ++j)
                        for (int k = 0; k < 5 && !in; ++k) {
                            const Vec3 u = Vec3(i, j, k) / 4.0 - Vec3::Constant(0.5);
                            Vec3 q;
                            if (part.shape == BodyShape::Box)
                                q = u.cwiseProduct(part.size -
                                                   Vec3::Constant(2 * clearance + 2e-6));
                            else
                                q = Vec3(
                                    2 * u.x() * (part.size.x() - clearance - 1e-6) * std::sqrt(0.5),
                                    2 * u.y() * (part.size.x() - clearance - 1e-6) * std::sqrt(0.5),
                                    u.z() * (part.size.z() - 2 * clearance - 2e-6));
                            in = inside(scene, T * (f * q));
                        }
            }
        }
        bad += in ? 1 : 0;
    }
    return bad;
}

} // namespace

int main(int argc, char** argv) {
    mallopt(M_MMAP_THRESHOLD, 64 << 20); // as graspforge's main(): see app/main.cpp
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
    int reps = 5;
    fs::path scan;
    std::string only;
    bool perMetric = false;
    const char* usage =
        "usage: bench_grippers [--reps N] [--scan FILE] [--gripper NAME] [--per-metric]\n"
        "  --reps N        repetitions per row, the median is reported (default 5)\n"
        "  --scan FILE     the real scan (default: ChineseDragon-10kv.off from libcgal-demo)\n"
        "  --gripper NAME  only parallel_jaw, vacuum or three_finger\n"
        "  --per-metric    also time each metric alone on the kept candidates\n"
        "  --set KEY=VALUE change one option (JSON value); repeatable\n";
    std::vector<std::pair<const OptionSpec*, nlohmann::json>> sets;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--reps" && i + 1 < argc)
            reps = std::max(1, std::atoi(argv[++i]));
        else if (a == "--scan" && i + 1 < argc)
            scan = argv[++i];
        else if (a == "--gripper" && i + 1 < argc)
            only = argv[++i];
        else if (a == "--set" && i + 1 < argc) {
            const std::string kv = argv[++i];
            const auto eq = kv.find('=');
            const OptionSpec* spec =
                eq == std::string::npos ? nullptr : findOption(kv.substr(0, eq));
            if (!spec) {
                std::cerr << "bench_grippers: --set needs KEY=VALUE with an option key, got '" << kv
                          << "'\n";
                return 2;
            }
            try {
                const nlohmann::json v = nlohmann::json::parse(kv.substr(eq + 1));
                validateOption(*spec, v);
                sets.push_back({spec, v});
            } catch (const std::exception& e) {
                std::cerr << "bench_grippers: --set " << kv << ": " << e.what() << "\n";
                return 2;
            }
        } else if (a == "--per-metric")
            perMetric = true;
        else {
            std::cerr << usage;
            return a == "--help" || a == "-h" ? 0 : 2;
        }
    }
    if (scan.empty())
        scan = cgalMesh("ChineseDragon-10kv.off");
    std::vector<std::pair<ObjectSource, double>> objects; // source, mesh.fit_size
    for (const auto& src : demoObjects())
        objects.push_back({src, 0.0});
    if (scan.empty())
        std::cerr << "bench_grippers: ChineseDragon-10kv.off not found (install libcgal-demo); "
                     "skipped\n";
    else
        objects.push_back({{scan.stem().string(), scan, ""}, 0.1});

    const std::vector<BenchGripper> grippers = {
        {"parallel_jaw",
         {"force_closure", "min_friction", "epsilon", "robust_force_closure", "com_distance"}},
        {"vacuum", {"seal_quality", "wrench_resistance", "com_distance"}},
        {"three_finger", {"force_closure", "epsilon", "robust_force_closure", "com_distance"}},
    };
    std::printf("GraspForge bench_grippers: 1000 Poisson samples, default gripper parameters, "
                "max_candidates 1000, %u hardware threads, median of %d runs\n\n",
                std::thread::hardware_concurrency(), reps);
    for (const auto& [spec, v] : sets)
        std::printf("--set %s=%s\n", spec->key.c_str(), v.dump().c_str());
    std::printf("%-14s %-24s %6s | %8s %8s %8s | %7s %7s %6s %6s\n", "gripper", "object", "tris",
                "select", "metrics", "total", "passed", "kept", "early", "in/cl");
    for (const BenchGripper& g : grippers) {
        if (!only.empty() && g.type != only)
            continue;
        for (const auto& [src, fit] : objects) {
            Config cfg;
            cfg.gripper.type = g.type;
            cfg.metrics.enabled = g.metrics;
            cfg.mesh.fit_size = fit;
            for (const auto& [spec, v] : sets)
                spec->set(cfg, v);
            ObjectSession s(src);
            const auto obj = s.prepared(cfg);
            s.samples(cfg);
            std::vector<double> tsel, tev, ttot;
            long long passed = 0, kept = 0;
            bool early = false;
            int in = -1;
            for (int r = 0; r < reps; ++r) {
                // A negligible change of selection.* invalidates the cached selection: each run
                // recomputes on the same samples.
                cfg.selection.early_stop = 4.0 + 1e-9 * r;
                const auto sel = s.selection(cfg);
                tsel.push_back(s.timing.select);
                tev.push_back(s.timing.evaluate);
                ttot.push_back(s.timing.select + s.timing.evaluate);
                passed = sel->survivedBeforeCap;
                kept = (long long)sel->candidates.size();
                early = sel->earlyStopped;
                if (r == 0) {
                    const gf::Gripper* gr = findGripper(g.type);
                    const double cl = g.type == "three_finger" ? cfg.gripper.three_finger.clearance
                                                               : cfg.gripper.parallel_jaw.clearance;
                    if (gr && g.type != "vacuum") {
                        in = bodiesInside(*gr, sel->candidates, cfg, *obj->scene, cl);
                    }
                }
            }
            const std::string name = src.name + (fit > 0 ? " (0.1 m)" : "");
            std::printf("%-14s %-24s %6d | %8.4f %8.4f %8.4f | %7lld %7lld %6s %6d\n",
                        g.type.c_str(), name.c_str(), obj->mesh.report.triangles, median(tsel),
                        median(tev), median(ttot), passed, kept, early ? "yes" : "no", in);
            if (perMetric) {
                // Each metric alone on the same candidates: only metrics.* changes, so the
                // session re-evaluates without re-selecting (a negligible change of a
                // robust_force_closure sigma forces each repetition to recompute).
                std::printf("%-14s", "");
                for (const std::string& m : g.metrics) {
                    Config one = cfg;
                    one.metrics.enabled = {m};
                    std::vector<double> t;
                    for (int r = 0; r < reps; ++r) {
                        one.metrics.robust_force_closure.position_sigma =
                            cfg.metrics.robust_force_closure.position_sigma * (1 + 1e-12 * r);
                        s.selection(one);
                        t.push_back(s.timing.evaluate);
                    }
                    std::printf("  %s %.4f", m.c_str(), median(t));
                }
                std::printf("\n");
            }
            std::fflush(stdout);
        }
    }
    std::printf("\nseconds per object; select = the gripper's filters, early stop and cap; metrics "
                "= its metrics on the kept candidates\n");
    return 0;
}
