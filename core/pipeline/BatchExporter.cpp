#include "core/pipeline/BatchExporter.h"

#include "core/common/Error.h"
#include "core/common/FileUtil.h"
#include "core/common/Sha256.h"
#include "core/dataset/GripperBodyFile.h"
#include "core/dataset/ImageIO.h"
#include "core/dataset/Manifest.h"
#include "core/dataset/Names.h"
#include "core/dataset/OutputLock.h"
#include "core/dataset/Publish.h"
#include "core/dataset/Records.h"
#include "core/dataset/Review.h"
#include "core/options/Options.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <sys/resource.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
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

/// One mesh found on the command line: the file, and the folder argument it was found under
/// (empty when it was named directly).
struct Found {
    fs::path file;
    fs::path root;
    fs::path relative; ///< to root; the file name when named directly
};

void addPath(const fs::path& p, const std::string& origin, std::vector<Found>& out, int depth) {
    std::error_code ec;
    const std::string what = describeNonRegular(p);
    if (!what.empty()) {
        std::error_code e2;
        if (!fs::exists(fs::symlink_status(p, e2)))
            throw ConfigError(origin + ": input \"" + displayUtf8(p.string()) +
                              "\" does not exist");
        throw ConfigError(origin + ": input \"" + displayUtf8(p.string()) + "\" is " + what +
                          ", not a mesh file or folder");
    }
    if (fs::is_directory(p, ec)) {
        for (auto it = fs::recursive_directory_iterator(
                 p, fs::directory_options::skip_permission_denied, ec);
             !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
            // Everything named like a mesh is an object, whatever it is: a directory (searched
            // as well), FIFO, device, socket or dangling link then fails with loadMesh's
            // description of it instead of silently vanishing from the batch. No status query
            // here: a dangling link's error would end the scan.
            if (!isMeshFile(it->path()))
                continue;
            out.push_back({it->path(), p, it->path().lexically_relative(p)});
        }
    } else if (isListFile(p) && depth == 0) {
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
            addPath(entry, displayUtf8(p.string()) + ":" + std::to_string(lineNo), out, depth + 1);
        }
    } else {
        out.push_back({p, {}, p.filename()});
    }
}

std::string viewStem(int view) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%04d", view);
    return buf;
}

/// File names the exporter writes into depth/<id>/ and points/<id>/.
bool isViewFileName(const std::string& n) {
    static const std::regex re(R"(^[0-9]{4,}(_clean)?\.(png|exr|npy)$)");
    return std::regex_match(n, re);
}

std::string resumeKey(const Config& cfg, const std::string& id, const std::string& sha) {
    return std::string("graspforge ") + GRASPFORGE_VERSION + "; labels " + kDatasetVersion +
           "; config " + configHash(cfg) + "; id " + id + "; content " + sha;
}

struct ObjectOutcome {
    enum { Pending, Done, Failed, Resumed, Cancelled, WriteFailed } status = Pending;
    ObjectSummary summary;
    json report; ///< timings, not part of the dataset
    std::string error;
    std::vector<std::string> warnings;
    StageSeconds seconds;
};

/// The object's summary from a verified label file, or false when it cannot be reused.
bool tryResume(const fs::path& out, const std::string& labelRel, const std::string& key,
               const std::string& id, ObjectSummary& sum) {
    const fs::path file = out / labelRel;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
        return false;
    LabelSummary s;
    try {
        s = readLabelSummary(file);
    } catch (const std::exception&) {
        return false; // unreadable or truncated: redone
    }
    if (s.identity.resumeKey != key || s.identity.id != id)
        return false;
    for (const FileRecord& f : s.files)
        if (!fileMatches(out, f))
            return false;
    FileRecord label{labelRel, 0, ""};
    if (!fileDigest(file, label.size, label.sha256))
        return false;
    sum.id = id;
    sum.name = s.identity.name;
    sum.source = s.identity.source;
    sum.sha256 = s.identity.sha256;
    sum.counts = s.counts;
    sum.label = label;
    for (const FileRecord& f : s.files)
        sum.images.push_back(f.path);
    return true;
}

