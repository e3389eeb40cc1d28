// The review benchmarks' dataset (bench_review, bench_gui): one real export of the cube with up to
// 1000 candidates, its label file written under `n` ids with a manifest listing them, so that a
// dataset of n x ~1000 candidates takes seconds to build instead of n exports.
#pragma once

#include "core/dataset/LabelFile.h"
#include "core/dataset/Manifest.h"
#include "core/dataset/Publish.h"
#include "core/pipeline/BatchExporter.h"

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace gf::bench {

/// Export one demo shape with up to 1000 candidates, then list its label file under `n` ids.
inline void makeReviewDataset(const std::filesystem::path& root, int n, const std::string& labels,
                              Config& cfg) {
    cfg.selection.max_candidates = 1000;
    cfg.export_.labels = labels;
    ObjectSource src;
    src.name = "cube";
    src.builtin = "cube";
    ExportOptions opts;
    opts.output = root;
    runExport(cfg, {src}, opts);
    const LabelFormat f = labelFormatFromName(labels);
    namespace fs = std::filesystem;
    const fs::path base = root / labelPath("cube", f);
    LabelData d = readLabels(base);
    std::vector<ObjectSummary> objects;
    for (int k = 0; k < n; ++k) {
        char id[32];
        std::snprintf(id, sizeof id, "obj%04d", k);
        d.summary.identity.id = id;
        const std::string rel = labelPath(id, f);
        fs::create_directories((root / rel).parent_path());
        writeLabelFile(d, f, root / rel, cfg.export_.json_indent);
        ObjectSummary s;
        s.id = id;
        s.name = id;
        s.source = "builtin:cube";
        s.sha256 = d.summary.identity.sha256;
        s.counts = d.summary.counts;
        s.label.path = rel;
        fileDigest(root / rel, s.label.size, s.label.sha256);
        for (const auto& file : d.summary.files)
            s.images.push_back(file.path);
        objects.push_back(s);
    }
    fs::remove(base);
    writeManifest(root / "dataset.json", cfg, objects, {}, true, f);
}

} // namespace gf::bench
