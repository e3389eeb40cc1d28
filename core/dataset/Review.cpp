#include "core/dataset/Review.h"

#include "core/common/Error.h"
#include "core/common/FileUtil.h"
#include "core/common/Sha256.h"
#include "core/dataset/OutputLock.h"
#include "core/dataset/Publish.h"
#include "core/dataset/Records.h"
#include "internal/JsonOut.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <exception>
#include <fstream>
#include <mutex>
#include <pwd.h>
#include <set>
#include <sstream>
#include <unistd.h>

namespace gf {

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

namespace {

ReviewState stateOf(const GraspCandidate& c, char reviewed) {
    return ReviewState((c.status == "pruned" ? kReviewPruned : 0) |
                       (reviewed ? kReviewReviewed : 0));
}

std::string loginName() {
    if (const char* u = std::getenv("USER"); u && *u)
        return u;
    if (const passwd* pw = ::getpwuid(::getuid()); pw && pw->pw_name)
        return pw->pw_name;
    return "unknown";
}

std::string utcNow() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    ::gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

struct Row : RuleRow {
    const ReviewDataset* ds = nullptr;
    CandidateRef at;
    double number(int f) const override { return ds->number(at, f); }
    std::string_view text(int f) const override { return ds->text(at, f); }
};

} // namespace

ReviewDataset ReviewDataset::open(const fs::path& path) {
    std::error_code ec;
    const fs::path manifest = fs::is_directory(path, ec) ? path / "dataset.json" : path;
    if (!fs::is_regular_file(manifest, ec))
        throw IoError(manifest.string() + ": no dataset manifest there (an export folder holds " +
                      "dataset.json)");
    ReviewDataset ds;
    ds.root_ = manifest.parent_path().empty() ? fs::path(".") : manifest.parent_path();
    const std::string text = readFile(manifest);
    ds.manifestSha_ = sha256Hex(text);
    json m;
    try {
        m = json::parse(text);
    } catch (const std::exception& e) {
        throw IoError(manifest.string() + ": not valid JSON (" + e.what() + ")");
    }
    const std::string where = manifest.string();
    try {
        if (!m.is_object() || m.value("format", "") != kDatasetFormat)
            throw IoError(where + ": not a GraspForge dataset manifest (\"format\" is not \"" +
                          std::string(kDatasetFormat) + "\")");
        const std::string layout = m.value("layout", "");
        if (layout == "single-file")
            throw IoError(where + ": a single-file JSON (graspforge export-json) cannot be " +
                          "reviewed; open the export folder it was written from");
        if (layout != "manifest")
            throw IoError(where + ": \"layout\" is \"" + layout + "\", expected \"manifest\"");
        const std::string version = m.value("version", "");
        if (!isReadableVersion(version))
            throw IoError(where + ": dataset version \"" + version +
                          "\" is not one this build reads (2.0, 2.1)");
        const std::string labelFormat = m.at("label_format").get<std::string>();
        ds.metrics_ = m.value("metrics", json::array());
        ds.config_ = m.value("config", json::object());
        if (m.contains("config") && m["config"].contains("export"))
            ds.indent_ = m["config"]["export"].value("json_indent", -1);
        if (m.contains("grippers") && m["grippers"].is_object() && !m["grippers"].empty())
            ds.gripper_ = m["grippers"].begin().key();
        for (const json& o : m.at("objects")) {
            ReviewObject r;
            r.id = o.at("id").get<std::string>();
            r.name = o.value("name", r.id);
            r.source = o.value("source", "");
            r.sha256 = o.value("sha256", "");
            const json& l = o.at("labels");
            r.label = {l.at("path").get<std::string>(), l.at("size").get<long long>(),
                       l.at("sha256").get<std::string>()};
            r.format = r.label.path.size() > 3 &&
                               r.label.path.compare(r.label.path.size() - 3, 3, ".h5") == 0
                           ? LabelFormat::Hdf5
                           : labelFormatFromName(labelFormat);
            if (r.label.path.empty() || r.label.path.front() == '/' ||
                r.label.path.find("..") != std::string::npos)
                throw IoError(where + ": object \"" + r.id + "\": label path \"" + r.label.path +
                              "\" is not inside the dataset");
            ds.objects_.push_back(std::move(r));
        }
    } catch (const IoError&) {
        throw;
    } catch (const std::exception& e) {
        throw IoError(where + ": malformed manifest (" + e.what() + ")");
    }
    // Label files are independent: read them in parallel, report the first failure by order.
    std::vector<std::string> errors(ds.objects_.size());
    tbb::parallel_for(std::size_t(0), ds.objects_.size(), [&](std::size_t i) {
        ReviewObject& o = ds.objects_[i];
        try {
            const fs::path file = ds.root_ / o.label.path;
            std::error_code e2;
            const auto size = fs::file_size(file, e2);
            if (e2)
                throw IoError(file.string() + ": the label file the manifest lists is missing");
            if ((long long)size != o.label.size)
                throw IoError(file.string() + ": " + std::to_string(size) +
                              " bytes where the manifest records " + std::to_string(o.label.size) +
                              " (changed since the export; rerun it with --resume)");
            if (o.format == LabelFormat::Json) {
                const std::string bytes = readFile(file);
                o.labels = skimJsonLabels(bytes, file.string(), &o.spans);
            } else {
                o.labels = detail::readHdf5Labels(file, true);
            }
            if (o.labels.summary.identity.id != o.id)
                throw IoError(file.string() + ": holds object \"" + o.labels.summary.identity.id +
                              "\", the manifest says \"" + o.id + "\"");
            ds.index(o);
        } catch (const std::exception& e) {
            errors[i] = e.what();
        }
    });
    for (const auto& e : errors)
        if (!e.empty())
            throw IoError(e);
    ds.buildFields();
    ds.full_.resize(ds.objects_.size());
    return ds;
}

std::shared_ptr<const LabelData> ReviewDataset::fullLabels(int object) const {
    const std::lock_guard<std::mutex> lock(*fullMutex_);
    auto& slot = full_.at(std::size_t(object));
    if (slot)
        return slot;
    const ReviewObject& o = objects_[std::size_t(object)];
    const fs::path file = root_ / o.label.path;
    if (o.format == LabelFormat::Json) {
        const std::string bytes = readFile(file);
        if (bytes.size() != o.spans.size || std::hash<std::string_view>()(bytes) != o.spans.hash)
            throw IoError(file.string() + ": changed on disk since the dataset was opened; open "
                                          "it again");
    } else if (!fileMatches(root_, o.label)) {
        throw IoError(file.string() + ": changed on disk since the dataset was opened; open it "
                                      "again");
    }
    LabelData d = readLabels(file);
    if (d.candidates.size() != o.labels.candidates.size())
        throw IoError(file.string() + ": changed on disk since the dataset was opened");
    return slot = std::make_shared<const LabelData>(std::move(d));
}

void ReviewDataset::index(ReviewObject& o) const {
    const LabelData& d = o.labels;
    const std::size_t n = d.candidates.size();
    o.state.resize(n);
    o.views.assign(n, 0);
    o.byId.clear();
    o.byId.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        o.state[i] = stateOf(d.candidates[i], i < d.reviewed.size() ? d.reviewed[i] : 0);
        o.byId[(long long)d.candidates[i].id] = int(i);
    }
    o.saved = o.state;
    for (const LabelView& v : d.views)
        for (const int row : v.candidates) // views name candidate rows
            if (row >= 0 && std::size_t(row) < n)
                ++o.views[std::size_t(row)];
}

