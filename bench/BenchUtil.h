// Shared pieces of the benchmark executables: medians and the real scans from CGAL's data set.
#pragma once

#include "core/options/Options.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace gf::bench {

/// The benchmarks' --set KEY=VALUE: applied over `cfg` exactly as the command line's --set (JSON
/// or plain text for choices and lists, validated); false, with the message on stderr, when bad.
inline bool applySet(Config& cfg, const std::string& keyValue) {
    try {
        ConfigLoader loader(cfg);
        loader.addAssignment(keyValue, "--set " + keyValue);
        cfg = loader.finish();
        return true;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return false;
    }
}

/// Wall seconds `f` takes.
inline double seconds(const std::function<void()>& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

inline double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

/// Extract a mesh from libcgal-demo's data archive into a temporary folder; empty if absent.
inline std::filesystem::path cgalMesh(const std::string& name) {
    namespace fs = std::filesystem;
    const fs::path archive = "/usr/share/doc/libcgal-dev/data.tar.gz";
    const fs::path dir = fs::temp_directory_path() / "graspforge-bench";
    const fs::path file = dir / "data" / "meshes" / name;
    if (fs::exists(file))
        return file;
    if (!fs::exists(archive))
        return {};
    fs::create_directories(dir);
    const std::string cmd = "tar xzf " + archive.string() + " -C " + dir.string() +
                            " data/meshes/" + name + " 2>/dev/null";
    if (std::system(cmd.c_str()) != 0 || !fs::exists(file))
        return {};
    return file;
}

} // namespace gf::bench
