#include "core/dataset/MeshLocator.h"

#include "core/common/Sha256.h"

#include <algorithm>
#include <system_error>

namespace gf {

namespace fs = std::filesystem;

const char* meshStatusName(MeshStatus s) {
    switch (s) {
    case MeshStatus::Found:
        return "found";
    case MeshStatus::Missing:
        return "missing";
    case MeshStatus::Changed:
        return "changed";
    case MeshStatus::Builtin:
        return "builtin";
    }
    return "missing";
}

std::string MeshLookup::describe() const {
    switch (status) {
    case MeshStatus::Builtin:
        return "built-in shape";
    case MeshStatus::Found:
        return "found at " + path.string();
    case MeshStatus::Changed:
        return "changed: " + path.string() + " differs from the recorded SHA-256";
    case MeshStatus::Missing:
        break;
    }
    if (looked.empty())
        return "not found (the dataset names no file)";
    std::string s = "not found (looked for ";
    for (std::size_t i = 0; i < looked.size(); ++i) {
        if (i)
            s += ", ";
        s += looked[i].first.string();
        if (looked[i].second == MeshProbe::NotAFile)
            s += " (not a regular file)";
        else if (looked[i].second == MeshProbe::Unreadable)
            s += " (unreadable)";
    }
    return s + ")";
}

namespace {

bool isBuiltin(const std::string& source) {
    return source.rfind("builtin:", 0) == 0;
}

/// The components of `p` that may name a place under a mesh folder: those after the root and
/// after the last "..", without "." (a ".." before a name would climb out of the folder).
std::vector<fs::path> safeComponents(const fs::path& p) {
    std::vector<fs::path> parts;
    for (const fs::path& c : p.relative_path()) {
        if (c == "..")
            parts.clear();
        else if (!c.empty() && c != ".")
            parts.push_back(c);
    }
    return parts;
}

} // namespace

std::vector<fs::path> meshCandidatePaths(const std::string& source, const fs::path& datasetRoot,
                                         const fs::path& meshDir) {
    std::vector<fs::path> out;
    if (source.empty() || isBuiltin(source))
        return out;
    auto add = [&](const fs::path& p) {
        const fs::path n = p.lexically_normal();
        if (std::find(out.begin(), out.end(), n) == out.end())
            out.push_back(n);
    };
    const fs::path given = source;
    if (given.is_relative() && !datasetRoot.empty())
        add(datasetRoot / given);
    add(given);
    if (!meshDir.empty()) {
        // Most specific first: the whole relative path, then dropping leading folders.
        const std::vector<fs::path> parts = safeComponents(given);
        for (std::size_t first = 0; first < parts.size(); ++first) {
            fs::path p = meshDir;
            for (std::size_t k = first; k < parts.size(); ++k)
                p /= parts[k];
            add(p);
        }
    }
    return out;
}

MeshLookup locateMesh(const std::string& source, const std::string& sha256,
                      const fs::path& datasetRoot, const fs::path& meshDir) {
    MeshLookup r;
    if (isBuiltin(source)) {
        r.status = MeshStatus::Builtin;
        return r;
    }
    for (const fs::path& p : meshCandidatePaths(source, datasetRoot, meshDir)) {
        std::error_code ec;
        const fs::file_status st = fs::status(p, ec); // follows links
        if (ec || !fs::exists(st)) {
            r.looked.emplace_back(p, MeshProbe::Absent);
            continue;
        }
        // A directory or FIFO named like the mesh is not it (and reading a FIFO would block).
        if (!fs::is_regular_file(st)) {
            r.looked.emplace_back(p, MeshProbe::NotAFile);
            continue;
        }
        std::string digest;
        try {
            digest = sha256File(p);
        } catch (const std::exception&) {
            r.looked.emplace_back(p, MeshProbe::Unreadable);
            continue;
        }
        if (!sha256.empty() && digest == sha256) {
            r.looked.emplace_back(p, MeshProbe::Matches);
            r.status = MeshStatus::Found;
            r.path = p;
            return r;
        }
        // Right name, other bytes: remember the first, but a later place may hold the original.
        r.looked.emplace_back(p, MeshProbe::Differs);
        if (r.status != MeshStatus::Changed) {
            r.status = MeshStatus::Changed;
            r.path = p;
        }
    }
    return r;
}

std::vector<MeshLookup> locateMeshes(const std::vector<MeshRecord>& objects,
                                     const fs::path& datasetRoot, const fs::path& meshDir,
                                     const TaskContext& task) {
    std::vector<MeshLookup> out;
    out.reserve(objects.size());
    for (std::size_t i = 0; i < objects.size(); ++i) {
        task.checkCancel();
        out.push_back(locateMesh(objects[i].source, objects[i].sha256, datasetRoot, meshDir));
        task.progress(double(i + 1) / double(objects.size()));
    }
    return out;
}

} // namespace gf