void ReviewDataset::buildFields() {
    std::set<std::string> metrics;
    for (const json& m : metrics_)
        if (m.is_object() && m.contains("name"))
            metrics.insert(m["name"].get<std::string>());
    bool width = false;
    for (const auto& o : objects_)
        for (const auto& c : o.labels.candidates) {
            for (const auto& [name, v] : c.metrics)
                metrics.insert(name);
            width = width || !c.mode.empty();
        }
    auto add = [&](std::string name, FieldKind k, RuleField::Kind t = RuleField::Number,
                   std::vector<std::string> values = {}) {
        fields_.push_back({name, t, std::move(values)});
        kinds_.push_back(k);
        metricName_.push_back(k == FieldKind::Metric ? name : std::string());
    };
    for (const auto& name : metrics)
        add(name, FieldKind::Metric);
    if (width || gripper_ == "parallel_jaw") {
        add("width", FieldKind::Width);
        add("mode", FieldKind::Mode, RuleField::Text, {"squeeze", "expand"});
    }
    add("id", FieldKind::Id);
    add("views", FieldKind::Views);
    add("free_approaches", FieldKind::FreeApproaches);
    add("reviewed", FieldKind::Reviewed);
    add("status", FieldKind::Status, RuleField::Text, {"kept", "pruned"});
}