/// Remove view files of an earlier run of this object that the new label does not list.
void removeUnlisted(const fs::path& dir, const std::set<std::string>& keep) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        return;
    for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator();
         it.increment(ec)) {
        const std::string n = it->path().filename().string();
        std::error_code e2;
        if (it->is_regular_file(e2) && isViewFileName(n) && !keep.count(n))
            fs::remove(it->path(), e2);
    }
}

/// Reviewed label files under OUT/labels that this run would replace or drop from the manifest:
/// every one, except (with --resume) those of input objects that will be reused unchanged.
void refuseToLoseReview(const Config& cfg, const std::vector<ObjectSource>& objects,
                        const ExportOptions& opts, LabelFormat format) {
    if (opts.overwriteReview)
        return;
    const fs::path labels = opts.output / "labels";
    std::error_code ec;
    if (!fs::is_directory(labels, ec))
        return;
    std::map<std::string, const ObjectSource*> byId;
    for (const auto& o : objects)
        byId[o.datasetId()] = &o;
    std::vector<std::string> conflicts;
    std::size_t count = 0;
    for (auto it = fs::recursive_directory_iterator(labels, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        std::error_code e2;
        const std::string name = it->path().filename().string();
        if (!it->is_regular_file(e2) || isTemporaryName(name))
            continue;
        const std::string ext = it->path().extension().string();
        if (ext != ".json" && ext != ".h5")
            continue;
        LabelSummary s;
        try {
            s = readLabelSummary(it->path());
        } catch (const std::exception&) {
            continue; // not a label file we wrote: the run does not read it either
        }
        if (s.counts.pruned == 0 && s.counts.reviewed == 0)
            continue;
        const std::string id = s.identity.id;
        const std::string rel = labelPath(id, format);
        if (opts.resume && byId.count(id) && fs::equivalent(it->path(), opts.output / rel, e2)) {
            try {
                ObjectSummary keep;
                const std::string key = resumeKey(cfg, id, contentDigest(*byId[id]));
                if (tryResume(opts.output, rel, key, id, keep))
                    continue; // reused as it is: its review stays
            } catch (const std::exception&) {
            }
        }
        if (++count <= 5)
            conflicts.push_back(fs::relative(it->path(), opts.output, e2).generic_string() + " (" +
                                std::to_string(s.counts.pruned) + " pruned, " +
                                std::to_string(s.counts.reviewed) + " reviewed)");
    }
    if (count == 0)
        return;
    std::string list;
    for (const auto& c : conflicts)
        list += (list.empty() ? "" : ", ") + c;
    if (count > conflicts.size())
        list += " and " + std::to_string(count - conflicts.size()) + " more";
    throw ReviewedLabelsError(
        "output folder " + displayUtf8(opts.output.string()) + " holds reviewed labels that this " +
        "export would replace: " + list +
        ". Export into another folder, or pass --overwrite-review to replace them (--resume " +
        "keeps the review of objects whose config and mesh are unchanged)");
}

struct Shared {
    const Config& cfg;
    const ExportOptions& opts;
    LabelFormat format;
    std::atomic<bool> abort{false}; ///< a write failed: stop starting objects
};

ObjectOutcome exportObject(const ObjectSource& src, int index, int total, Shared& sh) {
    const Config& cfg = sh.cfg;
    const ExportOptions& opts = sh.opts;
    const std::string id = src.datasetId();
    ObjectOutcome res;
    TaskContext task;
    task.cancelFlag = opts.cancel;
    std::string stage = "load";
    if (opts.onEvent)
        task.onProgress = [&](double f) {
            ExportEvent ev{ExportEvent::Progress, index, total, id, "", {}, 0};
            ev.stage = stage;
            ev.fraction = f;
            opts.onEvent(ev);
        };
    auto setStage = [&](const char* s) {
        stage = s;
        task.progress(-1);
    };
    try {
        if (!src.file.empty()) {
            const std::string what = describeNonRegular(src.file);
            if (!what.empty())
                throw MeshError(displayUtf8(src.file.string()) + ": is " + what +
                                ", not a mesh file");
        }
        // Hashed once: the resume key needs it before the load, and the session takes it over.
        const auto th = std::chrono::steady_clock::now();
        const std::string sha = contentDigest(src);
        const double hashSeconds = since(th);
        const std::string key = resumeKey(cfg, id, sha);
        const std::string labelRel = labelPath(id, sh.format);
        const std::string otherRel =
            labelPath(id, sh.format == LabelFormat::Json ? LabelFormat::Hdf5 : LabelFormat::Json);
        if (opts.resume && tryResume(opts.output, labelRel, key, id, res.summary)) {
            res.status = ObjectOutcome::Resumed;
            return res;
        }
        ObjectSession session(src);
        if (!sha.empty())
            session.setContentDigest(sha);
        setStage("load");
        auto obj = session.prepared(cfg, task);
        res.warnings = obj->mesh.report.warnings;
        for (auto& w : sizeWarnings(cfg, obj->mesh.mesh, obj->scale))
            res.warnings.push_back(std::move(w));
        setStage("sample");
        auto samples = session.samples(cfg, task);
        setStage("select");
        session.filtered(cfg, task);
        setStage("metrics");
        auto sel = session.selection(cfg, task);
        res.seconds.load = session.timing.load + hashSeconds; // reading the file is loading
        res.seconds.prepare = session.timing.prepare;
        res.seconds.sample = session.timing.sample;
        res.seconds.select = session.timing.select;
        res.seconds.collision = session.timing.collision;
        res.seconds.evaluate = session.timing.evaluate;

        ObjectPublisher pub(opts.output);
        LabelIdentity who{id,
                          src.name.empty() ? id : src.name,
                          src.sourceLabel(),
                          obj->sha256,
                          key,
                          cfg.gripper.type};
        auto writer =
            LabelWriter::create(sh.format, pub.recordTemporary(labelRel), cfg.export_.json_indent);
        // The inspector's live review, carried by candidate id.
        std::vector<GraspCandidate> reviewedCands;
        std::vector<char> reviewed;
        const std::map<long long, std::uint8_t>* overlay = nullptr;
        if (opts.review)
            if (const auto it = opts.review->find(id); it != opts.review->end())
                overlay = &it->second;
        if (overlay) {
            reviewedCands = sel->candidates;
            for (auto& c : reviewedCands) {
                const auto st = overlay->find((long long)c.id);
                const std::uint8_t bits = st == overlay->end() ? 0 : st->second;
                c.status = (bits & kReviewPruned) ? "pruned" : "kept";
                reviewed.push_back((bits & kReviewReviewed) ? 1 : 0);
            }
        }
        const std::vector<GraspCandidate>& cands = overlay ? reviewedCands : sel->candidates;
        LabelExtras extras;
        if (overlay)
            extras.reviewed = &reviewed;
        writer->begin(who, objectRecord(obj->scale, obj->mesh, *samples, *sel), cands, extras);
        const CameraIntrinsics K = CameraIntrinsics::fromConfig(cfg.camera);
        LabelCounts counts;
        counts.candidates = (long long)cands.size();
        for (const auto& c : cands)
            (c.status == "pruned" ? counts.pruned : counts.kept) += 1;
        for (char r : reviewed)
            counts.reviewed += r ? 1 : 0;
        counts.views = cfg.render.views;
        const std::string depthDir = "depth/" + id + "/";
        const std::string pointsDir = "points/" + id + "/";
        setStage("render");
        for (int v = 0; v < cfg.render.views; ++v) {
            task.checkCancel();
            if (sh.abort.load())
                throw Cancelled();
            task.progress(double(v) / double(cfg.render.views));
            auto view = session.view(cfg, v, task);
            res.seconds.render += view->renderSeconds;
            res.seconds.label += view->labelSeconds;
            const auto tw = std::chrono::steady_clock::now();
            ViewFiles files;
            const std::string stem = viewStem(v);
            auto writeDepth = [&](const DepthImage& img, const std::string& suffix,
                                  std::string& png, std::string& exr) {
                if (cfg.export_.png) {
                    png = depthDir + stem + suffix + ".png";
                    pub.stage(png, encodePng16(img.depth, img.width, img.height,
                                               cfg.export_.depth_scale));
                }
                if (cfg.export_.exr) {
                    exr = depthDir + stem + suffix + ".exr";
                    pub.stageWith(exr, [&](const fs::path& p) {
                        writeExr(p, img.depth, img.width, img.height);
                    });
                }
            };
            writeDepth(view->noisy, "", files.png, files.exr);
            if (cfg.export_.clean_depth && cfg.render.noise != "none")
                writeDepth(view->clean, "_clean", files.cleanPng, files.cleanExr);
            if (cfg.export_.points) {
                files.points = pointsDir + stem + ".npy";
                pub.stage(files.points, encodeNpyFloat32(organizedPointCloud(view->noisy, K),
                                                         {K.height, K.width, 3}));
            }
            writer->addView(v, files, view->pose.T_world_camera, cfg.render.noise, view->grasps);
            counts.viewGrasps += (long long)view->grasps.size();
            res.seconds.write += since(tw);
            session.dropView(v); // streamed: no view stays in memory
        }
        const auto tw = std::chrono::steady_clock::now();
        task.checkCancel();
        writer->finish(pub.files(), counts);
        writer.reset();
        // Commit: the old label goes first (so no label ever lists files of another run), then
        // the images take their final names, then the new label.
        for (const std::string& rel : {labelRel, otherRel}) {
            std::error_code ec;
            fs::remove(opts.output / rel, ec);
            if (ec)
                throw WriteError((opts.output / rel).string() + ": cannot be replaced (" +
                                 ec.message() + ")");
        }
        pub.publishFiles();
        pub.publishRecord(labelRel);
        std::set<std::string> keep;
        for (const FileRecord& f : pub.files())
            keep.insert(fs::path(f.path).filename().string());
        removeUnlisted(opts.output / depthDir, keep);
        removeUnlisted(opts.output / pointsDir, keep);
        res.summary.id = id;
        res.summary.name = who.name;
        res.summary.source = who.source;
        res.summary.sha256 = who.sha256;
        res.summary.counts = counts;
        res.summary.label.path = labelRel;
        if (!fileDigest(opts.output / labelRel, res.summary.label.size, res.summary.label.sha256))
            throw WriteError((opts.output / labelRel).string() + ": cannot be read back");
        for (const FileRecord& f : pub.files())
            res.summary.images.push_back(f.path);
        res.seconds.write += since(tw);
        res.status = ObjectOutcome::Done;
        // Timings go to report.json only: the dataset must be byte-identical across runs.
        json funnel = json::array();
        for (const auto& f : sel->funnel)
            funnel.push_back(
                {{"filter", f.name}, {"in", f.in}, {"out", f.out}, {"seconds", f.seconds}});
        res.report = {{"id", id},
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
    } catch (const Cancelled&) {
        res.status = ObjectOutcome::Cancelled;
    } catch (const WriteError& e) {
        res.status = ObjectOutcome::WriteFailed;
        res.error = e.what();
    } catch (const std::exception& e) {
        res.status = ObjectOutcome::Failed;
        res.error = e.what();
    }
    return res;
}

/// Bytes of memory this process may still use: the least of MemAvailable, the address-space
/// limit and the cgroup limit.
double availableMemory() {
    double avail = 0;
    {
        std::ifstream in("/proc/meminfo");
        std::string k;
        double v = 0;
        std::string unit;
        while (in >> k >> v >> unit)
            if (k == "MemAvailable:") {
                avail = v * 1024.0;
                break;
            }
    }
    if (avail <= 0)
        avail = 1e15;
    rlimit rl{};
    if (::getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY)
        avail = std::min(avail, double(rl.rlim_cur));
    std::ifstream cg("/sys/fs/cgroup/memory.max");
    std::string s;
    if (cg >> s && s != "max") {
        try {
            avail = std::min(avail, std::stod(s));
        } catch (const std::exception&) {
        }
    }
    return avail;
}

std::string megabytes(double b) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f MB", b / 1e6);
    return buf;
}

double peakRssMb() {
    rusage ru{};
    ::getrusage(RUSAGE_SELF, &ru);
    return double(ru.ru_maxrss) / 1024.0;
}

} // namespace

