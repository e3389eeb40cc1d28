// Review at scale (docs/PERFORMANCE.md, "Review"): a dataset of N objects x ~1000 candidates
// (one real export of a demo shape, its label file copied under N ids with a manifest listing
// them), then the review's operations through the core: open (manifest + every label file),
// a rule over all objects, undo, and save (after a rule that changed every object, and after a
// change of one object).
//
//     bench_review [--objects N] [--reps R] [--labels json|hdf5] [--keep DIR]
#include "BenchUtil.h"
#include "ReviewBenchData.h"

#include "core/dataset/LabelFile.h"
#include "core/dataset/Manifest.h"
#include "core/dataset/Publish.h"
#include "core/dataset/Review.h"
#include "core/pipeline/BatchExporter.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

using namespace gf;
using bench::seconds;
namespace fs = std::filesystem;

namespace {} // namespace

int main(int argc, char** argv) {
    int n = 100, reps = 5;
    std::string labels = "json", keep;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--objects" && i + 1 < argc)
            n = std::atoi(argv[++i]);
        else if (a == "--reps" && i + 1 < argc)
            reps = std::atoi(argv[++i]);
        else if (a == "--labels" && i + 1 < argc)
            labels = argv[++i];
        else if (a == "--keep" && i + 1 < argc)
            keep = argv[++i];
        else {
            std::fprintf(stderr, "usage: bench_review [--objects N] [--reps R] [--labels "
                                 "json|hdf5] [--keep DIR]\n");
            return 2;
        }
    }
    const fs::path root = keep.empty()
                              ? fs::temp_directory_path() / ("graspforge-bench-review-" + labels)
                              : fs::path(keep);
    fs::remove_all(root);
    Config cfg;
    std::printf("building %d objects (%s labels) in %s ...\n", n, labels.c_str(), root.c_str());
    const double build = seconds([&] { bench::makeReviewDataset(root, n, labels, cfg); });
    std::vector<double> tOpen, tRule, tApply, tUndo, tSaveAll, tSaveOne;
    long long candidates = 0, matched = 0;
    for (int r = 0; r < reps; ++r) {
        ReviewDataset ds;
        tOpen.push_back(seconds([&] { ds = ReviewDataset::open(root); }));
        candidates = ds.counts().candidates;
        ReviewAction a;
        tRule.push_back(seconds([&] {
            const ReviewRule rule = ds.parseRule("epsilon < 0.05 or width > 0.045");
            a = ds.pruneWhere(rule);
        }));
        matched = (long long)a.changes.size();
        tApply.push_back(seconds([&] { ds.apply(a); }));
        tUndo.push_back(seconds([&] { ds.revert(a); }));
        ds.apply(a);
        ReviewSaveOptions so;
        so.by = "bench";
        tSaveAll.push_back(seconds([&] { ds.save(so); }));
        // One click in one object: only its label file and the manifest are written.
        ds.apply(ds.setPruned({{n / 2, 0}}, !ds.pruned({n / 2, 0})));
        tSaveOne.push_back(seconds([&] { ds.save(so); }));
        // Back to a fresh dataset for the next repetition.
        ds.revert(a);
        ds.apply(ds.setPruned({{n / 2, 0}}, false));
        ds.save(so);
    }
    auto ms = [](const std::vector<double>& v) { return bench::median(v) * 1000; };
    std::printf("dataset: %d objects, %lld candidates (%s), built in %.1f s; rule matches %lld\n",
                n, candidates, labels.c_str(), build, matched);
    std::printf("median of %d (ms): open %.0f | rule over all %.1f | apply %.1f | undo %.1f | "
                "save after the rule (%d label files) %.0f | save after one click %.0f\n",
                reps, ms(tOpen), ms(tRule), ms(tApply), ms(tUndo), n, ms(tSaveAll), ms(tSaveOne));
    if (keep.empty())
        fs::remove_all(root);
    return 0;
}
