#include "core/pipeline/BatchExporter.h"

#include "core/common/Error.h"
#include "core/common/FileUtil.h"
#include "core/common/Sha256.h"
#include "core/dataset/DatasetWriter.h"
#include "core/dataset/ImageIO.h"
#include "core/options/Options.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <unistd.h>

namespace gf {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

bool isListFile(const fs::path& p) {
    const std::string e = lower(p.extension().string());
    return e == ".txt" || e == ".lst";
}

bool isMeshFile(const fs::path& p) {
    const std::string e = lower(p.extension().string());
    const auto& exts = meshExtensions();
    return std::find(exts.begin(), exts.end(), e) != exts.end();
}

void addPath(const fs::path& p, const std::string& origin, std::vector<fs::path>& out, int depth) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
        std::vector<fs::path> found;
        for (auto it = fs::recursive_directory_iterator(
                 p, fs::directory_options::skip_permission_denied, ec);
             !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
            // Everything named like a mesh is an object, whatever it is: a directory, FIFO,
            // device, socket or dangling link then fails with loadMesh's description of it
            // instead of silently vanishing from the batch (directories are searched as well).
            // No status query here: a dangling link's error would end the scan.
            if (isMeshFile(it->path()))
                found.push_back(it->path());
        }
        out.insert(out.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(p, ec)) {
        if (isListFile(p) && depth == 0) {
            std::ifstream in(p);
            std::string line;
            int lineNo = 0;
            while (std::getline(in, line)) {
                ++lineNo;
                const auto b = line.find_first_not_of(" \t\r");
                if (b == std::string::npos || line[b] == '#')
                    continue;
                const auto e = line.find_last_not_of(" \t\r");
                fs::path entry = line.substr(b, e - b + 1);
                if (entry.is_relative())
                    entry = p.parent_path() / entry;
                addPath(entry, p.string() + ":" + std::to_string(lineNo), out, depth + 1);
            }
        } else {
            out.push_back(p);
        }
    } else {
        throw ConfigError(origin + ": input \"" + p.string() + "\" does not exist");
    }
}

/// Content digest of an object, as PreparedObject::sha256 will be (for resume checks).
std::string objectDigest(const ObjectSource& src, const Config& cfg) {
    if (!src.builtin.empty()) {
        ObjectSession s(src);
        return s.prepared(cfg)->sha256;
    }
    // Only regular files are hashed here (reading a FIFO would block); the load names the rest.
    std::error_code ec;
    if (!fs::is_regular_file(src.file, ec))
        return "";
    return sha256File(src.file);
}

std::string viewStem(int view) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%04d", view);
    return buf;
}

struct ObjectOutcome {
    enum { Done, Failed, Resumed, Cancelled } status = Done;
    json object, images;
    json report; ///< timings, not part of the dataset
    std::string error;
    std::vector<std::string> warnings;
    StageSeconds seconds;
    long long candidates = 0, grasps = 0;
};

fs::path recordPath(const fs::path& out, const ObjectSource& src) {
    return out / ".graspforge" / "objects" / (src.name + ".json");
}

std::string recordKey(const Config& cfg, const ObjectSource& src, int index,
                      const std::string& sha) {
    return std::string(GRASPFORGE_VERSION) + ":" + configHash(cfg) + ":" + std::to_string(index) +
           ":" + src.name + ":" + sha;
}

