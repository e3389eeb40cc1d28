// The JSON label file, and the format-independent entry points of LabelFile.h.
#include "core/dataset/LabelFile.h"

#include "core/common/Error.h"
#include "internal/Columns.h"
#include "internal/JsonOut.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>

namespace gf {

using nlohmann::json;
namespace fs = std::filesystem;

LabelFormat labelFormatFromName(const std::string& name) {
    if (name == "json")
        return LabelFormat::Json;
    if (name == "hdf5")
        return LabelFormat::Hdf5;
    throw ConfigError("export.labels: unknown label format \"" + name +
                      "\" (expected json or hdf5)");
}

const char* labelFormatName(LabelFormat f) {
    return f == LabelFormat::Json ? "json" : "hdf5";
}

const char* labelExtension(LabelFormat f) {
    return f == LabelFormat::Json ? ".json" : ".h5";
}

std::string labelPath(const std::string& id, LabelFormat f) {
    return "labels/" + id + labelExtension(f);
}

namespace detail {

json filesJson(const std::vector<FileRecord>& files) {
    json a = json::array();
    for (const auto& f : files)
        a.push_back({{"path", f.path}, {"size", f.size}, {"sha256", f.sha256}});
    return a;
}

std::vector<FileRecord> filesFromJson(const json& j, const std::string& where) {
    if (!j.is_array())
        throw IoError(where + ": \"files\" is not a list");
    std::vector<FileRecord> out;
    for (const auto& f : j)
        out.push_back({f.at("path").get<std::string>(), f.at("size").get<long long>(),
                       f.at("sha256").get<std::string>()});
    return out;
}

json countsJson(const LabelCounts& c) {
    return {{"candidates", c.candidates}, {"kept", c.kept},   {"pruned", c.pruned},
            {"reviewed", c.reviewed},     {"views", c.views}, {"view_grasps", c.viewGrasps}};
}

LabelCounts countsFromJson(const json& j) {
    LabelCounts c;
    c.candidates = j.at("candidates").get<long long>();
    c.kept = j.at("kept").get<long long>();
    c.pruned = j.at("pruned").get<long long>();
    c.reviewed = j.at("reviewed").get<long long>();
    c.views = j.at("views").get<long long>();
    c.viewGrasps = j.at("view_grasps").get<long long>();
    return c;
}

} // namespace detail

namespace {

class JsonLabelWriter : public LabelWriter {
public:
    JsonLabelWriter(const fs::path& file, int indent)
        : file_(file), out_([this](std::string_view s) { write(s); }, indent) {
        f_ = std::fopen(file.c_str(), "wb");
        if (!f_)
            throw WriteError(file.string() + ": cannot write (" + std::strerror(errno) + ")");
    }
    ~JsonLabelWriter() override {
        if (f_)
            std::fclose(f_);
    }