int ReviewDataset::findObject(const std::string& id) const {
    for (std::size_t i = 0; i < objects_.size(); ++i)
        if (objects_[i].id == id)
            return int(i);
    return -1;
}

double ReviewDataset::number(const CandidateRef& at, int field) const {
    const ReviewObject& o = objects_[std::size_t(at.object)];
    const GraspCandidate& c = o.labels.candidates[std::size_t(at.candidate)];
    switch (kinds_[std::size_t(field)]) {
    case FieldKind::Metric: {
        const auto it = c.metrics.find(metricName_[std::size_t(field)]);
        return it == c.metrics.end() ? NAN : it->second;
    }
    case FieldKind::Width:
        return c.mode.empty() ? NAN : c.width;
    case FieldKind::Id:
        return double(c.id);
    case FieldKind::Views:
        return o.views[std::size_t(at.candidate)];
    case FieldKind::FreeApproaches:
        return double(c.freeApproaches.size());
    case FieldKind::Reviewed:
        return reviewed(at) ? 1 : 0;
    case FieldKind::Mode:
    case FieldKind::Status:
        break;
    }
    return NAN;
}

std::string_view ReviewDataset::text(const CandidateRef& at, int field) const {
    const ReviewObject& o = objects_[std::size_t(at.object)];
    switch (kinds_[std::size_t(field)]) {
    case FieldKind::Mode:
        return o.labels.candidates[std::size_t(at.candidate)].mode;
    case FieldKind::Status:
        return pruned(at) ? "pruned" : "kept";
    default:
        return {};
    }
}

ReviewCounts ReviewDataset::counts(int object) const {
    ReviewCounts c;
    for (ReviewState s : objects_[std::size_t(object)].state) {
        ++c.candidates;
        ++((s & kReviewPruned) ? c.pruned : c.kept);
        if (s & kReviewReviewed)
            ++c.reviewed;
    }
    return c;
}

ReviewCounts ReviewDataset::counts() const {
    ReviewCounts t;
    for (std::size_t i = 0; i < objects_.size(); ++i) {
        const ReviewCounts c = counts(int(i));
        t.candidates += c.candidates;
        t.kept += c.kept;
        t.pruned += c.pruned;
        t.reviewed += c.reviewed;
    }
    return t;
}

std::vector<CandidateRef> ReviewDataset::matches(const ReviewRule& rule, int object) const {
    std::vector<CandidateRef> out;
    Row row;
    row.ds = this;
    const int lo = object < 0 ? 0 : object;
    const int hi = object < 0 ? int(objects_.size()) : object + 1;
    for (int o = lo; o < hi; ++o) {
        const int n = int(objects_[std::size_t(o)].state.size());
        for (int c = 0; c < n; ++c) {
            row.at = {o, c};
            if (rule.matches(row))
                out.push_back(row.at);
        }
    }
    return out;
}