ObjectOutcome exportObject(const Config& cfg, const ObjectSource& src, int index,
                           const ExportOptions& opts) {
    ObjectOutcome res;
    TaskContext task;
    task.cancelFlag = opts.cancel;
    try {
        const std::string sha = objectDigest(src, cfg);
        const std::string key = recordKey(cfg, src, index, sha);
        const fs::path rec = recordPath(opts.output, src);
        if (opts.resume && fs::exists(rec)) {
            try {
                const json r = json::parse(readFile(rec));
                if (r.value("key", "") == key) {
                    res.status = ObjectOutcome::Resumed;
                    res.object = r.at("object");
                    res.images = r.at("images");
                    res.candidates = (long long)res.object.at("candidates").size();
                    for (const auto& im : res.images)
                        res.grasps += (long long)im.at("grasps").size();
                    return res;
                }
            } catch (const std::exception&) {
                // An unreadable record is simply redone.
            }
        }
        ObjectSession session(src);
        auto obj = session.prepared(cfg, task);
        res.warnings = obj->mesh.report.warnings;
        auto samples = session.samples(cfg, task);
        auto sel = session.selection(cfg, task);
        res.seconds.load = session.timing.load;
        res.seconds.prepare = session.timing.prepare;
        res.seconds.sample = session.timing.sample;
        res.seconds.select = session.timing.select;
        res.seconds.collision = session.timing.collision;
        res.seconds.evaluate = session.timing.evaluate;
        res.object = objectRecord({index, src.name, src.sourceLabel(), obj->sha256, obj->scale},
                                  obj->mesh, *samples, *sel);
        res.candidates = (long long)sel->candidates.size();
        res.images = json::array();
        const fs::path depthDir = opts.output / "depth" / src.name;
        const fs::path pointsDir = opts.output / "points" / src.name;
        fs::create_directories(depthDir);
        if (cfg.export_.points)
            fs::create_directories(pointsDir);
        const CameraIntrinsics K = CameraIntrinsics::fromConfig(cfg.camera);
        for (int v = 0; v < cfg.render.views; ++v) {
            task.checkCancel();
            auto view = session.view(cfg, v, task);
            res.seconds.render += view->renderSeconds;
            res.seconds.label += view->labelSeconds;
            const auto tw = std::chrono::steady_clock::now();
            ViewFiles files;
            const std::string stem = viewStem(v);
            const std::string rel = "depth/" + src.name + "/" + stem;
            auto writeDepth = [&](const DepthImage& img, const std::string& suffix,
                                  std::string& png, std::string& exr) {
                if (cfg.export_.png) {
                    png = rel + suffix + ".png";
                    writeFileAtomic(opts.output / png, encodePng16(img.depth, img.width, img.height,
                                                                   cfg.export_.depth_scale));
                }
                if (cfg.export_.exr) {
                    exr = rel + suffix + ".exr";
                    writeExr(opts.output / exr, img.depth, img.width, img.height);
                }
            };
            writeDepth(view->noisy, "", files.png, files.exr);
            if (cfg.export_.clean_depth && cfg.render.noise != "none")
                writeDepth(view->clean, "_clean", files.cleanPng, files.cleanExr);
            if (cfg.export_.points) {
                files.points = "points/" + src.name + "/" + stem + ".npy";
                writeFileAtomic(
                    opts.output / files.points,
                    encodeNpyFloat32(organizedPointCloud(view->noisy, K), {K.height, K.width, 3}));
            }
            res.seconds.write += since(tw);
            res.images.push_back(
                imageRecord(index, src.name, cfg, view->pose, view->grasps, files, *sel));
            res.grasps += (long long)view->grasps.size();
        }
        // Timings go to report.json only: dataset.json must be byte-identical across runs.
        json funnel = json::array();
        for (const auto& f : sel->funnel)
            funnel.push_back(
                {{"filter", f.name}, {"in", f.in}, {"out", f.out}, {"seconds", f.seconds}});
        res.report = {{"name", src.name},
                      {"seconds",
                       {{"load", res.seconds.load},
                        {"prepare", res.seconds.prepare},
                        {"sample", res.seconds.sample},
                        {"select", res.seconds.select},
                        {"collision", res.seconds.collision},
                        {"evaluate", res.seconds.evaluate},
                        {"render", res.seconds.render},
                        {"label", res.seconds.label},
                        {"write", res.seconds.write},
                        {"total", res.seconds.total()}}},
                      {"funnel", funnel}};
        const auto tw = std::chrono::steady_clock::now();
        fs::create_directories(rec.parent_path());
        writeFileAtomic(rec, json({{"key", key},
                                   {"object", res.object},
                                   {"images", res.images},
                                   {"report", res.report}})
                                 .dump());
        res.seconds.write += since(tw);
    } catch (const Cancelled&) {
        res.status = ObjectOutcome::Cancelled;
    } catch (const std::exception& e) {
        res.status = ObjectOutcome::Failed;
        res.error = e.what();
    }
    return res;
}

/// Temporary files of records whose writer was killed (see writeFileAtomic) are dropped.
void removeStaleTemporaries(const fs::path& dir) {
    std::error_code ec;
    for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator();
         it.increment(ec))
        if (it->path().filename().string().find(".tmp.") != std::string::npos)
            fs::remove(it->path(), ec);
}

} // namespace

StageSeconds& StageSeconds::operator+=(const StageSeconds& o) {
    load += o.load;
    prepare += o.prepare;
    sample += o.sample;
    select += o.select;
    collision += o.collision;
    evaluate += o.evaluate;
    render += o.render;
    label += o.label;
    write += o.write;
    return *this;
}

const std::vector<std::string>& meshExtensions() {
    static const std::vector<std::string> e = {".obj", ".stl", ".ply", ".off", ".gltf",
                                               ".glb", ".dae", ".fbx", ".3ds"};
    return e;
}

std::vector<ObjectSource> collectInputs(const std::vector<std::string>& args) {
    std::vector<fs::path> paths;
    for (const auto& a : args)
        addPath(a, "--input", paths, 0);
    std::sort(paths.begin(), paths.end());
    paths.erase(std::unique(paths.begin(), paths.end()), paths.end());
    std::vector<ObjectSource> out;
    std::map<std::string, int> used;
    for (const auto& p : paths) {
        std::string name = p.stem().string();
        for (char& c : name)
            if (!(std::isalnum((unsigned char)c) || c == '-' || c == '_' || c == '.'))
                c = '_';
        if (name.empty())
            name = "object";
        // Same stem in two folders: suffix the later ones by their rank (input order is sorted,
        // so names are stable for a given input set).
        const int n = used[name]++;
        if (n > 0)
            name += "-" + std::to_string(n + 1);
        out.push_back({name, p, ""});
    }
    return out;
}

