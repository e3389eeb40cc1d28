// loadMesh(): the loading path of the mesh stage (docs/ARCHITECTURE.md, "Loading"). OBJ, STL, PLY
// and OFF go to the native parsers (MeshNative.cpp) in this process; everything else, and every
// file they leave alone, is read by assimp in the isolated loader process (MeshChild.cpp).
#include "core/common/Error.h"
#include "core/mesh/Mesh.h"
#include "core/mesh/MeshPreflight.h"
#include "internal/BigBuffer.h"
#include "internal/MeshLoad.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace gf {
namespace detail {
namespace {

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& what) {
    throw MeshError(file.string() + ": " + what);
}

/// Peak memory of a native parse per byte of file: the file itself, the parsed floats and
/// indices, the join table. Measured at 3-5 on OBJ/PLY/STL/OFF; 8 leaves room.
constexpr double kNativeBytesPerFileByte = 8.0;

std::string lowerExtension(const std::filesystem::path& p) {
    std::string e = p.extension().string();
    std::transform(e.begin(), e.end(), e.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return e;
}

std::string fmtGiB(double bytes) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g GiB", bytes / (1024.0 * 1024.0 * 1024.0));
    return buf;
}

} // namespace

FileBytes readMeshFile(const std::filesystem::path& file) {
    FileBytes out;
    const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        fail(file, std::string("cannot open the file for reading: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(fd);
        fail(file, "is not a regular file");
    }
    // Huge pages for the buffer before resize() writes it (internal/BigBuffer.h).
    reserveBig(out.bytes, std::size_t(st.st_size));
    out.bytes.resize(std::size_t(st.st_size));
    std::size_t got = 0;
    while (got < out.bytes.size()) {
        const ssize_t r = ::read(fd, out.bytes.data() + got, out.bytes.size() - got);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0)
            break;
        got += std::size_t(r);
    }
    ::close(fd);
    // A file that shrank while being read is parsed as far as it goes (and std::string keeps
    // the terminating NUL the parsers rely on).
    out.bytes.resize(got);
    return out;
}

std::string nativeFormat(const std::filesystem::path& file, std::string_view head) {
    const std::string ext = lowerExtension(file);
    if (ext == ".obj")
        return "obj";
    if (ext == ".stl")
        return "stl";
    if (ext == ".ply")
        return head.substr(0, 3) == "ply" ? "ply" : "";
    if (ext == ".off")
        return "off";
    return "";
}

void checkLoadedMesh(const std::filesystem::path& file, const TriMesh& out) {
    if (out.faces.empty())
        fail(file, "the file contains no triangles (only points, lines or empty meshes)");
    std::size_t proper = 0;
    for (const Face& f : out.faces)
        proper += (f[0] != f[1] && f[1] != f[2] && f[0] != f[2]) ? 1 : 0;
    if (proper == 0) {
        // e.g. OFF/invalid.off, where assimp reads garbage face lines as index repeats.
        fail(file, "the file contains no valid triangles (all " + std::to_string(out.faces.size()) +
                       " faces repeat a vertex)");
    }
    std::size_t nonFinite = 0;
    for (const Vec3& v : out.vertices)
        nonFinite += v.allFinite() ? 0 : 1;
    if (nonFinite > 0) {
        fail(file, std::to_string(nonFinite) + " of " + std::to_string(out.vertices.size()) +
                       " vertices have NaN or infinite coordinates");
    }
}

} // namespace detail

TriMesh loadMesh(const std::filesystem::path& file, const LoadOptions& opts,
                 const TaskContext& task) {
    using namespace detail;
    std::error_code ec;
    const auto status = std::filesystem::status(file, ec);
    if (!std::filesystem::exists(status)) {
        const auto link = std::filesystem::symlink_status(file, ec);
        fail(file, std::filesystem::is_symlink(link) ? "is a dangling or looping symbolic link"
                                                     : "file not found");
    }
    if (std::filesystem::is_directory(status))
        fail(file, "is a directory, expected a mesh file");
    if (!std::filesystem::is_regular_file(status)) {
        const char* what = std::filesystem::is_fifo(status)             ? "a named pipe (FIFO)"
                           : std::filesystem::is_character_file(status) ? "a character device"
                           : std::filesystem::is_block_file(status)     ? "a block device"
                           : std::filesystem::is_socket(status)         ? "a socket"
                                                                        : "not a regular file";
        fail(file, std::string("is ") + what + ", expected a mesh file");
    }
    {
        std::ifstream probe(file, std::ios::binary);
        if (!probe)
            fail(file, "cannot open the file for reading (permissions?)");
    }
    const auto size = std::filesystem::file_size(file, ec);
    if (!ec && size == 0)
        fail(file, "the file is empty");
    preflightMeshFile(file);
    task.checkCancel();

    std::string head(64, '\0');
    {
        std::ifstream in(file, std::ios::binary);
        in.read(head.data(), std::streamsize(head.size()));
        head.resize(std::size_t(in.gcount()));
    }
    if (!nativeFormat(file, head).empty()) {
        const double need = double(size) * kNativeBytesPerFileByte;
        if (need > opts.memoryBytes)
            fail(file, "a " + fmtGiB(double(size)) + " file needs about " + fmtGiB(need) +
                           " to load, more than mesh.load_memory (" + fmtGiB(opts.memoryBytes) +
                           ")");
        const FileBytes bytes = readMeshFile(file);
        std::string declined;
        if (auto mesh = parseNative(file, bytes, task, &declined)) {
            checkLoadedMesh(file, *mesh);
            return std::move(*mesh);
        }
    }
    TriMesh mesh = loadInChild(file, opts, task);
    checkLoadedMesh(file, mesh);
    return mesh;
}

TriMesh loadMesh(const std::filesystem::path& file) {
    return loadMesh(file, LoadOptions{});
}

} // namespace gf
