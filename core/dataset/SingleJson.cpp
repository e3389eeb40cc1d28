#include "core/dataset/SingleJson.h"

#include "core/common/Error.h"
#include "core/common/FileUtil.h"
#include "core/dataset/LabelFile.h"
#include "core/dataset/Publish.h"
#include "core/dataset/Records.h"
#include "internal/JsonOut.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <unistd.h>
#include <unordered_map>

namespace gf {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

void vec(detail::JsonOut& out, const Vec3& v, double q) {
    out.beginArray().value(roundTo(v.x(), q)).value(roundTo(v.y(), q)).value(roundTo(v.z(), q));
    out.endArray();
}

void mat(detail::JsonOut& out, const Mat4& m) {
    out.beginArray();
    for (int r = 0; r < 4; ++r) {
        out.beginArray();
        for (int c = 0; c < 4; ++c)
            out.value(roundTo(m(r, c), quantum::kMatrix));
        out.endArray();
    }
    out.endArray();
}

void metrics(detail::JsonOut& out, const std::map<std::string, double>& m) {
    out.beginObject();
    for (const auto& [k, v] : m)
        out.field(k, v); // NaN -> null
    out.endObject();
}

struct Entry {
    fs::path label;
    std::string id, name;
};

} // namespace

SingleJsonStats writeSingleJson(const fs::path& datasetDir, const fs::path& destDir, int indent) {
    const fs::path src = fs::weakly_canonical(datasetDir);
    std::error_code ec;
    fs::create_directories(destDir, ec);
    if (ec)
        throw WriteError(destDir.string() + ": cannot create folder (" + ec.message() + ")");
    const fs::path dst = fs::weakly_canonical(destDir);
    if (src == dst)
        throw IoError(destDir.string() + ": the single-file JSON cannot go into the dataset "
                                         "folder itself (its dataset.json is the manifest); "
                                         "choose another folder");
    json manifest;
    {
        std::ifstream in(src / "dataset.json", std::ios::binary);
        if (!in)
            throw IoError((src / "dataset.json").string() + ": cannot be opened for reading");
        try {
            manifest = json::parse(in);
        } catch (const std::exception& e) {
            throw IoError((src / "dataset.json").string() + ": not valid JSON (" + e.what() + ")");
        }
    }
    if (manifest.value("format", "") != kDatasetFormat ||
        manifest.value("layout", "") != "manifest")
        throw IoError((src / "dataset.json").string() +
                      ": not a GraspForge manifest (format graspforge-dataset, layout manifest)");
    std::vector<Entry> entries;
    for (const json& o : manifest.at("objects")) {
        const FileRecord rec{o.at("labels").at("path").get<std::string>(),
                             o.at("labels").at("size").get<long long>(),
                             o.at("labels").at("sha256").get<std::string>()};
        if (!fileMatches(src, rec))
            throw IoError((src / rec.path).string() +
                          ": missing, or does not match its size and SHA-256 in the manifest");
        entries.push_back(
            {src / rec.path, o.at("id").get<std::string>(), o.at("name").get<std::string>()});
    }
    const std::string prefix = src.lexically_relative(dst).generic_string();
    auto relPath = [&](const std::string& p) {
        return prefix.empty() || prefix == "." ? p : prefix + "/" + p;
    };

    const fs::path file = dst / "dataset.json";
    fs::path tmp = file;
    tmp += temporarySuffix();
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f)
        throw WriteError(file.string() + ": cannot write (" + std::strerror(errno) + ")");
    bool ok = true;
    int err = 0;
    SingleJsonStats st;
    try {
        detail::JsonOut out(
            [&](std::string_view s) {
                if (ok && std::fwrite(s.data(), 1, s.size(), f) != s.size()) {
                    ok = false;
                    err = errno;
                }
            },
            indent);
        out.beginObject();
        out.field("format", kDatasetFormat).field("version", kDatasetVersion);
        out.field("layout", "single-file");
        for (const char* k : {"generator", "complete", "config", "metrics", "camera", "grippers"})
            if (manifest.contains(k))
                out.field(k, manifest[k]);
        out.key("objects").beginArray();
        for (const Entry& e : entries) {
            const LabelData d = readLabels(e.label);
            out.beginObject();
            out.field("id", d.summary.identity.id).field("name", d.summary.identity.name);
            out.field("source", d.summary.identity.source);
            out.field("sha256", d.summary.identity.sha256);
            for (auto it = d.object.begin(); it != d.object.end(); ++it)
                out.field(it.key(), it.value());
            out.key("candidates").beginArray();
            for (std::size_t i = 0; i < d.candidates.size(); ++i) {
                const GraspCandidate& c = d.candidates[i];
                out.beginObject();
                out.field("id", c.id);
                out.key("contacts").beginArray();
                for (const Vec3& p : c.contacts)
                    vec(out, p, quantum::kPosition);
                out.endArray();
                out.key("normals").beginArray();
                for (const Vec3& n : c.normals)
                    vec(out, n, quantum::kUnit);
                out.endArray();
                out.key("center");
                vec(out, c.center, quantum::kPosition);
                out.key("axis");
                vec(out, c.axis, quantum::kUnit);
                out.key("approach");
                vec(out, c.approach, quantum::kUnit);
                out.key("T_object_gripper");
                mat(out, d.T_object_gripper[i]);
                if (!c.mode.empty())
                    out.field("width", c.width).field("mode", c.mode);
                out.key("free_approaches").beginArray();
                for (int k : c.freeApproaches)
                    out.value(k);
                out.endArray();
                out.key("metrics");
                metrics(out, c.metrics);
                if (!c.trials.empty()) {
                    out.key("trials").beginArray();
                    for (const TrialOutcome& t : c.trials) {
                        out.beginObject();
                        out.key("gravity");
                        vec(out, t.gravity, quantum::kUnit);
                        out.field("success", t.success).field("result", t.result);
                        out.field("translation", t.translation).field("rotation", t.rotation);
                        out.endObject();
                    }
                    out.endArray();
                }
                out.field("status", c.status).field("reviewed", d.reviewed[i] != 0);
                out.endObject();
            }
            out.endArray();
            out.endObject();
            ++st.objects;
        }
        out.endArray();
        out.key("images").beginArray();
        for (const Entry& e : entries) {
            const LabelData d = readLabels(e.label);
            for (const LabelView& v : d.views) {
                const Isometry Twc(v.T_world_camera);
                const Isometry Tcw = Twc.inverse();
                out.beginObject();
                out.field("file", relPath(v.files.primary()));
                auto opt = [&](const char* k, const std::string& p) {
                    if (!p.empty())
                        out.field(k, relPath(p));
                };
                opt("png", v.files.png);
                opt("exr", v.files.exr);
                opt("points", v.files.points);
                opt("clean_png", v.files.cleanPng);
                opt("clean_exr", v.files.cleanExr);
                out.field("object_id", e.id).field("object", e.name).field("view", v.index);
                out.key("T_world_camera");
                mat(out, v.T_world_camera);
                out.field("noise", v.noise);
                out.key("grasps").beginArray();
                for (std::size_t g = 0; g < v.candidates.size(); ++g) {
                    const int row = v.candidates[g];
                    if (row < 0 || std::size_t(row) >= d.candidates.size())
                        throw IoError(e.label.string() + ": view " + std::to_string(v.index) +
                                      " names candidate row " + std::to_string(row) + " of " +
                                      std::to_string(d.candidates.size()));
                    const GraspCandidate& c = d.candidates[std::size_t(row)];
                    out.beginObject();
                    out.field("candidate", c.id);
                    out.key("contacts").beginArray();
                    for (const Vec3& p : c.contacts)
                        vec(out, Tcw * p, quantum::kPosition);
                    out.endArray();
                    out.key("normals").beginArray();
                    for (const Vec3& n : c.normals)
                        vec(out, Tcw.linear() * n, quantum::kUnit);
                    out.endArray();
                    out.key("center");
                    vec(out, Tcw * c.center, quantum::kPosition);
                    out.key("axis");
                    vec(out, Tcw.linear() * c.axis, quantum::kUnit);
                    out.key("approach");
                    vec(out, Tcw.linear() * c.approach, quantum::kUnit);
                    out.key("T_camera_gripper");
                    mat(out, (Tcw * Isometry(d.T_object_gripper[std::size_t(row)])).matrix());
                    out.key("pixels").beginArray();
                    for (const Vec2& p : v.pixels[g])
                        out.beginArray().value(p.x()).value(p.y()).endArray();
                    out.endArray();
                    out.key("visible").beginArray();
                    for (char b : v.visible[g])
                        out.value(b != 0);
                    out.endArray();
                    if (!c.mode.empty())
                        out.field("width", c.width);
                    out.key("metrics");
                    metrics(out, c.metrics);
                    out.field("status", c.status);
                    out.endObject();
                    ++st.grasps;
                }
                out.endArray();
                out.endObject();
                ++st.images;
            }
        }
        out.endArray();
        out.field("failures", manifest.value("failures", json::array()));
        out.endObject();
        out.finish();
    } catch (...) {
        std::fclose(f);
        std::remove(tmp.c_str());
        throw;
    }
    if (ok && std::fflush(f) != 0) {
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
    renameFile(tmp, file);
    return st;
}

} // namespace gf
