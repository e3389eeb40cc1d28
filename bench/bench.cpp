// bench: per-stage timings and throughput of the engine on fixed inputs, paper settings.
//   build/bench/bench [--reps N] [--scan FILE.off] [--no-curve] [--labels]
// Objects: the three demo shapes, and a real scan (CGAL's ChineseDragon-10kv, 20k triangles,
// and bunny00, 75k, from libcgal-demo's data.tar.gz) scaled to a 0.1 m largest extent. Prints
// the median of N repetitions for each stage, then the selection time against the sample count.
// --labels instead writes each object's label file in JSON and in HDF5 (size, write time).
// Never a pass/fail test: results go to docs/PERFORMANCE.md by hand.
#include "BenchUtil.h"
#include "core/common/Rng.h"
#include "core/dataset/ImageIO.h"
#include "core/dataset/LabelFile.h"
#include "core/dataset/Records.h"
#include "core/mesh/Mesh.h"
#include "core/options/Options.h"
#include "core/pipeline/ObjectSession.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

struct StageTimes {
    std::vector<double> load, prepare, sample, select, evaluate, render, write, total;
    long long candidates = 0, grasps = 0, triangles = 0;
};

void runObject(const ObjectSource& src, const Config& cfg, int reps, StageTimes& st) {
    for (int r = 0; r < reps; ++r) {
        const auto t0 = Clock::now();
        ObjectSession s(src);
        auto obj = s.prepared(cfg);
        auto samples = s.samples(cfg);
        auto sel = s.selection(cfg);
        double render = 0, write = 0;
        long long grasps = 0;
        const fs::path label = fs::temp_directory_path() / "graspforge-bench-label.json";
        const auto tl = Clock::now();
        auto writer = LabelWriter::create(LabelFormat::Json, label);
        writer->begin(
            {src.name, src.name, src.sourceLabel(), obj->sha256, "bench", cfg.gripper.type},
            objectRecord(obj->scale, obj->mesh, *samples, *sel), sel->candidates);
        write += since(tl);
        for (int v = 0; v < cfg.render.views; ++v) {
            const auto tr = Clock::now();
            auto view = s.view(cfg, v);
            render += since(tr);
            const auto tw = Clock::now();
            const std::string png = encodePng16(view->noisy.depth, view->noisy.width,
                                                view->noisy.height, cfg.export_.depth_scale);
            writer->addView(v, {"x.png", "", "", "", ""}, view->pose.T_world_camera,
                            cfg.render.noise, view->grasps);
            write += since(tw);
            grasps += (long long)view->grasps.size();
            (void)png;
        }
        const auto tw = Clock::now();
        writer->finish({}, {});
        write += since(tw);
        fs::remove(label);
        st.total.push_back(since(t0));
        st.load.push_back(s.timing.load);
        st.prepare.push_back(s.timing.prepare);
        st.sample.push_back(s.timing.sample);
        st.select.push_back(s.timing.select);
        st.evaluate.push_back(s.timing.evaluate);
        st.render.push_back(render);
        st.write.push_back(write);
        st.candidates = (long long)sel->candidates.size();
        st.grasps = grasps;
        st.triangles = obj->mesh.report.triangles;
    }
}

/// One object's label file written in both formats from the same (cached) views: size and the
/// median write time (open to close, as the exporter writes it).
void labelFormats(const std::string& name, const ObjectSource& src, const Config& cfg, int reps) {
    ObjectSession s(src);
    auto obj = s.prepared(cfg);
    auto samples = s.samples(cfg);
    auto sel = s.selection(cfg);
    for (int v = 0; v < cfg.render.views; ++v)
        s.view(cfg, v); // rendered once, outside the timing
    const nlohmann::json record = objectRecord(obj->scale, obj->mesh, *samples, *sel);
    std::printf("%-26s %6zu", name.c_str(), sel->candidates.size());
    for (LabelFormat f : {LabelFormat::Json, LabelFormat::Hdf5}) {
        const fs::path file =
            fs::temp_directory_path() / (std::string("graspforge-bench-label") + labelExtension(f));
        std::vector<double> t;
        for (int r = 0; r < reps; ++r) {
            const auto t0 = Clock::now();
            auto writer = LabelWriter::create(f, file);
            writer->begin({name, name, src.sourceLabel(), obj->sha256, "bench", cfg.gripper.type},
                          record, sel->candidates);
            for (int v = 0; v < cfg.render.views; ++v) {
                auto view = s.view(cfg, v);
                writer->addView(v, {"x.png", "", "", "", ""}, view->pose.T_world_camera,
                                cfg.render.noise, view->grasps);
            }
            writer->finish({}, {});
            t.push_back(since(t0));
        }
        std::error_code ec;
        const auto size = fs::file_size(file, ec);
        std::printf(" | %9.1f %8.2f", double(size) / 1024.0, 1000.0 * median(t));
        fs::remove(file, ec);
    }
    std::printf("\n");
    std::fflush(stdout);
}

} // namespace