void checkOutputWritable(const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec)
        throw IoError("output folder " + dir.string() + ": cannot be created (" + ec.message() +
                      ")");
    if (!fs::is_directory(dir))
        throw IoError("output folder " + dir.string() + ": exists and is not a folder");
    const fs::path probe = dir / (".graspforge-write-test." + std::to_string(::getpid()));
    std::FILE* f = std::fopen(probe.c_str(), "wb");
    if (!f)
        throw IoError("output folder " + dir.string() + ": not writable (" + std::strerror(errno) +
                      ")");
    std::fclose(f);
    fs::remove(probe, ec);
}

ExportSummary runExport(const Config& cfg, const std::vector<ObjectSource>& objects,
                        const ExportOptions& opts) {
    const auto t0 = std::chrono::steady_clock::now();
    checkOutputWritable(opts.output);
    removeStaleTemporaries(opts.output / ".graspforge" / "objects");
    ExportSummary sum;
    sum.objects = int(objects.size());
    std::vector<ObjectOutcome> outcomes(objects.size());
    std::mutex mu;
    int finished = 0;
    const int jobs =
        opts.jobs > 0 ? opts.jobs : int(std::max(1u, std::thread::hardware_concurrency()));
    tbb::task_arena arena(jobs);
    arena.execute([&] {
        tbb::parallel_for(std::size_t(0), objects.size(), [&](std::size_t i) {
            if (opts.cancel && opts.cancel->load()) {
                outcomes[i].status = ObjectOutcome::Cancelled;
                return;
            }
            if (opts.onEvent)
                opts.onEvent({ExportEvent::Started,
                              int(i),
                              int(objects.size()),
                              objects[i].name,
                              "",
                              {},
                              finished});
            outcomes[i] = exportObject(cfg, objects[i], int(i), opts);
            const ObjectOutcome& o = outcomes[i];
            std::lock_guard<std::mutex> lock(mu);
            ++finished;
            if (o.status == ObjectOutcome::Cancelled)
                return;
            if (opts.onEvent) {
                ExportEvent ev{ExportEvent::Finished,
                               int(i),
                               int(objects.size()),
                               objects[i].name,
                               "",
                               o.warnings,
                               finished};
                if (o.status == ObjectOutcome::Failed) {
                    ev.kind = ExportEvent::Failed;
                    ev.message = o.error;
                } else {
                    ev.kind = o.status == ObjectOutcome::Resumed ? ExportEvent::Skipped
                                                                 : ExportEvent::Finished;
                    ev.message = std::to_string(o.candidates) + " candidates, " +
                                 std::to_string(o.images.size()) + " images, " +
                                 std::to_string(o.grasps) + " grasps";
                }
                opts.onEvent(ev);
            }
            if (opts.onProgress)
                opts.onProgress(double(finished) /
                                double(std::max<std::size_t>(1, objects.size())));
        });
    });

    json objs = json::array(), images = json::array(), failures = json::array(),
         report = json::array();
    for (std::size_t i = 0; i < objects.size(); ++i) {
        ObjectOutcome& o = outcomes[i];
        switch (o.status) {
        case ObjectOutcome::Cancelled:
            sum.cancelled = true;
            continue;
        case ObjectOutcome::Failed:
            ++sum.failed;
            sum.failures.push_back({objects[i].name, o.error});
            failures.push_back({{"object", objects[i].name},
                                {"source", objects[i].sourceLabel()},
                                {"error", o.error}});
            continue;
        case ObjectOutcome::Resumed:
            ++sum.resumed;
            [[fallthrough]];
        case ObjectOutcome::Done:
            ++sum.done;
            break;
        }
        sum.candidates += o.candidates;
        sum.images += (long long)o.images.size();
        sum.grasps += o.grasps;
        sum.seconds += o.seconds;
        objs.push_back(std::move(o.object));
        for (auto& im : o.images)
            images.push_back(std::move(im));
        if (!o.report.is_null())
            report.push_back(std::move(o.report));
    }
    if (opts.cancel && opts.cancel->load())
        sum.cancelled = true;
    const json doc = datasetDocument(cfg, objs, images, failures, !sum.cancelled);
    sum.dataset = opts.output / "dataset.json";
    writeFileAtomic(sum.dataset, serializeDataset(doc, cfg.export_.json_indent), true);
    sum.wallSeconds = since(t0);
    const json rep = {{"wall_seconds", sum.wallSeconds},
                      {"jobs", jobs},
                      {"objects", report},
                      {"note", "wall-clock timings of the last run; dataset.json holds no timings "
                               "so that it is byte-identical across runs"}};
    writeFileAtomic(opts.output / "report.json", rep.dump(1) + "\n");
    return sum;
}

} // namespace gf
