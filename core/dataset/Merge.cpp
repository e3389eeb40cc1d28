#include "core/dataset/Merge.h"

#include "core/dataset/LabelFile.h"
#include "core/dataset/Names.h"
#include "core/dataset/OutputLock.h"
#include "core/dataset/Publish.h"
#include "core/dataset/Records.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <unistd.h>

namespace gf {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::string show(const fs::path& p) {
    return displayUtf8(p.string());
}

/// A typed member of a manifest object; IoError naming the file and the key otherwise.
const json& member(const json& j, const char* key, json::value_t type, const fs::path& file,
                   const std::string& where) {
    const auto it = j.find(key);
    const bool ok =
        it != j.end() && (it->type() == type || (type == json::value_t::number_integer &&
                                                 it->type() == json::value_t::number_unsigned));
    if (!ok)
        throw IoError(show(file) + ": " + where + (where.empty() ? "" : ".") + key +
                      (it == j.end() ? " is missing" : " has the wrong type"));
    return *it;
}

std::string str(const json& j, const char* key, const fs::path& file, const std::string& where) {
    return member(j, key, json::value_t::string, file, where).get<std::string>();
}

long long integer(const json& j, const char* key, const fs::path& file, const std::string& where) {
    return member(j, key, json::value_t::number_integer, file, where).get<long long>();
}

/// The first key path where two JSON values differ ("sampling.seed: 1 vs 2").
std::string firstDifference(const json& a, const json& b, const std::string& path) {
    if (a.is_object() && b.is_object()) {
        std::set<std::string> keys;
        for (auto it = a.begin(); it != a.end(); ++it)
            keys.insert(it.key());
        for (auto it = b.begin(); it != b.end(); ++it)
            keys.insert(it.key());
        for (const auto& k : keys) {
            const std::string p = path.empty() ? k : path + "." + k;
            if (!a.contains(k) || !b.contains(k))
                return p + (a.contains(k) ? " is set in one and not in the other"
                                          : " is set in the other and not in one");
            const std::string d = firstDifference(a[k], b[k], p);
            if (!d.empty())
                return d;
        }
        return "";
    }
    if (a == b)
        return "";
    auto brief = [](const json& v) {
        std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
        return s.size() > 60 ? s.substr(0, 57) + "..." : s;
    };
    return path + ": " + brief(a) + " vs " + brief(b);
}

std::string shardName(const ShardState& s) {
    return (s.index >= 0 ? "shard " + std::to_string(s.index) + " (" + show(s.dir) + ")"
                         : show(s.dir));
}

/// Hard-link `from` to `to`, or copy it when the file system cannot link (another device, no
/// link support). The dataset's files are never modified in place (every writer renames a new
/// file over the old name), so a link shared with the shard is as safe as a copy.
bool linkOrCopy(const fs::path& from, const fs::path& to) {
    if (::link(from.c_str(), to.c_str()) == 0)
        return true;
    std::error_code ec;
    fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
    if (ec)
        throw WriteError(show(to) + ": cannot copy " + show(from) + " (" + ec.message() + ")");
    return false;
}

/// The ids whose label files (of format `f`) are under dir/labels, sorted; temporaries and other
/// files are passed over.
std::vector<std::string> committedLabelIds(const fs::path& dir, LabelFormat f) {
    std::vector<std::string> ids;
    const std::string ext = labelExtension(f);
    std::error_code ec;
    const fs::path labels = dir / "labels";
    if (!fs::is_directory(labels, ec))
        return ids;
    for (auto it = fs::recursive_directory_iterator(labels, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        std::error_code e2;
        if (!it->is_regular_file(e2))
            continue;
        const std::string rel = it->path().lexically_relative(dir).generic_string();
        if (rel.size() <= 7 + ext.size() || rel.compare(rel.size() - ext.size(), ext.size(), ext))
            continue;
        const std::string id = rel.substr(7, rel.size() - 7 - ext.size()); // "labels/" <id> ext
        if (isValidObjectId(id) && labelPath(id, f) == rel)
            ids.push_back(id);
    }
    std::sort(ids.begin(), ids.end());
    return ids;
}

} // namespace

DatasetManifest readDatasetManifest(const fs::path& dir) {
    const fs::path file = dir / "dataset.json";
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
        throw IoError(show(file) + ": " +
                      (fs::exists(dir, ec) ? "no dataset.json (the run has not started there)"
                                           : "the folder does not exist"));
    std::ifstream in(file, std::ios::binary);
    json m;
    try {
        m = json::parse(in);
    } catch (const json::exception& e) {
        throw IoError(show(file) + ": not valid JSON (" + e.what() + ")");
    }
    if (!m.is_object())
        throw IoError(show(file) + ": not a GraspForge manifest (not a JSON object)");
    if (m.value("format", "") != kDatasetFormat)
        throw IoError(show(file) + ": not a GraspForge dataset (format is not \"" + kDatasetFormat +
                      "\")");
    if (m.value("version", "") != kDatasetVersion || m.value("layout", "") != "manifest")
        throw IoError(show(file) + ": dataset version " + m.value("version", "?") + " layout " +
                      m.value("layout", "?") + "; this graspforge reads version " +
                      kDatasetVersion + " manifests");
    DatasetManifest d;
    d.dir = dir;
    d.complete = member(m, "complete", json::value_t::boolean, file, "").get<bool>();
    d.header.generatorVersion =
        str(member(m, "generator", json::value_t::object, file, ""), "version", file, "generator");
    d.header.labels = labelFormatFromName(str(m, "label_format", file, ""));
    d.header.config = member(m, "config", json::value_t::object, file, "");
    d.header.metrics = member(m, "metrics", json::value_t::array, file, "");
    d.header.camera = member(m, "camera", json::value_t::object, file, "");
    d.header.grippers = member(m, "grippers", json::value_t::object, file, "");
    // The manifest's own indentation is the config's export.json_indent.
    const auto exp = d.header.config.find("export");
    if (exp != d.header.config.end() && exp->is_object() && exp->contains("json_indent") &&
        (*exp)["json_indent"].is_number_integer())
        d.header.indent = (*exp)["json_indent"].get<int>();
    if (const auto s = m.find("shard"); s != m.end()) {
        if (!s->is_object())
            throw IoError(show(file) + ": shard has the wrong type");
        ShardRecord r;
        r.index = int(integer(*s, "index", file, "shard"));
        r.count = int(integer(*s, "count", file, "shard"));
        r.inputs = integer(*s, "inputs", file, "shard");
        r.inputsSha256 = str(*s, "inputs_sha256", file, "shard");
        for (const auto& id : member(*s, "ids", json::value_t::array, file, "shard"))
            r.ids.push_back(id.is_string() ? id.get<std::string>() : std::string());
        for (const auto& a : member(*s, "command", json::value_t::array, file, "shard"))
            r.command.push_back(a.is_string() ? a.get<std::string>() : std::string());
        if (r.count < 1 || r.index < 0 || r.index >= r.count)
            throw IoError(show(file) + ": shard " + std::to_string(r.index) + "/" +
                          std::to_string(r.count) + " is out of range");
        d.shard = std::move(r);
    }
    const json& objects = member(m, "objects", json::value_t::array, file, "");
    d.objects.reserve(objects.size());
    for (std::size_t i = 0; i < objects.size(); ++i) {
        const json& o = objects[i];
        const std::string w = "objects[" + std::to_string(i) + "]";
        if (!o.is_object())
            throw IoError(show(file) + ": " + w + " is not an object");
        ObjectSummary s;
        s.id = str(o, "id", file, w);
        s.name = str(o, "name", file, w);
        s.source = str(o, "source", file, w);
        s.sha256 = str(o, "sha256", file, w);
        s.counts.candidates = integer(o, "candidates", file, w);
        s.counts.kept = integer(o, "kept", file, w);
        s.counts.pruned = integer(o, "pruned", file, w);
        s.counts.reviewed = integer(o, "reviewed", file, w);
        s.counts.views = integer(o, "views", file, w);
        s.counts.viewGrasps = integer(o, "view_grasps", file, w);
        const json& l = member(o, "labels", json::value_t::object, file, w);
        s.label.path = str(l, "path", file, w + ".labels");
        s.label.size = integer(l, "size", file, w + ".labels");
        s.label.sha256 = str(l, "sha256", file, w + ".labels");
        for (const auto& p : member(o, "images", json::value_t::array, file, w)) {
            if (!p.is_string())
                throw IoError(show(file) + ": " + w + ".images holds a non-string");
            s.images.push_back(p.get<std::string>());
        }
        d.objects.push_back(std::move(s));
    }
    const json& failures = member(m, "failures", json::value_t::array, file, "");
    for (std::size_t i = 0; i < failures.size(); ++i) {
        const json& o = failures[i];
        const std::string w = "failures[" + std::to_string(i) + "]";
        if (!o.is_object())
            throw IoError(show(file) + ": " + w + " is not an object");
        d.failures.push_back({str(o, "id", file, w), str(o, "name", file, w),
                              str(o, "source", file, w), str(o, "error", file, w)});
    }
    return d;
}

bool StatusReport::allDone() const {
    if (!problems.empty() || !missingShards.empty())
        return false;
    for (const auto& s : shards)
        if (!s.present || !s.complete || !s.failed.empty() || !s.missing.empty())
            return false;
    return true;
}

namespace {

/// The status and, for a merge, the manifests themselves.
StatusReport analyse(const std::vector<fs::path>& dirs,
                     const std::function<fs::path(int)>& missingDir,
                     std::vector<DatasetManifest>* manifests, bool wholeRun) {
    StatusReport rep;
    // A conflict keeps the shards from ever merging as given; the other problems are work not
    // done yet (a shard not run, interrupted, missing).
    auto conflict = [&](std::string msg) {
        rep.problems.push_back(std::move(msg));
        rep.conflict = true;
    };
    std::vector<DatasetManifest> read;
    std::vector<int> readIndex; ///< index into rep.shards of each read manifest
    for (const fs::path& dir : dirs) {
        ShardState st;
        st.dir = dir;
        try {
            DatasetManifest m = readDatasetManifest(dir);
            st.present = true;
            st.complete = m.complete;
            for (const auto& o : m.objects)
                st.done.push_back(o.id);
            st.failed = m.failures;
            if (m.shard) {
                st.isShard = true;
                st.index = m.shard->index;
                st.count = m.shard->count;
                st.owned = (long long)m.shard->ids.size();
                st.command = m.shard->command;
                std::set<std::string> listed(st.done.begin(), st.done.end());
                for (const auto& f : st.failed)
                    listed.insert(f.id);
                for (const auto& id : m.shard->ids)
                    if (!listed.count(id))
                        st.missing.push_back(id);
                const std::set<std::string> owned(m.shard->ids.begin(), m.shard->ids.end());
                std::vector<std::string> foreign;
                for (const auto& id : listed)
                    if (!owned.count(id))
                        foreign.push_back(id);
                if (!foreign.empty())
                    conflict(shardName(st) +
                             ": lists objects that are not its own: " + listIds(foreign));
            } else {
                if (!m.complete)
                    st.committed = committedLabelIds(dir, m.header.labels);
                st.owned = (long long)(st.done.size() + st.failed.size());
                conflict(show(dir) + ": not a shard (its manifest has no shard record; export "
                                     "shards with --shard K/N)");
            }
            readIndex.push_back(int(rep.shards.size()));
            read.push_back(std::move(m));
        } catch (const IoError& e) {
            st.error = e.what();
            std::error_code ec;
            if (fs::exists(dir / "dataset.json", ec))
                conflict(st.error);
            else
                rep.problems.push_back(st.error);
        } catch (const Error& e) {
            st.error = show(dir / "dataset.json") + ": " + e.what();
            conflict(st.error);
        }
        rep.shards.push_back(std::move(st));
    }

    // Which N: the first shard's; every other must agree.
    const DatasetManifest* ref = nullptr;
    const ShardState* refState = nullptr;
    for (std::size_t r = 0; r < read.size(); ++r)
        if (read[r].shard) {
            ref = &read[r];
            refState = &rep.shards[std::size_t(readIndex[r])];
            break;
        }
    if (ref) {
        bool sameCount = true;
        std::map<int, const ShardState*> byIndex;
        for (std::size_t r = 0; r < read.size(); ++r) {
            const DatasetManifest& m = read[r];
            const ShardState& st = rep.shards[std::size_t(readIndex[r])];
            // Every shard against the first.
            if (m.shard && &m != ref) {
                if (m.shard->count != ref->shard->count) {
                    sameCount = false;
                    conflict(shardName(st) + " is shard " + std::to_string(m.shard->index) +
                             " of " + std::to_string(m.shard->count) + " but " +
                             shardName(*refState) + " is one of " +
                             std::to_string(ref->shard->count) +
                             ": the shards come from runs with different shard counts");
                } else if (m.header.generatorVersion != ref->header.generatorVersion) {
                    conflict(shardName(st) + " was made by graspforge " +
                             m.header.generatorVersion + ", " + shardName(*refState) +
                             " by graspforge " + ref->header.generatorVersion +
                             ": every shard must be made by the same build");
                } else if (m.header.labels != ref->header.labels) {
                    conflict(shardName(st) + " has " + labelFormatName(m.header.labels) +
                             " label files, " + shardName(*refState) + " " +
                             labelFormatName(ref->header.labels));
                } else if (m.header.config != ref->header.config) {
                    conflict(shardName(st) + " was exported with another config than " +
                             shardName(*refState) + " (" +
                             firstDifference(m.header.config, ref->header.config, "") +
                             "): every shard must run with the same config");
                } else if (m.shard->inputs != ref->shard->inputs ||
                           m.shard->inputsSha256 != ref->shard->inputsSha256) {
                    conflict(
                        shardName(st) + " was cut from another input list (" +
                        std::to_string(m.shard->inputs) + " objects) than " + shardName(*refState) +
                        " (" + std::to_string(ref->shard->inputs) +
                        " objects, or the same number with other ids): every shard must see the "
                        "same --input");
                }
            }
            if (!m.shard)
                continue;
            const auto [pos, fresh] = byIndex.emplace(m.shard->index, &st);
            if (!fresh)
                conflict("shard " + std::to_string(m.shard->index) +
                         " is given twice: " + show(pos->second->dir) + " and " + show(st.dir));
        }
        if (sameCount)
            rep.count = ref->shard->count;
        if (sameCount && wholeRun) {
            for (int k = 0; k < rep.count; ++k)
                if (!byIndex.count(k))
                    rep.missingShards.push_back(k);
            if (!rep.missingShards.empty()) {
                std::string ks;
                for (std::size_t i = 0; i < rep.missingShards.size(); ++i)
                    ks += (i ? ", " : "") + std::to_string(rep.missingShards[i]);
                rep.problems.push_back("missing shard" +
                                       std::string(rep.missingShards.size() > 1 ? "s " : " ") + ks +
                                       " of " + std::to_string(rep.count) + " (every shard 0 .. " +
                                       std::to_string(rep.count - 1) + " must be given)");
            }
        }
        // An object in two shards: each object belongs to exactly one.
        std::map<std::string, const ShardState*> owner;
        for (std::size_t r = 0; r < read.size(); ++r) {
            if (!read[r].shard)
                continue;
            const ShardState& st = rep.shards[std::size_t(readIndex[r])];
            std::set<std::string> mine(read[r].shard->ids.begin(), read[r].shard->ids.end());
            for (const auto& id : st.done)
                mine.insert(id);
            for (const auto& f : st.failed)
                mine.insert(f.id);
            for (const auto& id : mine) {
                const auto [pos, fresh] = owner.emplace(id, &st);
                // (The same shard given twice is said once, above.)
                if (!fresh && pos->second != &st && pos->second->index != st.index)
                    conflict("object " + id + " is in " + shardName(*pos->second) + " and in " +
                             shardName(st) + ": an object must be in one shard only");
            }
        }
        // Together the shards must own exactly the input list they were cut from, object i
        // in shard i mod N (a shard given a different --input owns other ids).
        if (sameCount && wholeRun && rep.missingShards.empty() && rep.problems.empty()) {
            std::vector<std::string> all;
            for (const auto& [id, st] : owner)
                all.push_back(id);
            bool ok = (long long)all.size() == ref->shard->inputs &&
                      shardInputsDigest(all) == ref->shard->inputsSha256;
            for (std::size_t i = 0; ok && i < all.size(); ++i)
                ok = owner[all[i]]->index == int(i % std::size_t(rep.count));
            if (!ok)
                conflict("the shards' objects do not add up to the input list they "
                         "were cut from (" +
                         std::to_string(ref->shard->inputs) + " objects, " +
                         std::to_string(all.size()) +
                         " found): were they exported from the same --input?");
        }
    }
    for (const auto& st : rep.shards) {
        if (!st.present || !st.isShard)
            continue;
        if (!st.complete)
            rep.problems.push_back(shardName(st) + " is incomplete (" +
                                   std::to_string(st.done.size() + st.failed.size()) + " of " +
                                   std::to_string(st.owned) + " objects accounted for" +
                                   (st.missing.empty() ? "" : "; missing: " + listIds(st.missing)) +
                                   "): it is still running or was interrupted; rerun it with "
                                   "--resume");
        else if (!st.missing.empty())
            rep.problems.push_back(shardName(st) + " is missing objects: " + listIds(st.missing));
    }
    // Reruns: shards not complete, objects failed, shards not there (their command derived from
    // another shard's: only --output and --shard differ).
    std::vector<std::string> proto;
    for (const auto& st : rep.shards)
        if (st.isShard && !st.command.empty()) {
            proto = st.command;
            break;
        }
    auto commandFor = [&](int k, const fs::path& dir) {
        std::vector<std::string> c = proto;
        for (std::size_t i = 0; i + 1 < c.size(); ++i) {
            if (c[i] == "--shard")
                c[i + 1] = std::to_string(k) + "/" + std::to_string(rep.count);
            if (c[i] == "--output" && !dir.empty())
                c[i + 1] = fs::absolute(dir).lexically_normal().string();
        }
        return c;
    };
    std::map<int, std::vector<std::string>> reruns;
    for (const auto& st : rep.shards)
        if (st.isShard && (!st.complete || !st.missing.empty() || !st.failed.empty()))
            reruns[st.index] = st.command.empty() ? commandFor(st.index, st.dir) : st.command;
    for (int k : rep.missingShards)
        reruns[k] = proto.empty() ? std::vector<std::string>{}
                                  : commandFor(k, missingDir ? missingDir(k) : fs::path());
    for (auto& [k, c] : reruns)
        rep.reruns.emplace_back(k, std::move(c));
    if (manifests)
        *manifests = std::move(read);
    return rep;
}

} // namespace

StatusReport shardStatus(const std::vector<fs::path>& dirs, bool wholeRun,
                         const std::function<fs::path(int)>& missingDir) {
    return analyse(dirs, missingDir, nullptr, wholeRun);
}

MergeStats mergeShards(const fs::path& out, const std::vector<fs::path>& shardDirs,
                       const std::function<void(long long, long long)>& progress) {
    if (shardDirs.empty())
        throw MergeRefused("no shard folders given");
    std::vector<DatasetManifest> manifests;
    const StatusReport rep = analyse(shardDirs, {}, &manifests, true);
    std::error_code ec;
    for (const fs::path& d : shardDirs) {
        if (fs::exists(out, ec) && fs::equivalent(out, d, ec))
            throw MergeRefused(show(out) + " is one of the shards; merge into another folder");
        const fs::path rel =
            fs::weakly_canonical(out, ec).lexically_relative(fs::weakly_canonical(d, ec));
        if (!rel.empty() && *rel.begin() != "..")
            throw MergeRefused(show(out) + " is inside the shard " + show(d) +
                               "; merge into another folder");
    }
    if (!rep.problems.empty()) {
        std::string all;
        for (const auto& p : rep.problems)
            all += (all.empty() ? "" : "\n") + p;
        throw MergeRefused(all);
    }

    // Every object, with the shard it comes from, in id order (the manifest's order).
    struct Item {
        const ObjectSummary* summary;
        const DatasetManifest* shard;
    };
    std::vector<Item> items;
    std::vector<FailureRecord> failures;
    MergeStats st;
    for (const auto& m : manifests) {
        for (const auto& o : m.objects)
            items.push_back({&o, &m});
        for (const auto& f : m.failures) {
            failures.push_back(f);
            st.failures.emplace_back(m.shard->index, f);
        }
    }
    std::sort(items.begin(), items.end(),
              [](const Item& a, const Item& b) { return a.summary->id < b.summary->id; });
    std::sort(failures.begin(), failures.end(),
              [](const FailureRecord& a, const FailureRecord& b) { return a.id < b.id; });
    std::sort(st.failures.begin(), st.failures.end(), [](const auto& a, const auto& b) {
        return a.first != b.first ? a.first < b.first : a.second.id < b.second.id;
    });
    const ManifestHeader& header = manifests.front().header;

    // The gripper's body mesh (export.gripper_mesh): the same in every shard (one config), checked
    // against its record in each shard before anything is written.
    std::vector<FileRecord> meshes;
    for (const auto& item : header.grippers.items()) {
        const nlohmann::json& record = item.value();
        if (!record.is_object() || !record.contains("body") || !record["body"].is_object() ||
            !record["body"].contains("mesh"))
            continue;
        const DatasetManifest& first = manifests.front();
        const std::string where =
            "shard " + std::to_string(first.shard->index) + " (" + show(first.dir) + ")";
        const nlohmann::json& m = record["body"]["mesh"];
        if (!m.is_object() || !m.contains("path") || !m["path"].is_string() ||
            !m.contains("size") || !m["size"].is_number_integer() || !m.contains("sha256") ||
            !m["sha256"].is_string())
            throw MergeRefused(where + ": grippers." + item.key() +
                               ".body.mesh is not a {path, size, sha256} file record");
        FileRecord rec{m["path"].get<std::string>(), m["size"].get<long long>(),
                       m["sha256"].get<std::string>()};
        const std::string& rel = rec.path;
        // A manifest names its own files; anything else (a path out of the shard) is refused.
        const bool safe = rel.rfind("gripper/", 0) == 0 && rel.find("..") == std::string::npos &&
                          rel.find('\\') == std::string::npos;
        if (!safe)
            throw MergeRefused(where + ": the gripper mesh path \"" + rel +
                               "\" is not inside the dataset's gripper/ folder");
        for (const DatasetManifest& sm : manifests)
            if (!fileMatches(sm.dir, rec))
                throw MergeRefused("shard " + std::to_string(sm.shard->index) + " (" +
                                   show(sm.dir) + "): the gripper mesh " + rel +
                                   " is missing or does not match the manifest's size and "
                                   "SHA-256; rerun that shard with --resume");
        meshes.push_back(std::move(rec));
    }

    fs::create_directories(out, ec);
    if (ec || !fs::is_directory(out))
        throw WriteError("output folder " + show(out) + ": cannot be created (" +
                         (ec ? ec.message() : std::string("not a folder")) + ")");
    OutputLock lock(out);
    removeStaleTemporaries(out);
    const fs::path manifestFile = out / "dataset.json";
    // The mesh is in place before the first merged manifest names it; one that must change takes
    // an earlier merge's manifest (which records the old one) away first.
    for (const FileRecord& rec : meshes) {
        if (fileMatches(out, rec))
            continue;
        if (fs::exists(manifestFile, ec) && !fs::remove(manifestFile, ec))
            throw WriteError(show(manifestFile) + ": cannot be removed before the gripper mesh " +
                             rec.path + " changes (" + ec.message() + ")");
        fs::create_directories((out / rec.path).parent_path(), ec);
        fs::path tmp = out / rec.path;
        tmp += temporarySuffix();
        fs::remove(tmp, ec);
        linkOrCopy(manifests.front().dir / rec.path, tmp);
        renameFile(tmp, out / rec.path);
    }
    writeManifest(manifestFile, header, {}, {}, false);

    std::vector<ObjectSummary> merged;
    merged.reserve(items.size());
    long long n = 0;
    for (const Item& it : items) {
        const ObjectSummary& o = *it.summary;
        const fs::path src = it.shard->dir;
        const std::string where = "shard " + std::to_string(it.shard->shard->index) + " (" +
                                  show(src) + "): object " + o.id;
        const std::string damaged = "; rerun that shard with --resume";
        if (!fileMatches(src, o.label))
            throw IoError(where + ": its label file " + o.label.path +
                          " is missing or does not match the manifest's size and SHA-256" +
                          damaged);
        LabelSummary ls = readLabelSummary(src / o.label.path);
        ++n;
        // Already in place (a rerun of the merge): nothing to do.
        bool inPlace = fileMatches(out, o.label);
        for (std::size_t i = 0; inPlace && i < ls.files.size(); ++i)
            inPlace = fileMatches(out, ls.files[i]);
        st.files += (long long)ls.files.size() + 1;
        if (inPlace) {
            ++st.reused;
        } else {
            ObjectPublisher pub(out);
            auto stage = [&](const FileRecord& rec) {
                if (!fs::is_regular_file(src / rec.path, ec))
                    throw IoError(where + ": " + rec.path + " is missing" + damaged);
                bool linked = false;
                const FileRecord got = pub.stageWith(rec.path, [&](const fs::path& tmp) {
                    linked = linkOrCopy(src / rec.path, tmp);
                });
                if (!(got == rec))
                    throw IoError(where + ": " + rec.path +
                                  " does not match its recorded size and SHA-256" + damaged);
                ++(linked ? st.linked : st.copied);
            };
            for (const FileRecord& f : ls.files)
                stage(f);
            // The label file is the commit record: staged last, renamed last.
            const fs::path tmp = pub.recordTemporary(o.label.path);
            if (!fs::is_regular_file(src / o.label.path, ec))
                throw IoError(where + ": " + o.label.path + " is missing" + damaged);
            ++(linkOrCopy(src / o.label.path, tmp) ? st.linked : st.copied);
            if (!fileMatches(out, {fs::path(tmp).lexically_relative(out).string(), o.label.size,
                                   o.label.sha256}))
                throw IoError(where + ": " + o.label.path +
                              " does not match its recorded size and SHA-256" + damaged);
            for (LabelFormat f : {LabelFormat::Json, LabelFormat::Hdf5}) {
                const fs::path old = out / labelPath(o.id, f);
                fs::remove(old, ec);
                if (ec)
                    throw WriteError(show(old) + ": cannot be replaced (" + ec.message() + ")");
            }
            pub.publishFiles();
            pub.publishRecord(o.label.path);
        }
        merged.push_back(o);
        if (progress)
            progress(n, (long long)items.size());
    }
    st.objects = (long long)merged.size();
    st.failed = (long long)failures.size();
    writeManifest(manifestFile, header, merged, failures, true);
    return st;
}

std::string listIds(const std::vector<std::string>& ids, std::size_t limit) {
    std::string s;
    for (std::size_t i = 0; i < ids.size() && i < limit; ++i) {
        s += i ? ", " : "";
        s += ids[i];
    }
    if (ids.size() > limit)
        s += ", ... (" + std::to_string(ids.size()) + " in all)";
    return s;
}

} // namespace gf
