#include "core/dataset/Manifest.h"

#include "core/common/Sha256.h"
#include "core/dataset/Records.h"
#include "core/options/Options.h"
#include "internal/JsonOut.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <unistd.h>

namespace gf {

namespace fs = std::filesystem;

std::string shardInputsDigest(const std::vector<std::string>& sortedIds) {
    std::string all;
    for (const auto& id : sortedIds)
        (all += id) += '\n';
    return sha256Hex(all);
}

ManifestHeader manifestHeader(const Config& cfg, LabelFormat labels) {
    ManifestHeader h;
    h.generatorVersion = GRASPFORGE_VERSION;
    h.labels = labels;
    h.indent = cfg.export_.json_indent;
    h.config = configToJson(resolvedConfig(cfg));
    h.metrics = metricCatalogue(cfg);
    h.camera = cameraRecord(cfg);
    h.grippers = nlohmann::json::object();
    h.grippers[cfg.gripper.type] = gripperRecord(cfg);
    return h;
}

void writeManifest(const fs::path& file, const Config& cfg,
                   const std::vector<ObjectSummary>& objects,
                   const std::vector<FailureRecord>& failures, bool complete, LabelFormat labels,
                   const ShardRecord* shard) {
    writeManifest(file, manifestHeader(cfg, labels), objects, failures, complete, shard);
}

void writeManifest(const fs::path& file, const ManifestHeader& header,
                   const std::vector<ObjectSummary>& objects,
                   const std::vector<FailureRecord>& failures, bool complete,
                   const ShardRecord* shard) {
    fs::path tmp = file;
    tmp += temporarySuffix();
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f)
        throw WriteError(file.string() + ": cannot write (" + std::strerror(errno) + ")");
    bool ok = true;
    int err = 0;
    {
        detail::JsonOut out(
            [&](std::string_view s) {
                if (ok && std::fwrite(s.data(), 1, s.size(), f) != s.size()) {
                    ok = false;
                    err = errno;
                }
            },
            header.indent);
        ManifestTotals t;
        t.objects = (long long)objects.size();
        t.failed = (long long)failures.size();
        for (const auto& o : objects) {
            t.candidates += o.counts.candidates;
            t.images += o.counts.views;
            t.viewGrasps += o.counts.viewGrasps;
        }
        out.beginObject();
        out.field("format", kDatasetFormat).field("version", kDatasetVersion);
        out.field("layout", "manifest");
        out.key("generator").beginObject();
        out.field("name", "graspforge").field("version", header.generatorVersion);
        out.endObject();
        out.field("complete", complete);
        if (shard) {
            out.key("shard").beginObject();
            out.field("index", shard->index).field("count", shard->count);
            out.field("inputs", shard->inputs).field("inputs_sha256", shard->inputsSha256);
            out.key("ids").beginArray();
            for (const auto& id : shard->ids)
                out.value(id);
            out.endArray();
            out.key("command").beginArray();
            for (const auto& a : shard->command)
                out.value(a);
            out.endArray();
            out.endObject();
        }
        out.field("label_format", labelFormatName(header.labels));
        out.field("config", header.config);
        out.field("metrics", header.metrics);
        out.field("camera", header.camera);
        out.field("grippers", header.grippers);
        out.key("totals").beginObject();
        out.field("objects", t.objects).field("failed", t.failed);
        out.field("candidates", t.candidates).field("images", t.images);
        out.field("view_grasps", t.viewGrasps);
        out.endObject();
        out.key("objects").beginArray();
        for (const auto& o : objects) {
            out.beginObject();
            out.field("id", o.id).field("name", o.name).field("source", o.source);
            out.field("sha256", o.sha256);
            out.field("candidates", o.counts.candidates).field("kept", o.counts.kept);
            out.field("pruned", o.counts.pruned).field("reviewed", o.counts.reviewed);
            out.field("views", o.counts.views).field("view_grasps", o.counts.viewGrasps);
            out.key("labels").beginObject();
            out.field("path", o.label.path).field("size", o.label.size);
            out.field("sha256", o.label.sha256);
            out.endObject();
            out.key("images").beginArray();
            for (const auto& p : o.images)
                out.value(p);
            out.endArray();
            out.endObject();
        }
        out.endArray();
        out.key("failures").beginArray();
        for (const auto& x : failures) {
            out.beginObject();
            out.field("id", x.id).field("name", x.name).field("source", x.source);
            out.field("error", x.error);
            out.endObject();
        }
        out.endArray();
        out.endObject();
        out.finish();
    }
    if (ok && std::fflush(f) != 0) {
        ok = false;
        err = errno;
    }
    if (ok && ::fsync(fileno(f)) != 0) {
        ok = false;
        err = errno;
    }
    if (std::fclose(f) != 0 && ok) {
        ok = false;
        err = errno;
    }
    if (!ok) {
        std::remove(tmp.c_str());
        throw WriteError(file.string() + ": write failed (" + std::strerror(err ? err : EIO) + ")");
    }
    std::error_code ec;
    fs::rename(tmp, file, ec);
    if (ec) {
        std::remove(tmp.c_str());
        throw WriteError(file.string() + ": cannot be put in place (" + ec.message() + ")");
    }
}

void writeEmptyManifest(const fs::path& file, const Config& cfg, LabelFormat labels,
                        const ShardRecord* shard) {
    writeManifest(file, cfg, {}, {}, false, labels, shard);
}

} // namespace gf
