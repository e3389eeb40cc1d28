// Mesh loading benchmark (docs/PERFORMANCE.md, "Loading"): the native parsers against assimp on
// 15k- and 2M-triangle meshes written as OBJ (plain and with vt/vn, like the YCB scans), PLY
// (binary and ascii), STL (binary and ascii) and OFF; the fixed cost of the isolated loader
// process; and, for the record, what a fork() of a large multi-threaded parent would cost.
//
//     bench_load [--reps N] [--big] [--no-assimp] [--no-child] [mesh files...]
//
// --no-assimp leaves out the in-process assimp column (minutes for the 2M-triangle files on a
// loaded machine), --no-child the loader-process column. "native cpu" is the process's CPU time
// (user + system, getrusage) of the same loads: on a loaded machine the figure that counts.
#include "BenchUtil.h"

#include "core/common/Error.h"
#include "core/mesh/Mesh.h"
#include "core/mesh/internal/MeshLoad.h"

#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace gf;
using bench::seconds;
namespace fs = std::filesystem;

namespace {

double medianOf(int reps, const std::function<void()>& f) {
    std::vector<double> t;
    for (int i = 0; i < reps; ++i)
        t.push_back(seconds(f));
    return bench::median(t);
}

/// User + system CPU seconds of this process so far.
double cpuSeconds() {
    rusage r{};
    ::getrusage(RUSAGE_SELF, &r);
    return double(r.ru_utime.tv_sec + r.ru_stime.tv_sec) +
           1e-6 * double(r.ru_utime.tv_usec + r.ru_stime.tv_usec);
}

/// Medians of the wall and the CPU seconds of `reps` runs of `f`.
std::pair<double, double> medianWallCpu(int reps, const std::function<void()>& f) {
    std::vector<double> wall, cpu;
    for (int i = 0; i < reps; ++i) {
        const double c0 = cpuSeconds();
        wall.push_back(seconds(f));
        cpu.push_back(cpuSeconds() - c0);
    }
    return {bench::median(wall), bench::median(cpu)};
}

/// A latitude-longitude sphere with 2 * nu * (nv - 1) triangles (poles fanned), radius 5 cm.
TriMesh uvSphere(int nu, int nv) {
    TriMesh m;
    const double r = 0.05, pi = 3.14159265358979323846;
    m.vertices.push_back(Vec3(0, 0, r));
    for (int j = 1; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const double th = pi * j / nv, ph = 2 * pi * i / nu;
            m.vertices.push_back(Vec3(r * std::sin(th) * std::cos(ph),
                                      r * std::sin(th) * std::sin(ph), r * std::cos(th)));
        }
    m.vertices.push_back(Vec3(0, 0, -r));
    const int south = int(m.vertices.size()) - 1;
    auto at = [&](int j, int i) { return 1 + (j - 1) * nu + (i % nu); };
    for (int i = 0; i < nu; ++i)
        m.faces.push_back(Face{0, at(1, i), at(1, i + 1)});
    for (int j = 1; j < nv - 1; ++j)
        for (int i = 0; i < nu; ++i) {
            m.faces.push_back(Face{at(j, i), at(j + 1, i), at(j + 1, i + 1)});
            m.faces.push_back(Face{at(j, i), at(j + 1, i + 1), at(j, i + 1)});
        }
    for (int i = 0; i < nu; ++i)
        m.faces.push_back(Face{south, at(nv - 1, i + 1), at(nv - 1, i)});
    return m;
}

void put(std::string& s, const void* p, std::size_t n) {
    s.append(static_cast<const char*>(p), n);
}

std::string fmt(const char* f, double x) {
    char b[48];
    std::snprintf(b, sizeof b, f, x);
    return b;
}

void write(const fs::path& p, const std::string& s) {
    std::ofstream(p, std::ios::binary) << s;
}

std::string objText(const TriMesh& m, bool vtvn) {
    std::string s;
    s.reserve(m.faces.size() * (vtvn ? 100 : 40));
    for (const Vec3& v : m.vertices)
        s += "v " + fmt("%.6f", v.x()) + " " + fmt("%.6f", v.y()) + " " + fmt("%.6f", v.z()) + "\n";
    if (vtvn) {
        for (std::size_t i = 0; i < m.vertices.size(); ++i)
            s += "vt " + fmt("%.6f", double(i % 97) / 97) + " " + fmt("%.6f", double(i % 89) / 89) +
                 "\n";
        for (const Vec3& v : m.vertices) {
            const Vec3 n = v.normalized();
            s += "vn " + fmt("%.6f", n.x()) + " " + fmt("%.6f", n.y()) + " " + fmt("%.6f", n.z()) +
                 "\n";
        }
    }
    for (const Face& f : m.faces) {
        s += "f";
        for (int k = 0; k < 3; ++k) {
            const std::string i = std::to_string(f[k] + 1);
            s += " " + (vtvn ? i + "/" + i + "/" + i : i);
        }
        s += "\n";
    }
    return s;
}

std::string plyBinary(const TriMesh& m) {
    std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " +
                    std::to_string(m.vertices.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                    std::to_string(m.faces.size()) +
                    "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const Vec3& v : m.vertices)
        for (int k = 0; k < 3; ++k) {
            const float f = float(v[k]);
            put(s, &f, 4);
        }
    for (const Face& f : m.faces) {
        s.push_back(3);
        put(s, f.data(), 12);
    }
    return s;
}

std::string plyAscii(const TriMesh& m) {
    std::string s = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(m.vertices.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                    std::to_string(m.faces.size()) +
                    "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const Vec3& v : m.vertices)
        s += fmt("%.6f", v.x()) + " " + fmt("%.6f", v.y()) + " " + fmt("%.6f", v.z()) + "\n";
    for (const Face& f : m.faces)
        s += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) +
             "\n";
    return s;
}

Vec3 normalOf(const TriMesh& m, const Face& f) {
    return (m.vertices[f[1]] - m.vertices[f[0]])
        .cross(m.vertices[f[2]] - m.vertices[f[0]])
        .normalized();
}

std::string stlBinary(const TriMesh& m) {
    std::string s(80, ' ');
    const auto n = std::uint32_t(m.faces.size());
    put(s, &n, 4);
    for (const Face& f : m.faces) {
        const Vec3 nn = normalOf(m, f);
        for (int k = 0; k < 3; ++k) {
            const float x = float(nn[k]);
            put(s, &x, 4);
        }
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k) {
                const float x = float(m.vertices[f[c]][k]);
                put(s, &x, 4);
            }
        s.append(2, '\0');
    }
    return s;
}

std::string stlAscii(const TriMesh& m) {
    std::string s = "solid bench\n";
    for (const Face& f : m.faces) {
        const Vec3 n = normalOf(m, f);
        s += "facet normal " + fmt("%.6e", n.x()) + " " + fmt("%.6e", n.y()) + " " +
             fmt("%.6e", n.z()) + "\nouter loop\n";
        for (int c = 0; c < 3; ++c)
            s += "vertex " + fmt("%.6e", m.vertices[f[c]].x()) + " " +
                 fmt("%.6e", m.vertices[f[c]].y()) + " " + fmt("%.6e", m.vertices[f[c]].z()) + "\n";
        s += "endloop\nendfacet\n";
    }
    return s + "endsolid bench\n";
}

std::string offText(const TriMesh& m) {
    std::string s =
        "OFF\n" + std::to_string(m.vertices.size()) + " " + std::to_string(m.faces.size()) + " 0\n";
    for (const Vec3& v : m.vertices)
        s += fmt("%.6f", v.x()) + " " + fmt("%.6f", v.y()) + " " + fmt("%.6f", v.z()) + "\n";
    for (const Face& f : m.faces)
        s += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) +
             "\n";
    return s;
}