std::string describeNonRegular(const fs::path& p) {
    std::error_code ec;
    const fs::file_status ls = fs::symlink_status(p, ec);
    if (ec || !fs::exists(ls))
        return ec && ec != std::errc::no_such_file_or_directory
                   ? "unreadable (" + ec.message() + ")"
                   : "nonexistent";
    fs::file_status st = ls;
    if (fs::is_symlink(ls)) {
        st = fs::status(p, ec);
        if (ec) {
            if (ec == std::errc::too_many_symbolic_link_levels)
                return "a symbolic link loop";
            std::error_code e2;
            const fs::path target = fs::read_symlink(p, e2);
            return "a dangling symbolic link (to \"" + displayUtf8(target.string()) + "\")";
        }
    }
    switch (st.type()) {
    case fs::file_type::regular:
    case fs::file_type::directory:
        return "";
    case fs::file_type::fifo:
        return "a FIFO (named pipe)";
    case fs::file_type::character:
        return "a character device";
    case fs::file_type::block:
        return "a block device";
    case fs::file_type::socket:
        return "a socket";
    default:
        return "not a regular file";
    }
}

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
    std::vector<Found> found;
    for (const auto& a : args)
        addPath(a, "--input", found, 0);
    // One entry per file: a file reached several ways keeps the longest relative path (the
    // outermost folder argument), so the choice does not depend on the argument order.
    std::map<std::string, Found> unique;
    for (const Found& f : found) {
        std::error_code ec;
        fs::path canon = fs::weakly_canonical(f.file, ec);
        if (ec)
            canon = fs::absolute(f.file, ec).lexically_normal();
        const std::string k = canon.string();
        auto it = unique.find(k);
        if (it == unique.end()) {
            unique.emplace(k, f);
            continue;
        }
        const auto better = [](const Found& a, const Found& b) {
            const std::string ra = a.relative.string(), rb = b.relative.string();
            if (ra.size() != rb.size())
                return ra.size() > rb.size();
            if (ra != rb)
                return ra < rb;
            return a.root.string() < b.root.string();
        };
        if (better(f, it->second))
            it->second = f;
    }
    // Ids: the relative path without extension; members of a group that collides keep their
    // extension, then get their root folder's name in front. Each rule treats every member of a
    // colliding group alike, so the result is the same for any argument order.
    struct Item {
        Found f;
        std::string id;
        int level = 0;
    };
    std::vector<Item> items;
    for (auto& [k, f] : unique)
        items.push_back({f, objectIdFromPath(f.relative, false), 0});
    for (int level = 1; level <= 2; ++level) {
        std::map<std::string, int> count;
        for (const Item& it : items)
            ++count[it.id];
        bool any = false;
        for (Item& it : items) {
            if (count[it.id] < 2)
                continue;
            any = true;
            it.level = level;
            const std::string withExt = objectIdFromPath(it.f.relative, true);
            if (level == 1)
                it.id = withExt;
            else {
                const std::string rootName = it.f.root.empty()
                                                 ? std::string()
                                                 : it.f.root.lexically_normal().filename().string();
                it.id = (rootName.empty() || rootName == "." ? std::string()
                                                             : escapeIdSegment(rootName) + "/") +
                        withExt;
            }
        }
        if (!any)
            break;
    }
    std::map<std::string, const Item*> byId;
    for (const Item& it : items) {
        auto [pos, fresh] = byId.emplace(it.id, &it);
        if (!fresh)
            throw ConfigError("--input: \"" + displayUtf8(pos->second->f.file.string()) +
                              "\" and \"" + displayUtf8(it.f.file.string()) +
                              "\" would both be object \"" + it.id +
                              "\"; pass their common parent folder instead");
    }
    std::vector<ObjectSource> out;
    for (const auto& [id, it] : byId) {
        ObjectSource s;
        s.name = it->f.file.stem().string();
        if (s.name.empty())
            s.name = id;
        s.file = it->f.file;
        s.id = id;
        out.push_back(std::move(s));
    }
    return out;
}