    void begin(const LabelIdentity& who, const json& record,
               const std::vector<GraspCandidate>& cands, const LabelExtras& extras) override {
        const detail::CandidateColumns k = detail::candidateColumns(who.gripper, cands, extras);
        contacts_ = k.c;
        status_ = detail::statusByRow(cands);
        out_.beginObject();
        out_.field("format", kLabelsFormat).field("version", kDatasetVersion);
        out_.field("id", who.id).field("name", who.name).field("source", who.source);
        out_.field("sha256", who.sha256).field("resume_key", who.resumeKey);
        out_.field("gripper", who.gripper);
        out_.field("object", record);
        out_.key("candidates").beginObject();
        out_.field("count", k.n).field("contacts_per_grasp", k.c);
        out_.key("id").beginArray();
        for (CandidateId v : k.id)
            out_.value(v);
        out_.endArray();
        tensor("contacts", k.contacts, {k.c, 3});
        tensor("normals", k.normals, {k.c, 3});
        tensor("center", k.center, {3});
        tensor("axis", k.axis, {3});
        tensor("approach", k.approach, {3});
        tensor("T_object_gripper", k.transform, {4, 4});
        if (k.hasWidth) {
            out_.key("width").beginArray();
            for (double w : k.width)
                out_.value(w);
            out_.endArray();
            out_.key("mode").beginArray();
            for (const auto& m : k.mode)
                out_.value(m);
            out_.endArray();
        }
        out_.key("free_approaches").beginArray();
        for (const auto& f : k.freeApproaches) {
            out_.beginArray();
            for (int v : f)
                out_.value(v);
            out_.endArray();
        }
        out_.endArray();
        out_.key("metrics").beginObject();
        for (const auto& [name, col] : k.metrics) {
            out_.key(name).beginArray();
            for (double v : col)
                out_.value(v); // NaN -> null
            out_.endArray();
        }
        out_.endObject();
        if (k.hasTrials) {
            out_.key("trials").beginObject();
            auto perTrial = [&](const char* key, auto&& emit) {
                out_.key(key).beginArray();
                for (const auto& ts : k.trials) {
                    out_.beginArray();
                    for (const auto& t : ts)
                        emit(t);
                    out_.endArray();
                }
                out_.endArray();
            };
            perTrial("gravity", [&](const TrialOutcome& t) {
                out_.beginArray().value(t.gravity.x()).value(t.gravity.y()).value(t.gravity.z());
                out_.endArray();
            });
            perTrial("success", [&](const TrialOutcome& t) { out_.value(t.success); });
            perTrial("result", [&](const TrialOutcome& t) { out_.value(t.result); });
            perTrial("translation", [&](const TrialOutcome& t) { out_.value(t.translation); });
            perTrial("rotation", [&](const TrialOutcome& t) { out_.value(t.rotation); });
            out_.endObject();
        }
        out_.key("status").beginArray();
        for (const auto& s : k.status)
            out_.value(s);
        out_.endArray();
        out_.key("reviewed").beginArray();
        for (char r : k.reviewed)
            out_.value(r != 0);
        out_.endArray();
        out_.endObject(); // candidates
        out_.key("views").beginArray();
    }

    void addView(int index, const ViewFiles& files, const Isometry& T, const std::string& noise,
                 const std::vector<ViewGrasp>& grasps) override {
        const detail::ViewColumns v = detail::viewColumns(contacts_, grasps, status_);
        out_.beginObject();
        out_.field("view", index);
        out_.field("file", files.primary());
        auto opt = [&](const char* key, const std::string& f) {
            if (!f.empty())
                out_.field(key, f);
        };
        opt("png", files.png);
        opt("exr", files.exr);
        opt("points", files.points);
        opt("clean_png", files.cleanPng);
        opt("clean_exr", files.cleanExr);
        tensor("T_world_camera", detail::matrixRows(T), {4, 4}, true);
        out_.field("noise", noise);
        out_.key("grasps").beginObject();
        out_.key("candidate").beginArray();
        for (int c : v.candidate)
            out_.value(c);
        out_.endArray();
        tensor("pixels", v.pixels, {v.c, 2});
        out_.key("visible").beginArray();
        for (std::size_t g = 0; g < v.g; ++g) {
            out_.beginArray();
            for (int i = 0; i < v.c; ++i)
                out_.value(v.visible[g * std::size_t(v.c) + std::size_t(i)] != 0);
            out_.endArray();
        }
        out_.endArray();
        out_.key("status").beginArray();
        for (const auto& st : v.status)
            out_.value(st);
        out_.endArray();
        out_.endObject(); // grasps
        out_.endObject();
    }