namespace {

std::string plural(std::size_t n, const char* what) {
    return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

} // namespace

ReviewAction ReviewDataset::setState(const std::vector<CandidateRef>& cands, ReviewState bit,
                                     bool on) const {
    ReviewAction a;
    std::set<std::pair<int, int>> seen;
    for (const CandidateRef& c : cands) {
        if (!seen.insert({c.object, c.candidate}).second)
            continue;
        const ReviewState s = state(c);
        const ReviewState t = on ? ReviewState(s | bit) : ReviewState(s & ~bit);
        if (s != t)
            a.changes.push_back({c, s, t});
    }
    const std::string n = plural(a.changes.size(), "candidate");
    if (bit == kReviewPruned)
        a.text = (on ? "Prune " : "Keep ") + n;
    else
        a.text = (on ? "Mark " : "Unmark ") + n + " reviewed";
    return a;
}

ReviewAction ReviewDataset::pruneWhere(const ReviewRule& rule, int object) const {
    ReviewAction a = setPruned(matches(rule, object), true);
    a.rule = rule.text();
    a.text = "Prune where " + rule.text() + " (" + plural(a.changes.size(), "candidate") + ")";
    return a;
}

void ReviewDataset::apply(const ReviewAction& a) {
    std::vector<int> touched;
    for (const ReviewChange& c : a.changes) {
        objects_[std::size_t(c.at.object)].state[std::size_t(c.at.candidate)] = c.after;
        if (touched.empty() || touched.back() != c.at.object)
            touched.push_back(c.at.object);
    }
    if (!a.rule.empty()) {
        std::sort(touched.begin(), touched.end());
        touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
        rules_.emplace_back(a.rule, touched);
    }
}

void ReviewDataset::revert(const ReviewAction& a) {
    for (auto it = a.changes.rbegin(); it != a.changes.rend(); ++it)
        objects_[std::size_t(it->at.object)].state[std::size_t(it->at.candidate)] = it->before;
    if (!a.rule.empty())
        for (auto it = rules_.rbegin(); it != rules_.rend(); ++it)
            if (it->first == a.rule) {
                rules_.erase(std::next(it).base());
                break;
            }
}

bool ReviewDataset::modified() const {
    for (const auto& o : objects_)
        if (o.state != o.saved)
            return true;
    return false;
}

std::vector<int> ReviewDataset::modifiedObjects() const {
    std::vector<int> out;
    for (std::size_t i = 0; i < objects_.size(); ++i)
        if (objects_[i].state != objects_[i].saved)
            out.push_back(int(i));
    return out;
}

namespace {

struct Changed {
    long long pruned = 0, kept = 0, reviewed = 0, unreviewed = 0;
    Changed& operator+=(const Changed& o) {
        pruned += o.pruned;
        kept += o.kept;
        reviewed += o.reviewed;
        unreviewed += o.unreviewed;
        return *this;
    }
};

Changed diff(const std::vector<ReviewState>& before, const std::vector<ReviewState>& after) {
    Changed c;
    for (std::size_t i = 0; i < before.size(); ++i) {
        const bool p0 = before[i] & kReviewPruned, p1 = after[i] & kReviewPruned;
        const bool r0 = before[i] & kReviewReviewed, r1 = after[i] & kReviewReviewed;
        c.pruned += !p0 && p1;
        c.kept += p0 && !p1;
        c.reviewed += !r0 && r1;
        c.unreviewed += r0 && !r1;
    }
    return c;
}

json changedJson(const Changed& c) {
    return {{"pruned", c.pruned},
            {"kept", c.kept},
            {"reviewed", c.reviewed},
            {"unreviewed", c.unreviewed}};
}

json countsJson(const ReviewCounts& c) {
    return {{"candidates", c.candidates},
            {"kept", c.kept},
            {"pruned", c.pruned},
            {"reviewed", c.reviewed}};
}

} // namespace

ReviewSaveResult ReviewDataset::save(const ReviewSaveOptions& opts) {
    ReviewSaveResult res;
    const std::vector<int> changed = modifiedObjects();
    if (changed.empty() && pending_.empty())
        return res;
    OutputLock lock(root_);
    const fs::path manifestFile = root_ / "dataset.json";
    const std::string manifestText = readFile(manifestFile);
    if (sha256Hex(manifestText) != manifestSha_)
        throw IoError(manifestFile.string() +
                      ": changed on disk since the dataset was opened (another export or "
                      "review?); open it again to review the new version");
    const std::string by = opts.by.empty() ? loginName() : opts.by;
    const std::string at = opts.at.empty() ? utcNow() : opts.at;

    // Every label file to rewrite must still be the one that was read: a JSON file edited in
    // place is compared with the bytes scanned at open (below, as it is read), the others by
    // their digest in the manifest.
    auto changedOnDisk = [&](const ReviewObject& o) {
        return IoError((root_ / o.label.path).string() +
                       ": changed on disk since the dataset was opened; open it again");
    };
    auto splices = [](const ReviewObject& o) {
        return o.format == LabelFormat::Json && o.spans.spliceable;
    };
    for (int oi : changed) {
        const ReviewObject& o = objects_[std::size_t(oi)];
        if (!splices(o) && !fileMatches(root_, o.label))
            throw changedOnDisk(o);
    }

    Changed total;
    std::vector<std::string> allRules;
    for (const auto& [rule, objs] : rules_)
        allRules.push_back(rule);
    // Each changed object's label file is written to its temporary in parallel (they are
    // independent), then they are renamed into place in object order.
    ObjectPublisher pub(root_);
    struct Written {
        LabelData skim; ///< the object's labels as saved
        LabelEditSpans spans;
        FileRecord record;
    };
    std::vector<Written> written(changed.size());
    std::vector<fs::path> temps(changed.size());
    for (std::size_t k = 0; k < changed.size(); ++k)
        temps[k] = pub.recordTemporary(objects_[std::size_t(changed[k])].label.path);
    std::vector<Changed> changes(changed.size());
    std::vector<std::string> errors(changed.size());
    std::vector<char> stale(changed.size(), 0);
    tbb::parallel_for(std::size_t(0), changed.size(), [&](std::size_t k) {
        const int oi = changed[k];
        const ReviewObject& o = objects_[std::size_t(oi)];
        try {
            // The new statuses, flags, counts and history, on the skim and (when the file
            // cannot be edited in place) on the whole labels.
            auto update = [&](LabelData& d) {
                for (std::size_t i = 0; i < d.candidates.size(); ++i) {
                    d.candidates[i].status = (o.state[i] & kReviewPruned) ? "pruned" : "kept";
                    d.reviewed[i] = (o.state[i] & kReviewReviewed) ? 1 : 0;
                }
                const ReviewCounts c = counts(oi);
                d.summary.counts.candidates = c.candidates;
                d.summary.counts.kept = c.kept;
                d.summary.counts.pruned = c.pruned;
                d.summary.counts.reviewed = c.reviewed;
                changes[k] = diff(o.saved, o.state);
                json rules = json::array();
                for (const auto& [rule, objs] : rules_)
                    if (std::binary_search(objs.begin(), objs.end(), oi))
                        rules.push_back(rule);
                if (!d.review.is_array())
                    d.review = json::array();
                d.review.push_back({{"at", at},
                                    {"by", by},
                                    {"tool", opts.tool},
                                    {"rules", rules},
                                    {"changed", changedJson(changes[k])},
                                    {"counts", countsJson(c)}});
            };
            Written& w = written[k];
            w.skim = o.labels;
            update(w.skim);
            const fs::path file = root_ / o.label.path;
            if (splices(o)) {
                const std::string bytes = readFile(file);
                if (bytes.size() != o.spans.size || (long long)bytes.size() != o.label.size ||
                    std::hash<std::string_view>()(bytes) != o.spans.hash) {
                    stale[k] = 1;
                    return;
                }
                const std::string out = spliceJsonLabels(bytes, o.spans, w.skim, indent_, &w.spans);
                writeBytes(temps[k], out);
                w.record = {o.label.path, (long long)out.size(), sha256Hex(out)};
            } else {
                LabelData d = readLabels(file);
                update(d);
                writeLabelFile(d, o.format, temps[k], indent_);
                if (!fileDigest(temps[k], w.record.size, w.record.sha256))
                    throw WriteError(temps[k].string() + ": written file cannot be read back");
                w.record.path = o.label.path;
                if (o.format == LabelFormat::Json) // a 2.0 file, now one to edit in place
                    w.skim = skimJsonLabels(readFile(temps[k]), file.string(), &w.spans);
            }
        } catch (const std::exception& e) {
            errors[k] = e.what();
        }
    });
    for (std::size_t k = 0; k < changed.size(); ++k)
        if (stale[k])
            throw changedOnDisk(objects_[std::size_t(changed[k])]);
    for (const auto& e : errors)
        if (!e.empty())
            throw WriteError(e);
    for (std::size_t k = 0; k < changed.size(); ++k) {
        const int oi = changed[k];
        ReviewObject& o = objects_[std::size_t(oi)];
        pub.publishRecord(o.label.path);
        // The label file is in place: from now on it is what the disk holds, and the manifest
        // owes it its new record (kept owed if the manifest cannot be written now).
        total += changes[k];
        o.labels = std::move(written[k].skim);
        o.spans = std::move(written[k].spans);
        o.label = written[k].record;
        o.saved = o.state;
        {
            const std::lock_guard<std::mutex> lock(*fullMutex_);
            full_[std::size_t(oi)].reset();
        }
        pending_.insert(oi);
        res.objects.push_back(o.id);
    }

    // The manifest: the same document with the new counts and label records, plus the entry.
    ordered_json m = ordered_json::parse(manifestText);
    std::unordered_map<std::string, int> pos;
    for (int oi : pending_)
        pos[objects_[std::size_t(oi)].id] = oi;
    for (auto& e : m["objects"]) {
        const auto it = pos.find(e["id"].get<std::string>());
        if (it == pos.end())
            continue;
        const ReviewObject& o = objects_[std::size_t(it->second)];
        const LabelCounts& c = o.labels.summary.counts;
        e["kept"] = c.kept;
        e["pruned"] = c.pruned;
        e["reviewed"] = c.reviewed;
        e["labels"]["size"] = o.label.size;
        e["labels"]["sha256"] = o.label.sha256;
    }
    std::vector<std::string> ids;
    for (int oi : pending_)
        ids.push_back(objects_[std::size_t(oi)].id);
    const ReviewCounts t = counts();
    res.entry = {{"at", at},
                 {"by", by},
                 {"tool", opts.tool},
                 {"rules", allRules},
                 {"objects", ids},
                 {"changed", changedJson(total)},
                 {"counts", countsJson(t)}};
    m["version"] = kDatasetVersion;
    if (!m.contains("review") || !m["review"].is_array())
        m["review"] = ordered_json::array();
    m["review"].push_back(ordered_json::parse(res.entry.dump()));
    std::string out;
    {
        detail::JsonOut jo([&](std::string_view s) { out += s; }, indent_);
        jo.value(m);
        jo.finish();
    }
    fs::path tmp = manifestFile;
    tmp += temporarySuffix();
    try {
        writeBytes(tmp, out, true);
        renameFile(tmp, manifestFile);
    } catch (...) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw;
    }
    manifestSha_ = sha256Hex(out);
    pending_.clear();
    rules_.clear();
    return res;
}

} // namespace gf