std::vector<ObjectSource> selectShard(const std::vector<ObjectSource>& all, int index, int count,
                                      ShardRecord& record) {
    if (count < 1)
        throw ConfigError("--shard " + std::to_string(index) + "/" + std::to_string(count) +
                          ": the shard count must be at least 1");
    if (index < 0 || index >= count)
        throw ConfigError("--shard " + std::to_string(index) + "/" + std::to_string(count) +
                          ": the shard index must be in 0 .. " + std::to_string(count - 1));
    std::vector<const ObjectSource*> sorted;
    for (const auto& o : all)
        sorted.push_back(&o);
    std::sort(sorted.begin(), sorted.end(), [](const ObjectSource* a, const ObjectSource* b) {
        return a->datasetId() < b->datasetId();
    });
    std::vector<std::string> ids;
    for (std::size_t k = 0; k < sorted.size(); ++k) {
        ids.push_back(sorted[k]->datasetId());
        if (k > 0 && ids[k] == ids[k - 1])
            throw ConfigError("objects " + displayUtf8(sorted[k - 1]->sourceLabel()) + " and " +
                              displayUtf8(sorted[k]->sourceLabel()) + " have the same id \"" +
                              ids[k] + "\"");
    }
    record = ShardRecord{};
    record.index = index;
    record.count = count;
    record.inputs = (long long)ids.size();
    record.inputsSha256 = shardInputsDigest(ids);
    std::vector<ObjectSource> out;
    for (std::size_t k = std::size_t(index); k < sorted.size(); k += std::size_t(count)) {
        out.push_back(*sorted[k]);
        record.ids.push_back(ids[k]);
    }
    return out;
}