    void finish(const std::vector<FileRecord>& files, const LabelCounts& counts,
                const json& review) override {
        out_.endArray(); // views
        out_.field("files", detail::filesJson(files));
        out_.field("counts", detail::countsJson(counts));
        if (review.is_array() && !review.empty())
            out_.field("review", review);
        out_.endObject();
        out_.finish();
        std::FILE* f = f_;
        f_ = nullptr;
        const bool ok = std::fflush(f) == 0;
        const int err = errno;
        if (std::fclose(f) != 0 || !ok)
            throw WriteError(file_.string() + ": write failed (" + std::strerror(err) + ")");
    }

private:
    void write(std::string_view s) {
        if (!f_)
            return;
        if (std::fwrite(s.data(), 1, s.size(), f_) != s.size())
            throw WriteError(file_.string() + ": write failed (" + std::strerror(errno) + ")");
    }
    /// A flat row-major array written as nested lists: n x dims[0] x dims[1] ... (n from the
    /// size), or exactly dims when `single`.
    void tensor(const char* key, const std::vector<double>& a, std::initializer_list<int> dims,
                bool single = false) {
        out_.key(key);
        std::vector<std::size_t> shape;
        std::size_t per = 1;
        for (int d : dims) {
            shape.push_back(std::size_t(d));
            per *= std::size_t(d);
        }
        if (!single)
            shape.insert(shape.begin(), per ? a.size() / per : 0);
        std::size_t pos = 0;
        emit(a, shape, 0, pos);
    }
    void emit(const std::vector<double>& a, const std::vector<std::size_t>& shape,
              std::size_t level, std::size_t& pos) {
        out_.beginArray();
        for (std::size_t i = 0; i < shape[level]; ++i) {
            if (level + 1 == shape.size())
                out_.value(a[pos++]);
            else
                emit(a, shape, level + 1, pos);
        }
        out_.endArray();
    }

    fs::path file_;
    std::FILE* f_ = nullptr;
    detail::JsonOut out_;
    int contacts_ = 2;
    detail::StatusByRow status_;
};

// SAX handler building a DOM of the top-level members of a label file except the large ones,
// which are parsed and skipped: the summary of a label costs no memory for its views.
class SkimSax : public nlohmann::json_sax<json> {
public:
    explicit SkimSax(std::set<std::string> skip) : skip_(std::move(skip)) {}
    json root;

    bool null() override { return put(nullptr); }
    bool boolean(bool v) override { return put(v); }
    bool number_integer(number_integer_t v) override { return put(v); }
    bool number_unsigned(number_unsigned_t v) override { return put(v); }
    bool number_float(number_float_t v, const string_t&) override { return put(v); }
    bool string(string_t& v) override { return put(v); }
    bool binary(binary_t&) override { return put(nullptr); }
    bool start_object(std::size_t) override { return open(json::object()); }
    bool end_object() override { return close(); }
    bool start_array(std::size_t) override { return open(json::array()); }
    bool end_array() override { return close(); }
    bool key(string_t& k) override {
        if (depthSkip_ > 0)
            return true;
        if (stack_.size() == 1 && skip_.count(k))
            skipNext_ = true;
        else
            key_ = k;
        return true;
    }
    bool parse_error(std::size_t pos, const std::string&,
                     const nlohmann::detail::exception& e) override {
        error_ = "byte " + std::to_string(pos) + ": " + e.what();
        return false;
    }
    const std::string& error() const { return error_; }

private:
    json& insert(json v) {
        json& top = *stack_.back();
        if (top.is_object()) {
            json& slot = top[key_];
            slot = std::move(v);
            return slot;
        }
        top.push_back(std::move(v));
        return top.back();
    }
    bool put(json v) {
        if (depthSkip_ > 0)
            return true;
        if (skipNext_) {
            skipNext_ = false;
            return true;
        }
        if (stack_.empty()) {
            root = std::move(v);
            return true;
        }
        insert(std::move(v));
        return true;
    }
    bool open(json v) {
        if (depthSkip_ > 0) {
            ++depthSkip_;
            return true;
        }
        if (skipNext_) {
            skipNext_ = false;
            depthSkip_ = 1;
            return true;
        }
        if (stack_.empty()) {
            root = std::move(v);
            stack_.push_back(&root);
        } else {
            stack_.push_back(&insert(std::move(v)));
        }
        return true;
    }
    bool close() {
        if (depthSkip_ > 0) {
            --depthSkip_;
            return true;
        }
        stack_.pop_back();
        return true;
    }