void row(const std::string& name, std::size_t tris, double native, double cpu, double child,
         double assimp) {
    std::printf("%-28s %8zu | %9.4f %9.4f %9.4f %9.4f | %7.1fx\n", name.c_str(), tris, native, cpu,
                child, assimp, native > 0 ? assimp / native : 0.0);
}

void benchFile(const fs::path& f, int reps, int assimpReps, bool withChild) {
    std::size_t tris = 0;
    const auto [native, cpu] = medianWallCpu(reps, [&] { tris = loadMesh(f).faces.size(); });
    LoadOptions lo;
    lo.timeoutSeconds = 600;
    // The same file parsed in the isolated loader process (the helper's --native mode): what a
    // load costs when it goes through the child.
    const double child =
        withChild ? medianOf(reps, [&] { detail::loadInChild(f, lo, noTask(), true); }) : 0.0;
    const double assimp =
        assimpReps > 0 ? medianOf(assimpReps, [&] { detail::readWithAssimp(f); }) : 0.0;
    row(f.filename().string(), tris, native, cpu, child, assimp);
}

} // namespace

int main(int argc, char** argv) {
    int reps = 5;
    bool big = false, withAssimp = true, withChild = true;
    std::vector<fs::path> extra;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--reps" && i + 1 < argc)
            reps = std::max(1, std::atoi(argv[++i]));
        else if (a == "--big")
            big = true;
        else if (a == "--no-assimp")
            withAssimp = false;
        else if (a == "--no-child")
            withChild = false;
        else
            extra.push_back(a);
    }
    const fs::path dir = fs::temp_directory_path() / "graspforge-bench-load";
    fs::create_directories(dir);
    std::printf("GraspForge bench_load: loadMesh (native parser, in process) vs the same parse in "
                "the loader process vs assimp in process; seconds, median of %d runs\n\n",
                reps);
    std::printf("%-28s %8s | %9s %9s %9s %9s | %8s\n", "file", "tris", "native", "nat. cpu",
                "in child", "assimp", "speed-up");
    std::vector<std::pair<std::string, TriMesh>> meshes = {{"15k", uvSphere(100, 76)}};
    if (big)
        meshes.push_back({"2M", uvSphere(1000, 1001)});
    for (const auto& [tag, m] : meshes) {
        const std::vector<std::pair<std::string, std::string>> files = {
            {"sphere" + tag + ".obj", objText(m, false)},
            {"sphere" + tag + "_vt_vn.obj", objText(m, true)},
            {"sphere" + tag + "_binary.ply", plyBinary(m)},
            {"sphere" + tag + "_ascii.ply", plyAscii(m)},
            {"sphere" + tag + "_binary.stl", stlBinary(m)},
            {"sphere" + tag + "_ascii.stl", stlAscii(m)},
            {"sphere" + tag + ".off", offText(m)},
        };
        for (const auto& [name, text] : files) {
            write(dir / name, text);
            benchFile(dir / name, tag == "2M" ? std::max(3, reps / 2) : reps,
                      !withAssimp   ? 0
                      : tag == "2M" ? 1
                                    : 3,
                      withChild);
        }
    }
    for (const fs::path& f : extra)
        benchFile(f, reps, withAssimp ? 3 : 0, withChild);

    if (!withChild)
        return 0;
    // Fixed cost of the loader process: spawn, exec, assimp's start-up, one tiny file back.
    write(dir / "tiny.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    LoadOptions lo;
    const double spawn = medianOf(
        std::max(reps, 10), [&] { detail::loadInChild(dir / "tiny.obj", lo, noTask(), true); });
    std::printf("\nloader process round trip (posix_spawn + exec + one-triangle file): %.4f s\n",
                spawn);

    // What fork() would cost instead, from a parent that looks like a batch run: TBB workers
    // started and 1 GB of touched memory (page tables copied at fork).
    std::vector<char> ballast(std::size_t(1) << 30, 1);
    for (std::size_t i = 0; i < ballast.size(); i += 4096)
        ballast[i] = char(i);
    tbb::parallel_for(0, 1000, [](int) {});
    const double forkCost = medianOf(std::max(reps, 10), [] {
        const pid_t pid = ::fork();
        if (pid == 0)
            ::_exit(0);
        int st = 0;
        ::waitpid(pid, &st, 0);
    });
    std::printf("fork() + _exit + waitpid from a 1 GB multi-threaded parent: %.4f s (for "
                "comparison; not used)\n",
                forkCost);
    const double spawnBig = medianOf(
        std::max(reps, 10), [&] { detail::loadInChild(dir / "tiny.obj", lo, noTask(), true); });
    std::printf("loader process round trip from the same 1 GB parent: %.4f s\n", spawnBig);
    return 0;
}