void checkOutputWritable(const fs::path& dir) {
    std::error_code ec;
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
        throw ConfigError("output folder " + displayUtf8(dir.string()) +
                          ": exists and is not a folder");
    fs::create_directories(dir, ec);
    if (ec) {
        // A path through a plain file is a usage error; anything else (read-only, no space,
        // permissions) is an I/O failure.
        fs::path p = dir;
        while (!p.empty() && p != p.parent_path()) {
            p = p.parent_path();
            std::error_code e2;
            if (fs::exists(p, e2)) {
                if (!fs::is_directory(p, e2))
                    throw ConfigError("output folder " + displayUtf8(dir.string()) + ": " +
                                      displayUtf8(p.string()) + " is not a folder");
                break;
            }
        }
        throw WriteError("output folder " + displayUtf8(dir.string()) + ": cannot be created (" +
                         ec.message() + ")");
    }
    const fs::path probe = dir / (".graspforge-write-test" + temporarySuffix());
    writeBytes(probe, "probe");
    fs::remove(probe, ec);
}

void checkMemoryFits(const Config& cfg, int jobs) {
    // Per running object: the clean and noisy depth images, the renderer's and the noise model's
    // scratch of about the same size, the point cloud and the encoded files of one view (views
    // are streamed: no other view is held), plus a fixed allowance for the mesh and candidates.
    const double px = double(cfg.camera.width) * double(cfg.camera.height);
    const bool noisy = cfg.render.noise != "none";
    double perView = px * 4.0 * (noisy ? 4.0 : 2.0);
    if (cfg.export_.points)
        perView += px * 12.0 * 2.0;
    if (cfg.export_.exr)
        perView += px * 4.0;
    perView += px * 2.0 * (cfg.export_.clean_depth ? 2.0 : 1.0);
    const double perJob = perView + 64e6;
    const double need = perJob * double(std::max(1, jobs)) + 100e6;
    const double avail = availableMemory();
    if (need > avail)
        throw ConfigError(
            "render: one view of " + std::to_string(cfg.camera.width) + "x" +
            std::to_string(cfg.camera.height) + " px" + (cfg.export_.points ? " with points" : "") +
            " needs about " + megabytes(perJob) + " per object in flight; " +
            std::to_string(std::max(1, jobs)) + " in parallel need " + megabytes(need) +
            " but only " + megabytes(avail) +
            " are available: lower camera.width/height or --jobs, or turn off export.points");
}

