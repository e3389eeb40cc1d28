// The on-disk cache of convex decompositions (docs/PHYSICS.md, "The collision model"): one file
// per mesh and collision settings, so that a mesh is decomposed once ever. An entry holds the
// pieces' hull vertices as their exact bits, so a cached model builds the very same Bullet
// shapes as a fresh one.
//
// File layout (machine byte order; a reader of the other order sees a wrong version and
// ignores the file):
//   "GFCOLMDL"  u32 version  u32 n + key (n bytes)  u32 n + kind (n bytes)  u32 pieces
//   per piece: u32 nv, nv x 3 f64 vertices, u32 nf, nf x 3 i32 faces
//   64 bytes: hex SHA-256 of everything before
// Anything that does not parse exactly (short, long, wrong checksum, indices out of range) is
// treated as absent; the caller rebuilds and overwrites it.
#include "core/common/Error.h"
#include "core/common/FileUtil.h"
#include "core/common/Sha256.h"
#include "internal/Collision.h"

#include <cstdlib>
#include <cstring>
#include <mutex>

namespace gf::collision {

namespace {

constexpr char kMagic[8] = {'G', 'F', 'C', 'O', 'L', 'M', 'D', 'L'};
constexpr std::uint32_t kVersion = 1;
/// Sanity bounds for a reader: far above anything the builder writes.
constexpr std::uint32_t kMaxPieces = 1u << 16, kMaxCount = 1u << 22;

template <typename T> void put(std::string& out, const T& v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

struct Reader {
    const std::string& s;
    std::size_t pos = 0;
    bool ok = true;
    template <typename T> T get() {
        T v{};
        if (!ok || s.size() - pos < sizeof(T)) {
            ok = false;
            return v;
        }
        std::memcpy(&v, s.data() + pos, sizeof(T));
        pos += sizeof(T);
        return v;
    }
    std::string bytes(std::size_t n) {
        if (!ok || s.size() - pos < n) {
            ok = false;
            return {};
        }
        std::string out = s.substr(pos, n);
        pos += n;
        return out;
    }
};

/// writeFileAtomic's temporary name is per process: writers in one process take turns.
std::mutex& writeMutex() {
    static std::mutex m;
    return m;
}

std::filesystem::path envPath(const char* name) {
    const char* v = std::getenv(name);
    return v && *v ? std::filesystem::path(v) : std::filesystem::path();
}

} // namespace

std::filesystem::path cacheFolder() {
    if (auto p = envPath("GRASPFORGE_CACHE_DIR"); !p.empty())
        return p / "collision";
    // XDG Base Directory: a relative XDG_CACHE_HOME is invalid and must be ignored.
    if (auto p = envPath("XDG_CACHE_HOME"); !p.empty() && p.is_absolute())
        return p / "graspforge" / "collision";
    if (auto p = envPath("HOME"); !p.empty())
        return p / ".cache" / "graspforge" / "collision";
    return {};
}

std::string meshHash(const TriMesh& mesh) {
    std::string bytes;
    bytes.reserve(mesh.vertices.size() * 24 + mesh.faces.size() * 12 + 16);
    put(bytes, std::uint64_t(mesh.vertices.size()));
    for (const Vec3& v : mesh.vertices)
        for (int k = 0; k < 3; ++k)
            put(bytes, v[k]);
    put(bytes, std::uint64_t(mesh.faces.size()));
    for (const Face& f : mesh.faces)
        for (int k = 0; k < 3; ++k)
            put(bytes, std::int32_t(f[k]));
    return sha256Hex(bytes);
}

std::filesystem::path cacheFile(const std::filesystem::path& folder, const std::string& key) {
    return folder / (key + ".gfcm");
}

std::optional<CachedModel> loadCached(const std::filesystem::path& folder, const std::string& key) {
    try {
        const std::filesystem::path file = cacheFile(folder, key);
        std::error_code ec;
        if (folder.empty() || !std::filesystem::is_regular_file(file, ec))
            return std::nullopt;
        const std::string data = readFile(file);
        if (data.size() < sizeof(kMagic) + 64 || std::memcmp(data.data(), kMagic, 8) != 0)
            return std::nullopt;
        const std::string body = data.substr(0, data.size() - 64);
        if (sha256Hex(body) != data.substr(data.size() - 64))
            return std::nullopt;
        Reader r{body, sizeof(kMagic)};
        if (r.get<std::uint32_t>() != kVersion)
            return std::nullopt;
        const std::uint32_t keyLength = r.get<std::uint32_t>();
        if (r.bytes(keyLength) != key)
            return std::nullopt;
        CachedModel m;
        const std::uint32_t kindLength = r.get<std::uint32_t>();
        if (kindLength > 64)
            return std::nullopt;
        m.kind = r.bytes(kindLength);
        const std::uint32_t pieces = r.get<std::uint32_t>();
        if (!r.ok || pieces == 0 || pieces > kMaxPieces)
            return std::nullopt;
        m.vertices.resize(pieces);
        m.faces.resize(pieces);
        for (std::uint32_t p = 0; p < pieces && r.ok; ++p) {
            const std::uint32_t nv = r.get<std::uint32_t>();
            if (nv < 4 || nv > kMaxCount || body.size() - r.pos < std::size_t(nv) * 24)
                return std::nullopt;
            m.vertices[p].resize(nv);
            for (Vec3& v : m.vertices[p])
                for (int k = 0; k < 3; ++k)
                    v[k] = r.get<double>();
            const std::uint32_t nf = r.get<std::uint32_t>();
            if (nf < 4 || nf > kMaxCount || body.size() - r.pos < std::size_t(nf) * 12)
                return std::nullopt;
            m.faces[p].resize(nf);
            for (Face& f : m.faces[p])
                for (int k = 0; k < 3; ++k) {
                    const std::int32_t i = r.get<std::int32_t>();
                    if (i < 0 || std::uint32_t(i) >= nv)
                        return std::nullopt;
                    f[k] = i;
                }
            for (const Vec3& v : m.vertices[p])
                if (!v.allFinite())
                    return std::nullopt;
        }
        if (!r.ok || r.pos != body.size())
            return std::nullopt;
        return m;
    } catch (...) {
        return std::nullopt; // unreadable: rebuilt by the caller
    }
}

std::string storeCached(const std::filesystem::path& folder, const std::string& key,
                        const CachedModel& model) {
    if (folder.empty())
        return "no cache folder (neither GRASPFORGE_CACHE_DIR, XDG_CACHE_HOME nor HOME is set)";
    std::string out(kMagic, sizeof(kMagic));
    put(out, kVersion);
    put(out, std::uint32_t(key.size()));
    out += key;
    put(out, std::uint32_t(model.kind.size()));
    out += model.kind;
    put(out, std::uint32_t(model.vertices.size()));
    for (std::size_t p = 0; p < model.vertices.size(); ++p) {
        put(out, std::uint32_t(model.vertices[p].size()));
        for (const Vec3& v : model.vertices[p])
            for (int k = 0; k < 3; ++k)
                put(out, v[k]);
        put(out, std::uint32_t(model.faces[p].size()));
        for (const Face& f : model.faces[p])
            for (int k = 0; k < 3; ++k)
                put(out, std::int32_t(f[k]));
    }
    out += sha256Hex(out);
    try {
        std::error_code ec;
        std::filesystem::create_directories(folder, ec);
        if (ec)
            return folder.string() + ": cannot create (" + ec.message() + ")";
        std::lock_guard<std::mutex> lock(writeMutex());
        writeFileAtomic(cacheFile(folder, key), out);
        return {};
    } catch (const std::exception& e) {
        return e.what();
    }
}

} // namespace gf::collision