    std::set<std::string> skip_;
    std::vector<json*> stack_;
    std::string key_, error_;
    int depthSkip_ = 0;
    bool skipNext_ = false;
};

bool isHdf5File(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    char sig[8] = {};
    in.read(sig, 8);
    return in.gcount() == 8 && std::memcmp(sig, "\x89HDF\r\n\x1a\n", 8) == 0;
}

LabelSummary summaryFromJson(const json& j, const std::string& where) {
    LabelSummary s;
    s.format = j.at("format").get<std::string>();
    if (s.format != kLabelsFormat)
        throw IoError(where + ": not a GraspForge label file (format \"" + s.format + "\")");
    s.version = j.at("version").get<std::string>();
    if (!isReadableVersion(s.version))
        throw IoError(where + ": label file version \"" + s.version +
                      "\" is not one this build reads (2.0, 2.1)");
    s.identity.id = j.at("id").get<std::string>();
    s.identity.name = j.at("name").get<std::string>();
    s.identity.source = j.at("source").get<std::string>();
    s.identity.sha256 = j.at("sha256").get<std::string>();
    s.identity.resumeKey = j.at("resume_key").get<std::string>();
    s.identity.gripper = j.at("gripper").get<std::string>();
    s.counts = detail::countsFromJson(j.at("counts"));
    s.files = detail::filesFromJson(j.at("files"), where);
    return s;
}

Vec3 vec3(const json& j) {
    return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

double num(const json& j) {
    return j.is_null() ? NAN : j.get<double>();
}

Mat4 mat4(const json& j) {
    Mat4 m;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            m(r, c) = j.at(std::size_t(r)).at(std::size_t(c)).get<double>();
    return m;
}

LabelData readJsonLabels(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw IoError(file.string() + ": cannot be opened for reading");
    // Parsing from memory is several times faster than through the stream's buffer.
    std::string text;
    {
        std::ostringstream ss;
        ss << in.rdbuf();
        text = ss.str();
    }
    json j;
    try {
        j = json::parse(text);
    } catch (const std::exception& e) {
        throw IoError(file.string() + ": not valid JSON (" + e.what() + ")");
    }
    LabelData d;
    try {
        d.summary = summaryFromJson(j, file.string());
        d.object = j.at("object");
        const json& c = j.at("candidates");
        const std::size_t n = c.at("count").get<std::size_t>();
        const int k = c.at("contacts_per_grasp").get<int>();
        d.candidates.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            GraspCandidate& g = d.candidates[i];
            g.id = c.at("id").at(i).get<CandidateId>();
            for (int m = 0; m < k; ++m) {
                g.contacts.push_back(vec3(c.at("contacts").at(i).at(std::size_t(m))));
                g.normals.push_back(vec3(c.at("normals").at(i).at(std::size_t(m))));
            }
            g.center = vec3(c.at("center").at(i));
            g.axis = vec3(c.at("axis").at(i));
            g.approach = vec3(c.at("approach").at(i));
            d.T_object_gripper.push_back(mat4(c.at("T_object_gripper").at(i)));
            if (c.contains("width")) {
                g.width = c["width"].at(i).get<double>();
                g.mode = c.at("mode").at(i).get<std::string>();
            }
            g.freeApproaches = c.at("free_approaches").at(i).get<std::vector<int>>();
            for (auto it = c.at("metrics").begin(); it != c.at("metrics").end(); ++it)
                g.metrics[it.key()] = num(it.value().at(i));
            if (c.contains("trials")) {
                const json& t = c["trials"];
                for (std::size_t q = 0; q < t.at("success").at(i).size(); ++q) {
                    TrialOutcome o;
                    o.gravity = vec3(t.at("gravity").at(i).at(q));
                    o.success = t.at("success").at(i).at(q).get<bool>();
                    o.result = t.at("result").at(i).at(q).get<std::string>();
                    o.translation = t.at("translation").at(i).at(q).get<double>();
                    o.rotation = t.at("rotation").at(i).at(q).get<double>();
                    g.trials.push_back(o);
                }
            }
            g.status = c.at("status").at(i).get<std::string>();
            d.reviewed.push_back(c.at("reviewed").at(i).get<bool>() ? 1 : 0);
        }
        for (const json& v : j.at("views")) {
            LabelView lv;
            lv.index = v.at("view").get<int>();
            lv.files.png = v.value("png", "");
            lv.files.exr = v.value("exr", "");
            lv.files.points = v.value("points", "");
            lv.files.cleanPng = v.value("clean_png", "");
            lv.files.cleanExr = v.value("clean_exr", "");
            lv.T_world_camera = mat4(v.at("T_world_camera"));
            lv.noise = v.at("noise").get<std::string>();
            const json& g = v.at("grasps");
            for (std::size_t q = 0; q < g.at("candidate").size(); ++q) {
                lv.candidates.push_back(g["candidate"][q].get<int>());
                std::vector<Vec2> px;
                std::vector<char> vis;
                for (const json& p : g.at("pixels").at(q))
                    px.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
                for (const json& b : g.at("visible").at(q))
                    vis.push_back(b.get<bool>() ? 1 : 0);
                lv.pixels.push_back(std::move(px));
                lv.visible.push_back(std::move(vis));
            }
            if (g.contains("status"))
                lv.status = g["status"].get<std::vector<std::string>>();
            d.views.push_back(std::move(lv));
        }
        if (j.contains("review"))
            d.review = j["review"];
    } catch (const IoError&) {
        throw;
    } catch (const std::exception& e) {
        throw IoError(file.string() + ": malformed label file (" + e.what() + ")");
    }
    return d;
}

} // namespace

std::unique_ptr<LabelWriter> LabelWriter::create(LabelFormat format, const fs::path& file,
                                                 int jsonIndent) {
    if (format == LabelFormat::Hdf5)
        return detail::createHdf5Writer(file);
    return std::make_unique<JsonLabelWriter>(file, jsonIndent);
}

LabelSummary readLabelSummary(const fs::path& file) {
    if (isHdf5File(file))
        return detail::readHdf5Summary(file);
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw IoError(file.string() + ": cannot be opened for reading");
    SkimSax sax({"object", "candidates", "views"});
    bool ok = false;
    try {
        ok = json::sax_parse(in, &sax);
    } catch (const std::exception& e) {
        throw IoError(file.string() + ": not valid JSON (" + e.what() + ")");
    }
    if (!ok)
        throw IoError(file.string() + ": not valid JSON (" + sax.error() + ")");
    try {
        return summaryFromJson(sax.root, file.string());
    } catch (const IoError&) {
        throw;
    } catch (const std::exception& e) {
        throw IoError(file.string() + ": malformed label file (" + e.what() + ")");
    }
}

LabelData readLabels(const fs::path& file) {
    if (isHdf5File(file))
        return detail::readHdf5Labels(file);
    return readJsonLabels(file);
}

bool isReadableVersion(const std::string& version) {
    return version == "2.0" || version == kDatasetVersion;
}

void writeLabelFile(const LabelData& d, LabelFormat format, const fs::path& file, int indent) {
    auto w = LabelWriter::create(format, file, indent);
    LabelExtras extras;
    extras.T_object_gripper = &d.T_object_gripper;
    extras.reviewed = &d.reviewed;
    if (d.T_object_gripper.size() != d.candidates.size() ||
        d.reviewed.size() != d.candidates.size())
        throw WriteError(file.string() + ": the labels to write are inconsistent (" +
                         std::to_string(d.candidates.size()) + " candidates, " +
                         std::to_string(d.T_object_gripper.size()) + " poses, " +
                         std::to_string(d.reviewed.size()) + " reviewed flags)");
    w->begin(d.summary.identity, d.object, d.candidates, extras);
    for (const LabelView& v : d.views) {
        std::vector<ViewGrasp> grasps(v.candidates.size());
        for (std::size_t g = 0; g < grasps.size(); ++g) {
            // Views name candidate rows; the writer takes the row and the candidate's id.
            const int row = v.candidates[g];
            grasps[g].index = row;
            grasps[g].candidate = row >= 0 && std::size_t(row) < d.candidates.size()
                                      ? d.candidates[std::size_t(row)].id
                                      : -1;
            grasps[g].pixels = v.pixels[g];
            for (char vis : v.visible[g]) {
                ContactVisibility cv;
                cv.inFront = cv.inImage = cv.rayHit = cv.onDepth = vis != 0;
                grasps[g].visibility.push_back(cv);
            }
        }
        Isometry T;
        T.matrix() = v.T_world_camera;
        w->addView(v.index, v.files, T, v.noise, grasps);
    }
    w->finish(d.summary.files, d.summary.counts, d.review);
}

} // namespace gf