ExportSummary runExport(const Config& cfg, const std::vector<ObjectSource>& objects,
                        const ExportOptions& opts) {
    const auto t0 = std::chrono::steady_clock::now();
    const LabelFormat format = labelFormatFromName(cfg.export_.labels);
    int jobs = opts.jobs > 0 ? opts.jobs : int(std::max(1u, std::thread::hardware_concurrency()));
    jobs = std::max(1, std::min<int>(jobs, int(std::max<std::size_t>(1, objects.size()))));
    // Unique ids, sorted: the processing order and the manifest order.
    std::vector<std::size_t> order(objects.size());
    for (std::size_t i = 0; i < order.size(); ++i)
        order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return objects[a].datasetId() < objects[b].datasetId();
    });
    for (std::size_t k = 0; k < order.size(); ++k) {
        const std::string id = objects[order[k]].datasetId();
        if (!isValidObjectId(id))
            throw ConfigError("object \"" + displayUtf8(id) + "\": not a valid dataset id");
        if (k > 0 && objects[order[k - 1]].datasetId() == id)
            throw ConfigError("objects " + displayUtf8(objects[order[k - 1]].sourceLabel()) +
                              " and " + displayUtf8(objects[order[k]].sourceLabel()) +
                              " have the same id \"" + id + "\"");
    }
    checkMemoryFits(cfg, jobs);
    checkOutputWritable(opts.output);
    OutputLock lock(opts.output);
    ExportSummary sum;
    sum.lockTakenFrom = lock.previousPid();
    sum.staleTemporaries = removeStaleTemporaries(opts.output);
    refuseToLoseReview(cfg, objects, opts, format);
    sum.objects = int(objects.size());
    sum.dataset = opts.output / "dataset.json";
    // Before any object's files change: a manifest that lists nothing and says incomplete. The
    // gripper mesh it records (size and SHA-256) is in place before it.
    writeGripperMesh(opts.output, cfg, sum.dataset);
    writeEmptyManifest(sum.dataset, cfg, format, opts.shard);

    sum.jobs = jobs;
    sum.setupSeconds = since(t0);
    const auto tObjects = std::chrono::steady_clock::now();

    Shared sh{cfg, opts, format};
    std::vector<ObjectOutcome> outcomes(objects.size());
    std::mutex mu;
    int finished = 0;
    auto lastManifest = std::chrono::steady_clock::now();
    std::vector<ObjectSummary> doneSoFar; ///< for the periodic manifest (under mu)
    auto cancelled = [&] { return (opts.cancel && opts.cancel->load()) || sh.abort.load(); };
    tbb::task_arena arena(jobs);
    arena.execute([&] {
        tbb::parallel_for(
            std::size_t(0), order.size(),
            [&](std::size_t k) {
                const std::size_t i = order[k];
                const std::string id = objects[i].datasetId();
                if (cancelled()) {
                    outcomes[i].status = ObjectOutcome::Cancelled;
                    return;
                }
                if (opts.onEvent)
                    opts.onEvent(
                        {ExportEvent::Started, int(k), int(objects.size()), id, "", {}, finished});
                outcomes[i] = exportObject(objects[i], int(k), int(objects.size()), sh);
#ifdef __GLIBC__
                // The object's memory is free again, but scattered between the small records
                // kept per object: glibc's arenas would keep it all (their top is pinned), and
                // the process would grow with every object although its live heap does not
                // (docs/PERFORMANCE.md, "Streaming"). malloc_trim hands the free pages back.
                ::malloc_trim(0);
#endif
                ObjectOutcome& o = outcomes[i];
                if (o.status == ObjectOutcome::WriteFailed)
                    sh.abort.store(true);
                std::lock_guard<std::mutex> guard(mu);
                ++finished;
                if (o.status == ObjectOutcome::Cancelled || o.status == ObjectOutcome::WriteFailed)
                    return;
                if (o.status == ObjectOutcome::Done || o.status == ObjectOutcome::Resumed) {
                    doneSoFar.push_back(o.summary);
                    if (since(lastManifest) > opts.manifestInterval) {
                        std::vector<ObjectSummary> sorted = doneSoFar;
                        std::sort(sorted.begin(), sorted.end(),
                                  [](const ObjectSummary& a, const ObjectSummary& b) {
                                      return a.id < b.id;
                                  });
                        try {
                            writeManifest(sum.dataset, cfg, sorted, {}, false, format, opts.shard);
                        } catch (const WriteError&) {
                            // The final manifest reports the failure.
                        }
                        lastManifest = std::chrono::steady_clock::now();
                    }
                }
                if (opts.onEvent) {
                    ExportEvent ev{ExportEvent::Finished,
                                   int(k),
                                   int(objects.size()),
                                   id,
                                   "",
                                   o.warnings,
                                   finished};
                    if (o.status == ObjectOutcome::Failed) {
                        ev.kind = ExportEvent::Failed;
                        ev.message = o.error;
                    } else {
                        ev.kind = o.status == ObjectOutcome::Resumed ? ExportEvent::Skipped
                                                                     : ExportEvent::Finished;
                        ev.candidates = o.summary.counts.candidates;
                        ev.message = std::to_string(o.summary.counts.candidates) + " candidates, " +
                                     std::to_string(o.summary.counts.views) + " images, " +
                                     std::to_string(o.summary.counts.viewGrasps) + " grasps";
                    }
                    opts.onEvent(ev);
                }
                if (opts.onProgress)
                    opts.onProgress(double(finished) /
                                    double(std::max<std::size_t>(1, objects.size())));
            },
            tbb::simple_partitioner());
    });

    sum.objectsSeconds = since(tObjects);
    const auto tFinish = std::chrono::steady_clock::now();

    std::vector<ObjectSummary> done;
    std::vector<FailureRecord> failures;
    json report = json::array();
    for (std::size_t i : order) {
        ObjectOutcome& o = outcomes[i];
        const ObjectSource& src = objects[i];
        switch (o.status) {
        case ObjectOutcome::Pending:
        case ObjectOutcome::Cancelled:
            sum.cancelled = true;
            continue;
        case ObjectOutcome::WriteFailed:
            if (sum.writeError.empty())
                sum.writeError = o.error;
            continue;
        case ObjectOutcome::Failed:
            ++sum.failed;
            sum.failures.push_back({src.datasetId(), o.error});
            failures.push_back({src.datasetId(), src.name, src.sourceLabel(), o.error});
            continue;
        case ObjectOutcome::Resumed:
            ++sum.resumed;
            [[fallthrough]];
        case ObjectOutcome::Done:
            ++sum.done;
            break;
        }
        sum.candidates += o.summary.counts.candidates;
        sum.images += o.summary.counts.views;
        sum.grasps += o.summary.counts.viewGrasps;
        if (o.summary.counts.candidates == 0)
            sum.noCandidates.push_back(o.summary.id);
        sum.seconds += o.seconds;
        if (!o.report.is_null())
            report.push_back(std::move(o.report));
        done.push_back(std::move(o.summary));
    }
    if (opts.cancel && opts.cancel->load() && sum.writeError.empty())
        sum.cancelled = true;
    if (!sum.writeError.empty())
        sum.cancelled = false; // the run stopped on the write failure, not on a request
    sum.complete = !sum.cancelled && sum.writeError.empty() && sum.done + sum.failed == sum.objects;
    try {
        writeManifest(sum.dataset, cfg, done, failures, sum.complete, format, opts.shard);
        sum.manifestWritten = true;
    } catch (const WriteError& e) {
        if (sum.writeError.empty())
            sum.writeError = e.what();
        sum.complete = false;
    }
    sum.peakRssMb = peakRssMb();
    // The wall-time account (docs/PERFORMANCE.md, "End to end"): what runExport spent before,
    // during and after the objects, the per-stage sums over the objects beside it (they overlap
    // in time when jobs > 1), and the process's start-up before runExport. The finish phase
    // includes this file's own write only up to here; the process's teardown after it is
    // measured from outside.
    const StageSeconds& st = sum.seconds;
    json wall = {{"setup", sum.setupSeconds},
                 {"objects", sum.objectsSeconds},
                 {"finish", since(tFinish)},
                 {"stage_sums",
                  {{"load", st.load},
                   {"prepare", st.prepare},
                   {"sample", st.sample},
                   {"select", st.select},
                   {"collision", st.collision},
                   {"evaluate", st.evaluate},
                   {"render", st.render},
                   {"label", st.label},
                   {"write", st.write},
                   {"total", st.total()}}}};
    if (opts.startupSeconds >= 0)
        wall["startup"] = opts.startupSeconds;
    sum.finishSeconds = since(tFinish);
    sum.wallSeconds = since(t0);
    wall["export"] = sum.wallSeconds;
    const json rep = {{"wall_seconds", sum.wallSeconds},
                      {"wall", wall},
                      {"jobs", jobs},
                      {"peak_rss_mb", sum.peakRssMb},
                      {"objects", report},
                      {"write_error", sum.writeError},
                      {"note", "wall-clock timings of the last run; dataset.json and the label "
                               "files hold no timings so that they are byte-identical"}};
    try {
        writeFileAtomic(opts.output / "report.json",
                        rep.dump(1, ' ', false, json::error_handler_t::replace) + "\n");
    } catch (const IoError&) {
        // Best effort: the summary on stderr says what happened.
    }
    return sum;
}

} // namespace gf
