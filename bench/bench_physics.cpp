// Physics trials (simulated_success, docs/DESIGN.md 3.4): trials per second on the demo shapes and
// a concave real scan, with the collision model (hull or decomposition) timed separately and
// the trial time split into the settle phase and the hold phase.
//
//   build/bench/bench_physics [--candidates N] [--reps N] [--scan FILE] [--threads N]
//                             [--no-demos] [--set KEY=VALUE]...
//
// Candidates come from the parallel-jaw selection at the default config (1000 samples).
#include "BenchUtil.h"

#include "core/metrics/Metric.h"
#include "core/options/Options.h"
#include "core/pipeline/ObjectSession.h"

#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

using namespace gf;
using gf::bench::cgalMesh;
using gf::bench::median;

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double timeTrials(std::vector<GraspCandidate> cands, const ObjectSession& session,
                  const PreparedObject& obj, const CollisionModel& model, const Config& cfg,
                  std::map<std::string, int>* results, double* ratio) {
    (void)session;
    MetricContext ctx{obj.mesh, *obj.scene, cfg, 1};
    ctx.physics = &model;
    const auto t0 = std::chrono::steady_clock::now();
    evaluateMetrics(cands, cfg.gripper.type, ctx);
    const double s = secondsSince(t0);
    if (results) {
        double sum = 0;
        for (const GraspCandidate& c : cands) {
            sum += c.metrics.at("simulated_success");
            for (const TrialOutcome& t : c.trials)
                ++(*results)[t.result];
        }
        *ratio = cands.empty() ? 0 : sum / double(cands.size());
    }
    return s;
}

} // namespace

int main(int argc, char** argv) {
    int candidates = 1000, reps = 1, threads = 0;
    std::filesystem::path scan;
    Config base;
    bool demos = true;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--candidates" && i + 1 < argc)
            candidates = std::max(1, std::atoi(argv[++i]));
        else if (a == "--reps" && i + 1 < argc)
            reps = std::max(1, std::atoi(argv[++i]));
        else if (a == "--threads" && i + 1 < argc)
            threads = std::max(1, std::atoi(argv[++i]));
        else if (a == "--scan" && i + 1 < argc)
            scan = argv[++i];
        else if (a == "--no-demos")
            demos = false;
        else if (a == "--set" && i + 1 < argc) {
            if (!bench::applySet(base, argv[++i]))
                return 2;
        } else {
            std::fprintf(a == "--help" || a == "-h" ? stdout : stderr,
                         "usage: bench_physics [--candidates N] [--reps N] [--scan FILE] "
                         "[--threads N] [--no-demos] [--set KEY=VALUE]...\n"
                         "  --candidates N  candidates per object (default 1000)\n"
                         "  --reps N        repetitions, the median is reported (default 1)\n"
                         "  --scan FILE     concave real scan (default: ChineseDragon-10kv.off "
                         "from libcgal-demo, 20k triangles, fit to 0.1 m)\n"
                         "  --threads N     TBB threads (default: all cores)\n"
                         "  --no-demos      only the scan\n"
                         "  --set K=V       override an option (repeatable), e.g.\n"
                         "                  --set physics.collision=hacd\n");
            return a == "--help" || a == "-h" ? 0 : 2;
        }
    }
    std::unique_ptr<tbb::global_control> limit;
    if (threads > 0)
        limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      threads);
    if (scan.empty())
        scan = cgalMesh("ChineseDragon-10kv.off");

    std::vector<std::pair<ObjectSource, double>> objects;
    if (demos)
        for (const ObjectSource& s : demoObjects())
            objects.push_back({s, 0.0});
    if (!scan.empty())
        objects.push_back({ObjectSource{scan.stem().string(), scan, ""}, 0.1});

    std::printf("%-22s %7s %6s %6s %9s %6s %9s %9s %9s %10s %7s\n", "object", "tris", "model",
                "pieces", "model_s", "cands", "trials", "total_s", "settle_s", "trials/s", "ratio");
    for (auto& [src, fit] : objects) {
        Config cfg = base;
        cfg.mesh.fit_size = fit;
        cfg.selection.max_candidates = candidates;
        cfg.metrics.enabled = {"simulated_success"};
        ObjectSession session(src);
        std::shared_ptr<const PreparedObject> obj;
        try {
            obj = session.prepared(cfg);
        } catch (const std::exception& e) {
            std::printf("%-22s skipped: %s\n", src.name.c_str(), e.what());
            continue;
        }
        auto sel = session.filtered(cfg);
        std::vector<GraspCandidate> cands = sel->candidates;
        if ((int)cands.size() > candidates)
            cands.resize(std::size_t(candidates));
        // The collision model, built fresh each repetition (the disk cache off; the session
        // would cache it too).
        std::vector<double> modelTimes;
        std::shared_ptr<const CollisionModel> model;
        Config uncached = cfg;
        uncached.physics.collision_cache = false;
        for (int r = 0; r < reps; ++r) {
            const auto t0 = std::chrono::steady_clock::now();
            model = CollisionModel::build(obj->mesh, uncached);
            modelTimes.push_back(secondsSince(t0));
        }
        std::vector<double> total, settle;
        std::map<std::string, int> results;
        double ratio = 0;
        for (int r = 0; r < reps; ++r) {
            total.push_back(
                timeTrials(cands, session, *obj, *model, cfg, r == 0 ? &results : nullptr, &ratio));
            Config settleOnly = cfg;
            settleOnly.physics.hold_time = 0;
            settle.push_back(
                timeTrials(cands, session, *obj, *model, settleOnly, nullptr, nullptr));
        }
        const long long trials = (long long)cands.size() * (long long)gravityDirections(cfg).size();
        std::printf("%-22s %7zu %6s %6zu %9.3f %6zu %9lld %9.2f %9.2f %10.0f %7.3f\n",
                    src.name.c_str(), obj->mesh.mesh.faces.size(), model->kind().c_str(),
                    model->pieces().size(), median(modelTimes), cands.size(), trials, median(total),
                    median(settle), double(trials) / median(total), ratio);
        std::printf("%-22s outcomes:", "");
        for (const auto& [k, v] : results)
            std::printf(" %s %d", k.c_str(), v);
        std::printf("\n");
        std::fflush(stdout);
    }
    return 0;
}