int main(int argc, char** argv) {
    mallopt(M_MMAP_THRESHOLD, 64 << 20); // as graspforge's main(): see app/main.cpp
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
    int reps = 5;
    bool curve = true, labels = false;
    std::vector<std::pair<std::string, fs::path>> scans;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--reps" && i + 1 < argc)
            reps = std::max(1, std::atoi(argv[++i]));
        else if (a == "--scan" && i + 1 < argc)
            scans.push_back({fs::path(argv[i + 1]).stem().string(), argv[i + 1]}), ++i;
        else if (a == "--no-curve")
            curve = false;
        else if (a == "--labels")
            labels = true;
        else {
            std::cerr << "usage: bench [--reps N] [--scan FILE] [--no-curve] [--labels]\n";
            return 2;
        }
    }
    if (scans.empty()) {
        for (const char* name : {"ChineseDragon-10kv.off", "bunny00.off"}) {
            const fs::path f = cgalMesh(name);
            if (f.empty())
                std::cerr << "bench: " << name << " not found (install libcgal-demo); skipped\n";
            else
                scans.push_back({fs::path(name).stem().string(), f});
        }
    }
    const Config paper; // the defaults are the paper's settings
    if (labels) {
        std::printf("Label files of one object, paper settings (%d views), median of %d writes\n\n",
                    paper.render.views, reps);
        std::printf("%-26s %6s | %9s %8s | %9s %8s\n", "object", "cands", "JSON KiB", "ms",
                    "HDF5 KiB", "ms");
        for (const auto& src : demoObjects())
            labelFormats(src.name, src, paper, reps);
        for (const auto& [name, file] : scans) {
            Config cfg = paper;
            cfg.mesh.fit_size = 0.1;
            labelFormats(name + " (0.1 m)", {name, file, ""}, cfg, reps);
        }
        return 0;
    }
    std::printf(
        "GraspForge bench: paper settings (Poisson %d samples, %d views %dx%d, parallel jaw,"
        " metrics:",
        paper.sampling.count, paper.render.views, paper.camera.width, paper.camera.height);
    for (const auto& m : paper.metrics.enabled)
        std::printf(" %s", m.c_str());
    std::printf("), %u hardware threads, median of %d runs\n\n",
                std::thread::hardware_concurrency(), reps);
    std::printf("%-22s %7s %6s | %7s %7s %7s %7s %7s %7s %7s | %7s | %6s %7s\n", "object", "tris",
                "cands", "load", "prepare", "sample", "select", "metrics", "render", "write",
                "total", "grasps", "obj/s");
    auto row = [](const std::string& name, const StageTimes& st) {
        const double total = median(st.total);
        std::printf(
            "%-22s %7lld %6lld | %7.4f %7.4f %7.4f %7.4f %7.4f %7.4f %7.4f | %7.4f | %6lld %7.2f\n",
            name.c_str(), st.triangles, st.candidates, median(st.load), median(st.prepare),
            median(st.sample), median(st.select), median(st.evaluate), median(st.render),
            median(st.write), total, st.grasps, total > 0 ? 1.0 / total : 0.0);
        std::fflush(stdout);
    };
    for (const auto& src : demoObjects()) {
        StageTimes st;
        runObject(src, paper, reps, st);
        row(src.name, st);
    }
    for (const auto& [name, file] : scans) {
        Config cfg = paper;
        cfg.mesh.fit_size = 0.1;
        StageTimes st;
        runObject({name, file, ""}, cfg, reps, st);
        row(name + " (0.1 m)", st);
    }
    std::printf("\nstage columns in seconds; render = 10 depth images with visibility labels; "
                "write = PNG encoding + the JSON label file\n");

    if (curve && !scans.empty()) {
        const auto& [name, file] = scans.front();
        std::printf("\nScaling with the sample count on %s (0.1 m), poisson sampling:\n",
                    name.c_str());
        std::printf("%8s | %8s %8s %8s | %10s %8s %8s\n", "samples", "sample", "select", "metrics",
                    "pairs", "kept", "us/sample");
        Config cfg = paper;
        cfg.mesh.fit_size = 0.1;
        ObjectSession s({name, file, ""});
        s.prepared(cfg);
        for (int n : {1000, 2000, 5000, 10000, 20000}) {
            cfg.sampling.count = n;
            std::vector<double> ts, tl, te;
            long long pairs = 0, kept = 0;
            for (int r = 0; r < std::max(1, reps / 2); ++r) {
                cfg.sampling.seed = r; // fresh samples each repetition (the mesh stays cached)
                auto sel = s.selection(cfg);
                ts.push_back(s.timing.sample);
                tl.push_back(s.timing.select);
                te.push_back(s.timing.evaluate);
                pairs = sel->funnel.empty() ? 0 : sel->funnel.front().out;
                kept = (long long)sel->candidates.size();
            }
            std::printf("%8d | %8.4f %8.4f %8.4f | %10lld %8lld %8.2f\n", n, median(ts), median(tl),
                        median(te), pairs, kept, 1e6 * median(tl) / n);
            std::fflush(stdout);
        }
    }
    return 0;
}
