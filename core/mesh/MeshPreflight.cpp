#include "core/mesh/MeshPreflight.h"

#include "core/common/Error.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

namespace gf {
namespace {

std::string lowerExt(const std::filesystem::path& p) {
    std::string e = p.extension().string();
    std::transform(e.begin(), e.end(), e.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return e;
}

[[noreturn]] void tooBig(const std::filesystem::path& file, const std::string& what,
                         std::uintmax_t declared, std::uintmax_t size) {
    throw MeshError(file.string() + ": the header declares " + std::to_string(declared) + " " +
                    what + " but the file has only " + std::to_string(size) +
                    " bytes (corrupt or truncated file)");
}

} // namespace

void preflightMeshFile(const std::filesystem::path& file) {
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(file, ec);
    if (ec)
        return; // the loader reports unreadable files with its own message
    const std::string ext = lowerExt(file);
    std::ifstream in(file, std::ios::binary);
    if (!in)
        return;
    if (ext == ".off") {
        // "OFF" (optionally on the same line as the counts), then "nv nf ne". Each vertex needs
        // at least 6 bytes ("0 0 0\n"), each face at least 8 ("3 0 1 2\n").
        std::string head;
        head.resize(4096);
        in.read(head.data(), std::streamsize(head.size()));
        head.resize(std::size_t(in.gcount()));
        std::istringstream ss(head);
        std::string tok;
        ss >> tok;
        if (tok.find("OFF") == std::string::npos)
            return;
        std::string line;
        // Skip comment lines between the magic and the counts.
        long double nv = -1, nf = -1;
        while (ss >> tok) {
            if (tok[0] == '#') {
                std::getline(ss, line);
                continue;
            }
            try {
                nv = std::stold(tok);
            } catch (...) {
                return;
            }
            ss >> nf;
            break;
        }
        if (nv > 0 && nv * 6 > (long double)size)
            tooBig(file, "vertices", std::uintmax_t(nv), size);
        if (nf > 0 && nf * 8 > (long double)size)
            tooBig(file, "faces", std::uintmax_t(nf), size);
    } else if (ext == ".ply") {
        std::string line;
        bool binary = false;
        long double total = 0;
        for (int i = 0; i < 200 && std::getline(in, line); ++i) {
            std::istringstream ls(line);
            std::string kw, kind;
            ls >> kw;
            if (kw == "format")
                binary = line.find("binary") != std::string::npos;
            if (kw == "element") {
                long double n = 0;
                ls >> kind >> n;
                // ascii: at least 2 bytes per element ("0\n"); binary: at least 1 byte.
                total += n * (binary ? 1 : 2);
            }
            if (kw == "end_header")
                break;
        }
        if (total > (long double)size)
            tooBig(file, "elements", std::uintmax_t(total), size);
    } else if (ext == ".stl" && size >= 84) {
        char head[84];
        in.read(head, 84);
        const std::string start(head, 5);
        if (start == "solid")
            return; // ascii (or a binary file whose header starts with "solid": let assimp decide)
        const std::uint32_t n = std::uint32_t((unsigned char)head[80]) |
                                std::uint32_t((unsigned char)head[81]) << 8 |
                                std::uint32_t((unsigned char)head[82]) << 16 |
                                std::uint32_t((unsigned char)head[83]) << 24;
        if (84 + std::uintmax_t(n) * 50 > size)
            tooBig(file, "triangles", n, size);
    }
}

} // namespace gf
