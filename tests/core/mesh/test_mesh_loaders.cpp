// The loading path (docs/ARCHITECTURE.md, "Loading"): the native OBJ/STL/PLY/OFF parsers give
// exactly assimp's triangle soup; the isolated loader turns crashes, endless loops, runaway
// memory and cancellation into errors of the one file; a generated fuzz corpus (the known killer
// files plus truncations and byte flips of every format) never reaches the test process.
#include "core/common/Error.h"
#include "core/mesh/Mesh.h"
#include "core/mesh/Primitives.h"
#include "core/mesh/internal/JoinHash.h"
#include "core/mesh/internal/MeshLoad.h"

// Before Qt, whose "emit" macro clashes with a TBB function name.
#include <tbb/task_arena.h>

#include <QtTest>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <thread>
#include <unordered_map>
#include <vector>

#include <dirent.h>
#include <sys/wait.h>

using namespace gf;
namespace fs = std::filesystem;

namespace {

const std::string kModels = GF_ASSIMP_MODELS;

void writeBytes(const fs::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary) << bytes;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

int openDescriptors() {
    int n = 0;
    DIR* d = ::opendir("/proc/self/fd");
    while (dirent* e = ::readdir(d))
        n += e->d_name[0] != '.' ? 1 : 0;
    ::closedir(d);
    return n;
}

/// True when this process has no child (running or unreaped).
bool noChildren() {
    int st = 0;
    return ::waitpid(-1, &st, WNOHANG) < 0 && errno == ECHILD;
}

/// Bitwise equality of two raw meshes, with the first difference in `why`.
bool sameMesh(const TriMesh& a, const TriMesh& b, std::string& why) {
    if (a.vertices.size() != b.vertices.size() || a.faces.size() != b.faces.size()) {
        why = std::to_string(a.vertices.size()) + "/" + std::to_string(a.faces.size()) +
              " vertices/faces vs " + std::to_string(b.vertices.size()) + "/" +
              std::to_string(b.faces.size());
        return false;
    }
    for (std::size_t i = 0; i < a.vertices.size(); ++i)
        if (std::memcmp(a.vertices[i].data(), b.vertices[i].data(), sizeof(double) * 3) != 0) {
            why = "vertex " + std::to_string(i);
            return false;
        }
    for (std::size_t i = 0; i < a.faces.size(); ++i)
        if (a.faces[i] != b.faces[i]) {
            why = "face " + std::to_string(i);
            return false;
        }
    return true;
}

// ---- generated files -------------------------------------------------------------------------

std::string objText(const TriMesh& m, bool withNormalsAndUv, bool quads = false) {
    std::ostringstream s;
    s.precision(9);
    s << "# generated\nmtllib none.mtl\nusemtl skin\n";
    for (const auto& v : m.vertices)
        s << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
    if (withNormalsAndUv) {
        for (std::size_t i = 0; i < m.vertices.size(); ++i)
            s << "vt " << (i % 7) / 7.0 << " " << (i % 5) / 5.0 << "\n";
        for (const auto& v : m.vertices)
            s << "vn " << v.normalized().x() << " " << v.normalized().y() << " "
              << v.normalized().z() << "\n";
    }
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
        const Face& t = m.faces[f];
        s << "f";
        for (int k = 0; k < 3; ++k) {
            s << " " << t[k] + 1;
            if (withNormalsAndUv)
                s << "/" << (t[k] + int(f)) % int(m.vertices.size()) + 1 << "/" << t[k] + 1;
        }
        if (quads && f + 1 < m.faces.size() && f % 2 == 0)
            s << " " << m.faces[f + 1][2] + 1 << (withNormalsAndUv ? "/1/1" : "");
        s << "\n";
    }
    return s.str();
}

/// An OBJ whose faces are spread over objects, groups and material switches (each becomes a
/// mesh of its own in assimp, joined separately), with an object name that comes back.
/// Chains of vertices 3e-6 apart (each within the joiner's 1e-5 of its neighbours, not of the
/// chain's far end) and exact repeats, few enough that many share a bucket of the join table:
/// which unique vertex a corner joins then depends on the bucket order.
TriMesh nearDuplicates() {
    TriMesh m;
    for (int c = 0; c < 12; ++c)
        for (int k = 0; k < 10; ++k)
            m.vertices.push_back(Vec3(0.01 * c, 0.02 + 0.001 * (c % 3), -0.005 * c) +
                                 Vec3(3e-6 * (k % 8), 0, 1e-6 * (k % 3)));
    for (int f = 0; f < 90; ++f)
        m.faces.push_back(Face{10 * (f % 12) + (3 * f) % 10, 10 * ((f + 1) % 12) + (7 * f + 1) % 10,
                               10 * ((f + 5) % 12) + (f / 3) % 10});
    return m;
}

std::string objGroups(const TriMesh& m) {
    std::ostringstream s;
    s.precision(9);
    s << "mtllib none.mtl\n";
    for (const auto& v : m.vertices)
        s << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
    const std::size_t n = m.faces.size();
    const std::map<std::size_t, std::string> marks = {{0, "o body\ng top\nusemtl red\n"},
                                                      {n / 5, "usemtl blue\n"},
                                                      {2 * n / 5, "g bottom\n"},
                                                      {3 * n / 5, "usemtl red\no lid\n"},
                                                      {4 * n / 5, "o body\n"}};
    for (std::size_t f = 0; f < n; ++f) {
        if (marks.count(f))
            s << marks.at(f);
        s << "f " << m.faces[f][0] + 1 << " " << m.faces[f][1] + 1 << " " << m.faces[f][2] + 1
          << "\n";
    }
    return s.str();
}

std::string stlAscii(const TriMesh& m) {
    std::ostringstream s;
    s.precision(9);
    s << "solid generated\n";
    for (const Face& f : m.faces) {
        const Vec3 n = (m.vertices[f[1]] - m.vertices[f[0]])
                           .cross(m.vertices[f[2]] - m.vertices[f[0]])
                           .normalized();
        s << " facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n  outer loop\n";
        for (int k = 0; k < 3; ++k)
            s << "   vertex " << m.vertices[f[k]].x() << " " << m.vertices[f[k]].y() << " "
              << m.vertices[f[k]].z() << "\n";
        s << "  endloop\n endfacet\n";
    }
    s << "endsolid generated\n";
    return s.str();
}

void putF32(std::string& s, float f, bool big = false) {
    char b[4];
    std::memcpy(b, &f, 4);
    if (big)
        std::swap(b[0], b[3]), std::swap(b[1], b[2]);
    s.append(b, 4);
}

void putU32(std::string& s, std::uint32_t u, bool big = false) {
    char b[4];
    std::memcpy(b, &u, 4);
    if (big)
        std::swap(b[0], b[3]), std::swap(b[1], b[2]);
    s.append(b, 4);
}

std::string stlBinary(const TriMesh& m) {
    std::string s(80, ' ');
    putU32(s, std::uint32_t(m.faces.size()));
    for (const Face& f : m.faces) {
        const Vec3 n = (m.vertices[f[1]] - m.vertices[f[0]])
                           .cross(m.vertices[f[2]] - m.vertices[f[0]])
                           .normalized();
        for (int k = 0; k < 3; ++k)
            putF32(s, float(n[k]));
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k)
                putF32(s, float(m.vertices[f[c]][k]));
        s.append(2, '\0');
    }
    return s;
}

/// format: 0 ascii, 1 binary little endian, 2 binary big endian.
std::string plyText(const TriMesh& m, int format, bool normals, bool quads = false) {
    std::ostringstream h;
    h << "ply\nformat "
      << (format == 0   ? "ascii"
          : format == 1 ? "binary_little_endian"
                        : "binary_big_endian")
      << " 1.0\ncomment generated\nelement vertex " << m.vertices.size()
      << "\nproperty float x\nproperty float y\nproperty float z\n";
    if (normals)
        h << "property float nx\nproperty float ny\nproperty float nz\n";
    std::vector<std::vector<int>> faces;
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
        const Face& t = m.faces[f];
        std::vector<int> p = {t[0], t[1], t[2]};
        if (quads && f % 3 == 0) {
            // A fourth corner distinct from the other three (assimp 5.2's binary PLY reader
            // crashes on quads that repeat a vertex; the native parser reads them).
            const Face& u = m.faces[(f + 1) % m.faces.size()];
            int extra = -1;
            for (int k = 2; k >= 0; --k)
                if (u[k] != t[0] && u[k] != t[1] && u[k] != t[2])
                    extra = u[k];
            if (extra >= 0)
                p.push_back(extra);
        }
        faces.push_back(p);
    }
    h << "element face " << faces.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
    std::string s = h.str();
    if (format == 0) {
        std::ostringstream b;
        b.precision(9);
        for (const auto& v : m.vertices) {
            b << v.x() << " " << v.y() << " " << v.z();
            if (normals)
                b << " " << v.normalized().x() << " " << v.normalized().y() << " "
                  << v.normalized().z();
            b << "\n";
        }
        for (const auto& f : faces) {
            b << f.size();
            for (int i : f)
                b << " " << i;
            b << "\n";
        }
        return s + b.str();
    }
    const bool big = format == 2;
    for (const auto& v : m.vertices) {
        for (int k = 0; k < 3; ++k)
            putF32(s, float(v[k]), big);
        if (normals)
            for (int k = 0; k < 3; ++k)
                putF32(s, float(v.normalized()[k]), big);
    }
    for (const auto& f : faces) {
        s.push_back(char(f.size()));
        for (int i : f)
            putU32(s, std::uint32_t(i), big);
    }
    return s;
}

std::string offText(const TriMesh& m) {
    std::ostringstream s;
    s.precision(9);
    s << "OFF\n" << m.vertices.size() << " " << m.faces.size() << " 0\n";
    for (const auto& v : m.vertices)
        s << v.x() << " " << v.y() << " " << v.z() << "\n";
    for (const Face& f : m.faces)
        s << "3 " << f[0] << " " << f[1] << " " << f[2] << "\n";
    return s.str();
}

/// A glTF 2.0 file with one triangle and the given node list (JSON array text) in scene 0.
std::string gltf(const std::string& nodes, const std::string& sceneNodes = "[0]") {
    // Three float vertices, base64 of 36 bytes: (0,0,0) (1,0,0) (0,1,0).
    std::string raw;
    for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f})
        putF32(raw, f);
    static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string b64;
    for (std::size_t i = 0; i < raw.size(); i += 3) {
        const std::uint32_t v = std::uint32_t((unsigned char)raw[i]) << 16 |
                                std::uint32_t((unsigned char)raw[i + 1]) << 8 |
                                std::uint32_t((unsigned char)raw[i + 2]);
        for (int k = 3; k >= 0; --k)
            b64.push_back(tbl[(v >> (6 * k)) & 63]);
    }
    return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":)" + sceneNodes +
           R"(}],"nodes":)" + nodes +
           R"(,"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
           R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",)"
           R"("min":[0,0,0],"max":[1,1,0]}],"bufferViews":[{"buffer":0,"byteLength":36}],)"
           R"("buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,)" +
           b64 + R"("}]})";
}

/// A Collada file with one triangle; `nodes` is put into library_nodes, `scene` into the
/// visual scene, `p` is the index list.
std::string
collada(const std::string& p, const std::string& nodes = "",
        const std::string& scene = "<node id=\"n\"><instance_geometry url=\"#g\"/></node>") {
    // Plain literals: moc's tokenizer trips over multi-line raw strings.
    return "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
           "<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">\n"
           "<library_geometries><geometry id=\"g\"><mesh>\n"
           "<source id=\"pos\"><float_array id=\"pa\" count=\"9\">0 0 0 1 0 0 0 1 0"
           "</float_array>\n"
           "<technique_common><accessor source=\"#pa\" count=\"3\" stride=\"3\">"
           "<param name=\"X\" type=\"float\"/><param name=\"Y\" type=\"float\"/>"
           "<param name=\"Z\" type=\"float\"/></accessor></technique_common></source>\n"
           "<vertices id=\"v\"><input semantic=\"POSITION\" source=\"#pos\"/></vertices>\n"
           "<triangles count=\"1\"><input semantic=\"VERTEX\" source=\"#v\" offset=\"0\"/><p>" +
           p + "</p></triangles>\n</mesh></geometry></library_geometries>\n<library_nodes>" +
           nodes + "</library_nodes>\n<library_visual_scenes><visual_scene id=\"s\">" + scene +
           "</visual_scene></library_visual_scenes>\n"
           "<scene><instance_visual_scene url=\"#s\"/></scene>\n</COLLADA>\n";
}

/// Deterministic byte flips and truncations of a file (xorshift, fixed seed per variant).
std::vector<std::string> mutations(const std::string& base, int flips, int cuts) {
    std::vector<std::string> out;
    std::uint64_t x = 0x9E3779B97F4A7C15ull ^ base.size();
    auto next = [&] {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        return x;
    };
    for (int i = 0; i < cuts; ++i)
        out.push_back(base.substr(0, std::size_t(next() % base.size())));
    for (int i = 0; i < flips; ++i) {
        std::string m = base;
        const int n = 1 + int(next() % 4);
        for (int k = 0; k < n; ++k)
            m[std::size_t(next() % m.size())] = char(next() & 0xff);
        out.push_back(m);
    }
    return out;
}

/// What parseNative makes of a file, as text: the mesh (every coordinate and index), the
/// reason it declines or the MeshError, so that two parses can be compared outcome for outcome.
std::string nativeOutcome(const fs::path& f) {
    const detail::FileBytes bytes = detail::readMeshFile(f);
    std::string why;
    try {
        const std::optional<TriMesh> m = detail::parseNative(f, bytes, noTask(), &why);
        if (!m)
            return "declined: " + why;
        std::ostringstream s;
        s.precision(17);
        s << "mesh " << m->vertices.size() << " " << m->faces.size() << "\n";
        for (const Vec3& v : m->vertices)
            s << v.x() << " " << v.y() << " " << v.z() << "\n";
        for (const Face& t : m->faces)
            s << t[0] << " " << t[1] << " " << t[2] << "\n";
        return s.str();
    } catch (const MeshError& e) {
        return std::string("error: ") + e.what();
    }
}

/// Sets the ASCII STL chunk size for a scope (SIZE_MAX: one chunk, the sequential parse).
struct StlChunkSize {
    std::size_t before;
    explicit StlChunkSize(std::size_t bytes) : before(detail::setAsciiStlChunkBytes(bytes)) {}
    ~StlChunkSize() { detail::setAsciiStlChunkBytes(before); }
};
constexpr std::size_t kOneChunk = std::numeric_limits<std::size_t>::max();

/// parseNative's outcome of `text` written to `f`, chunked with `chunk` bytes, and the same
/// parsed in one piece; also chunked on a single thread.
struct ChunkedAndWhole {
    std::string chunked, whole, oneThread;
};
ChunkedAndWhole parseBothWays(const fs::path& f, const std::string& text, std::size_t chunk) {
    writeBytes(f, text);
    ChunkedAndWhole r;
    {
        const StlChunkSize size(chunk);
        r.chunked = nativeOutcome(f);
        tbb::task_arena single(1);
        single.execute([&] { r.oneThread = nativeOutcome(f); });
    }
    const StlChunkSize size(kOneChunk);
    r.whole = nativeOutcome(f);
    return r;
}

/// The chunk starts of an ASCII STL text (its body after the "solid" line).
std::vector<std::size_t> chunkOffsets(const std::string& text) {
    const char* body = text.c_str() + text.find('\n') + 1;
    std::vector<std::size_t> out;
    for (const char* p : detail::stlChunkStarts(body, text.c_str() + text.size()))
        out.push_back(std::size_t(p - text.c_str()));
    return out;
}

LoadOptions quickLimits() {
    LoadOptions o;
    o.timeoutSeconds = 2.0;
    o.memoryBytes = 512.0 * 1024 * 1024;
    return o;
}

} // namespace

class TestMeshLoaders : public QObject {
    Q_OBJECT

    QTemporaryDir tmp_;
    fs::path dir() const { return tmp_.path().toStdString(); }

    /// The corpus files the native parsers must reproduce: assimp's test models of the four
    /// formats, some CGAL meshes, and generated variants (normals, texture coordinates, quads,
    /// both PLY byte orders).
    std::vector<fs::path> parityCorpus() {
        std::vector<fs::path> files;
        for (const char* sub : {"OBJ", "PLY", "STL", "OFF"})
            for (const auto& e : fs::directory_iterator(kModels + "/" + sub))
                if (e.is_regular_file() && e.path().extension() != ".mtl" &&
                    e.path().extension() != ".jpg")
                    files.push_back(e.path());
        const fs::path cgal = dir() / "cgal";
        if (!fs::exists(cgal / "data")) {
            fs::create_directories(cgal);
            const std::string cmd =
                "tar xzf /usr/share/doc/libcgal-dev/data.tar.gz -C '" + cgal.string() +
                "' data/meshes/elephant.off data/meshes/cube_quad.off data/meshes/fandisk.off "
                "data/meshes/mushroom.off data/meshes/b9.ply data/meshes/colored_tetra.ply "
                "data/meshes/cross_quad.off data/meshes/anchor.off data/meshes/bunny00.off "
                "data/meshes/icosahedron.off data/meshes/negative.off "
                "data/meshes/ChineseDragon-10kv.off "
                "data/meshes/pinion.off data/meshes/rotor.off 2>/dev/null";
            if (std::system(cmd.c_str()) != 0)
                qFatal("cannot extract the CGAL meshes");
        }
        for (const auto& e : fs::directory_iterator(cgal / "data" / "meshes"))
            files.push_back(e.path());
        const TriMesh sphere = primitives::sphere(0.05, 3);
        const TriMesh box = primitives::box(0.04, 0.05, 0.06, 3);
        const TriMesh near = nearDuplicates();
        const std::map<std::string, std::string> gen = {
            {"near.obj", objText(near, false)},
            {"near_vt_vn.obj", objText(near, true)},
            {"near_ascii.stl", stlAscii(near)},
            {"near_binary.stl", stlBinary(near)},
            {"near_ascii.ply", plyText(near, 0, false)},
            {"near_le_normals.ply", plyText(near, 1, true)},
            {"near.off", offText(near)},
            {"sphere.obj", objText(sphere, false)},
            {"sphere_vt_vn.obj", objText(sphere, true)},
            {"box_quads.obj", objText(box, false, true)},
            {"sphere_groups.obj", objGroups(sphere)},
            {"box_quads_vt_vn.obj", objText(box, true, true)},
            {"sphere_ascii.stl", stlAscii(sphere)},
            {"sphere_binary.stl", stlBinary(sphere)},
            {"box_binary.stl", stlBinary(box)},
            {"sphere_ascii.ply", plyText(sphere, 0, false)},
            {"sphere_le_normals.ply", plyText(sphere, 1, true)},
            {"sphere_be.ply", plyText(sphere, 2, false)},
            // (No binary PLY with quads: assimp 5.2's binary reader aborts on some of them, so
            // there is nothing to compare with; the native parser reads them, see the fuzz bases.)
            {"box_quads_ascii.ply", plyText(box, 0, true, true)},
            {"sphere.off", offText(sphere)},
        };
        for (const auto& [name, text] : gen) {
            writeBytes(dir() / name, text);
            files.push_back(dir() / name);
        }
        return files;
    }

private slots:
    void initTestCase() {
        // GF_KEEP_TEST_FILES=1 keeps the generated corpus for a look at a failure.
        tmp_.setAutoRemove(qEnvironmentVariableIsEmpty("GF_KEEP_TEST_FILES"));
    }

    void nativeParsersReproduceAssimp() {
        int parsed = 0, declined = 0;
        QStringList declinedNames;
        for (const fs::path& f : parityCorpus()) {
            const detail::FileBytes bytes = detail::readMeshFile(f);
            std::string why;
            std::optional<TriMesh> native;
            try {
                native = detail::parseNative(f, bytes, noTask(), &why);
            } catch (const MeshError&) {
                // A file the native parser calls broken must be one assimp cannot read either.
                bool assimpReads = true;
                try {
                    const TriMesh a = detail::readWithAssimp(f);
                    detail::checkLoadedMesh(f, a);
                } catch (const MeshError&) {
                    assimpReads = false;
                }
                QVERIFY2(!assimpReads, f.c_str());
                continue;
            }
            if (!native) {
                ++declined;
                declinedNames << QString::fromStdString(f.filename().string() + " (" + why + ")");
                continue;
            }
            TriMesh ref;
            try {
                ref = detail::readWithAssimp(f);
            } catch (const MeshError& e) {
                QFAIL(qPrintable(QString::fromStdString(f.string()) +
                                 ": parsed natively but assimp fails: " + e.what()));
            }
            std::string diff;
            QVERIFY2(sameMesh(*native, ref, diff),
                     qPrintable(QString::fromStdString(f.string() + ": " + diff)));
            ++parsed;
        }
        qInfo("%d files parsed natively and identical to assimp, %d left to assimp: %s", parsed,
              declined, qPrintable(declinedNames.join(", ")));
        // The common files must take the fast path (not a vacuous comparison).
        QVERIFY2(parsed >= 30, qPrintable(declinedNames.join(", ")));
    }

    void joinHashIsTheStandardLibrarys() {
        // The joiner's inline std::hash<float> against the library's, on special values and
        // bit patterns of every kind (normal, subnormal, NaN payloads, infinities).
        const float special[] = {0.0f,
                                 -0.0f,
                                 1.0f,
                                 -1.0f,
                                 std::numeric_limits<float>::infinity(),
                                 -std::numeric_limits<float>::infinity(),
                                 std::numeric_limits<float>::quiet_NaN(),
                                 std::numeric_limits<float>::denorm_min(),
                                 std::numeric_limits<float>::min(),
                                 std::numeric_limits<float>::max(),
                                 0.05f,
                                 -3e-6f};
        for (float x : special)
            QCOMPARE(detail::libstdcxxFloatHash(x), std::hash<float>()(x));
        std::uint32_t bits = 0x12345678u;
        for (int i = 0; i < 200000; ++i) {
            bits = bits * 1664525u + 1013904223u;
            float x;
            std::memcpy(&x, &bits, 4);
            QCOMPARE(detail::libstdcxxFloatHash(x), std::hash<float>()(x));
            QCOMPARE(detail::floatHash(x), std::hash<float>()(x));
        }
    }

    void bucketCountIsTheStandardLibrarys() {
        // The joiner's bucket count from libstdc++'s rehash policy against real tables, up to
        // the 6M corners of a 2M-triangle STL and past it.
        std::vector<std::size_t> sizes = {1, 2, 3, 4, 5, 7, 8, 11, 12, 13, 100, 1000, 4096};
        for (std::size_t n = 17; n < 20'000'000; n = n * 3 / 2 + 1)
            sizes.push_back(n);
        sizes.push_back(6'000'000);
        for (std::size_t n : sizes) {
            std::unordered_map<int, int> table(n);
            table.reserve(n);
            QCOMPARE(detail::libstdcxxBucketCount(n), table.bucket_count());
        }
    }

    void fastModIsTheRemainder() {
        // Bucket counts of std::unordered_map (primes), powers of two, 1, and the extremes.
        std::vector<std::uint64_t> divisors = {
            1, 2, 3, 7, 1031, 1056323, 6291469, (1ull << 32) + 15, 1ull << 40, ~0ull - 58, ~0ull};
        for (std::size_t n : {10, 1000, 1000000, 6000000}) {
            std::unordered_map<int, int> probe(n);
            probe.reserve(n);
            divisors.push_back(probe.bucket_count());
        }
        std::uint64_t a = 88172645463325252ull;
        for (std::uint64_t d : divisors) {
            const detail::FastMod mod(d);
            const std::uint64_t edges[] = {0, 1, d - 1, d, d + 1, 2 * d - 1, ~0ull, ~0ull - d};
            for (std::uint64_t x : edges)
                QCOMPARE(mod(x), x % d);
            for (int i = 0; i < 20000; ++i) {
                a ^= a << 13; // xorshift64
                a ^= a >> 7;
                a ^= a << 17;
                QCOMPARE(mod(a), a % d);
            }
        }
    }

    void asciiStlChunksParseAsOnePiece() {
        // The chunked parse of a large ASCII STL gives assimp's mesh, whatever the thread count;
        // a tiny chunk size takes that path on a small file (dozens of chunks).
        const std::string text = stlAscii(primitives::sphere(0.05, 3));
        const std::size_t chunk = 4096;
        const std::vector<std::size_t> cuts = chunkOffsets(text);
        {
            const StlChunkSize size(chunk);
            const std::vector<std::size_t> small = chunkOffsets(text);
            QVERIFY2(small.size() > 20, qPrintable(QString::number(small.size())));
            for (std::size_t i = 1; i < small.size(); ++i) {
                // Each cut is a line start whose first word is "facet", about a chunk apart.
                QCOMPARE(text[small[i] - 1], '\n');
                QCOMPARE(text.substr(small[i], 7), std::string(" facet "));
                QVERIFY(small[i] - small[i - 1] >= chunk);
            }
            QVERIFY(text.size() - small.back() >= chunk);
        }
        QCOMPARE(cuts.size(), std::size_t(1)); // below the default size: one piece
        const fs::path f = dir() / "chunked.stl";
        const ChunkedAndWhole r = parseBothWays(f, text, chunk);
        QVERIFY(r.chunked.rfind("mesh ", 0) == 0);
        QCOMPARE(r.chunked, r.whole);
        QCOMPARE(r.oneThread, r.whole);
        std::string diff;
        const detail::FileBytes bytes = detail::readMeshFile(f);
        const StlChunkSize size(chunk);
        std::string why;
        const std::optional<TriMesh> native = detail::parseNative(f, bytes, noTask(), &why);
        QVERIFY2(native, why.c_str());
        QVERIFY2(sameMesh(*native, detail::readWithAssimp(f), diff), diff.c_str());
    }

    void asciiStlChunksAtTheDefaultSize() {
        // A 39 MB file (the same facets twice) is cut at the default size and parses to the
        // mesh of the one-piece parse.
        const std::string one = stlAscii(primitives::sphere(0.05, 6));
        const std::size_t body = one.find('\n') + 1, tail = one.rfind("endsolid");
        const std::string text = one.substr(0, tail) + one.substr(body);
        QVERIFY2(text.size() > 35'000'000, qPrintable(QString::number(text.size())));
        const std::vector<std::size_t> cuts = chunkOffsets(text);
        QVERIFY2(cuts.size() == 2, qPrintable(QString::number(cuts.size())));
        QCOMPARE(text.substr(cuts[1] - 1, 8), std::string("\n facet "));
        const ChunkedAndWhole r = parseBothWays(dir() / "big_ascii.stl", text, 0);
        QVERIFY(r.whole.rfind("mesh 245760 163840\n", 0) == 0);
        QCOMPARE(r.chunked, r.whole);
        QCOMPARE(r.oneThread, r.whole);
    }

    void hostileAsciiStlChunks() {
        // Broken files fail the same way chunked as in one piece: the first failure in file
        // order decides (decline reason or MeshError text), wherever the chunks are cut.
        const std::string text = stlAscii(primitives::sphere(0.05, 3));
        const std::size_t chunk = 4096;
        std::vector<std::size_t> cuts;
        {
            const StlChunkSize size(chunk);
            cuts = chunkOffsets(text);
        }
        QVERIFY(cuts.size() > 5);
        const fs::path f = dir() / "hostile.stl";
        auto same = [&](const std::string& t, const char* expect) {
            const ChunkedAndWhole r = parseBothWays(f, t, chunk);
            QCOMPARE(r.chunked, r.whole);
            QCOMPARE(r.oneThread, r.whole);
            QVERIFY2(r.whole.find(expect) != std::string::npos,
                     qPrintable(QString::fromStdString(r.whole.substr(0, 200) + " / " + expect)));
        };
        // Truncated in the middle of the second chunk, between two facets (no "endsolid") and
        // inside a number.
        const std::size_t mid = (cuts[1] + cuts[2]) / 2;
        same(text.substr(0, text.find("endfacet\n", mid) + 9), "ends without \"endsolid\"");
        same(text.substr(0, text.find("vertex", mid) + 9), "a number assimp reads differently");
        // "endsolid" in the first chunk, with facets after it; a second solid after the first.
        const std::size_t second = text.find(" facet", text.find(" facet") + 1);
        same(text.substr(0, second) + "endsolid generated\n" + text.substr(second),
             "several solids");
        same(text + "solid two\n" + text.substr(text.find('\n') + 1), "several solids");
        // Two broken facets in different chunks: the earlier one's reason.
        std::string two = text;
        two.replace(two.find("outer loop", cuts[4]), 10, "outer lopp");
        two.replace(two.find("endloop", cuts[2]), 7, "endlooq");
        same(two, "without the expected \"endloop\"");
        // An unknown statement where a chunk starts; an empty solid.
        std::string odd = text;
        odd.replace(odd.find("facet", cuts[3]), 5, "facer");
        same(odd, "statement \"facer\"");
        same("solid empty\nendsolid empty\n", "without facets");
        // Every truncation point, a prime stride apart.
        for (std::size_t end = 50; end < text.size(); end += 997) {
            const ChunkedAndWhole r = parseBothWays(f, text.substr(0, end), chunk);
            QVERIFY2(r.chunked == r.whole && r.oneThread == r.whole,
                     qPrintable(QString::number(end)));
            QVERIFY(r.whole.rfind("mesh ", 0) != 0);
        }
    }

    void loaderProcessFailuresAreMeshErrors() {
        struct Case {
            std::string name, bytes, expect;
        };
        std::string chain = "[";
        for (int i = 0; i < 20000; ++i)
            chain += "{\"children\":[" + std::to_string(i + 1) + "]},";
        chain += "{\"mesh\":0}]";
        std::string doubled = "[";
        for (int i = 0; i < 30; ++i)
            doubled +=
                "{\"children\":[" + std::to_string(i + 1) + "," + std::to_string(i + 1) + "]},";
        doubled += "{\"mesh\":0}]";
        const std::vector<Case> cases = {
            {"deep_chain.gltf", gltf(chain), "?"},
            {"brackets.gltf", std::string(200000, '['), ""},
            {"cycle.dae",
             collada("0 1 2",
                     "<node id=\"a\"><instance_node url=\"#b\"/></node>"
                     "<node id=\"b\"><instance_node url=\"#a\"/></node>",
                     "<node id=\"r\"><instance_node url=\"#a\"/></node>"),
             "crashed"},
            {"nan_index.dae", collada("0 1 nan"), "(mesh.load_"},
            {"inf_index.dae", collada("0 inf 2"), "(mesh.load_"},
            {"denormal_index.dae", collada("1e-320 1 2"), "(mesh.load_"},
            {"doubled_children.gltf", gltf(doubled), ""},
            {"brackets_deep.gltf", "{\"asset\":" + std::string(200000, '['), ""},
        };
        LoadOptions lim = quickLimits();
        lim.memoryBytes = 256.0 * 1024 * 1024;
        const int fds = openDescriptors();
        for (const Case& c : cases) {
            const fs::path f = dir() / c.name;
            writeBytes(f, c.bytes);
            try {
                const TriMesh m = loadMesh(f, lim);
                // assimp survives some of them in the loader's own 8 MiB main stack (in a
                // worker thread of the batch it did not); loading is fine, crashing is not.
                QVERIFY2(c.expect == "?", qPrintable(QString::fromStdString(c.name) + " loaded"));
            } catch (const MeshError& e) {
                const std::string msg = e.what();
                QVERIFY2(msg.rfind(f.string() + ": ", 0) == 0, msg.c_str());
                if (!c.expect.empty() && c.expect != "?")
                    QVERIFY2(msg.find(c.expect) != std::string::npos, msg.c_str());
            }
        }
        QCOMPARE(openDescriptors(), fds);
        QVERIFY(noChildren());
    }

    void truncatedPlyHeadersFailAtOnce() {
        // assimp spins forever on these; the native parser names what is missing.
        const std::vector<std::string> heads = {
            "ply\nformat ascii 1.0\n",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n",
            "ply\nformat binary_little_endian 1.0\nelement vertex 3\n",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            "end_header\n0 0 0\n1 0 0\n"};
        for (std::size_t i = 0; i < heads.size(); ++i) {
            const fs::path f = dir() / ("trunc" + std::to_string(i) + ".ply");
            writeBytes(f, heads[i]);
            try {
                loadMesh(f, quickLimits());
                QFAIL("loaded");
            } catch (const MeshError& e) {
                const std::string msg = e.what();
                QVERIFY2(msg.find("end_header") != std::string::npos ||
                             msg.find("truncated") != std::string::npos ||
                             msg.find("more than") != std::string::npos,
                         msg.c_str());
                QVERIFY2(msg.find("mesh.load_timeout") == std::string::npos, msg.c_str());
            }
        }
    }

    void timeoutKillsTheLoader() {
        // assimp's PLY reader spins in a seek on a header without end_header (the native parser
        // refuses it before, so call the isolated loader directly).
        const fs::path f = dir() / "spin.ply";
        writeBytes(f, "ply\nformat ascii 1.0\n");
        LoadOptions lim = quickLimits();
        lim.timeoutSeconds = 0.5;
        try {
            detail::loadInChild(f, lim, noTask());
            QFAIL("loaded");
        } catch (const MeshError& e) {
            QCOMPARE(std::string(e.what()),
                     f.string() + ": the mesh loader was killed after 0.5 s (mesh.load_timeout)");
        }
        QVERIFY(noChildren());
    }

    void cancellationKillsTheLoader() {
        const fs::path f = dir() / "spin2.ply";
        writeBytes(f, "ply\nformat ascii 1.0\n");
        std::atomic<bool> cancel{false};
        TaskContext task;
        task.cancelFlag = &cancel;
        LoadOptions lim = quickLimits();
        lim.timeoutSeconds = 600; // only the cancellation can end it
        std::thread canceller([&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(300));
            cancel = true;
        });
        bool cancelled = false;
        try {
            detail::loadInChild(f, lim, task);
        } catch (const Cancelled&) {
            cancelled = true;
        } catch (const MeshError& e) {
            QWARN(e.what());
        }
        canceller.join();
        QVERIFY(cancelled);
        QVERIFY(noChildren());
    }

    void assimpFormatsLoadThroughTheLoader() {
        // A Collada and a glTF file come back through the loader process exactly as assimp
        // reads them in this process.
        for (const std::string& f : {kModels + "/Collada/duck.dae",
                                     kModels + "/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb"}) {
            const TriMesh viaChild = loadMesh(f, quickLimits());
            const TriMesh direct = detail::readWithAssimp(f);
            std::string diff;
            QVERIFY2(sameMesh(viaChild, direct, diff), (f + ": " + diff).c_str());
        }
        // The native formats through the loader process too (the --native mode of the helper).
        const fs::path obj = kModels + "/OBJ/spider.obj";
        std::string diff;
        QVERIFY(
            sameMesh(detail::loadInChild(obj, quickLimits(), noTask(), true), loadMesh(obj), diff));
    }

    void missingLoaderIsNamed() {
        qputenv("GRASPFORGE_MESH_LOADER", "/nonexistent/graspforge-mesh-loader");
        bool named = false;
        try {
            loadMesh(kModels + "/Collada/duck.dae", quickLimits());
        } catch (const MeshError& e) {
            named = std::string(e.what()).find("/nonexistent/graspforge-mesh-loader") !=
                    std::string::npos;
        }
        qunsetenv("GRASPFORGE_MESH_LOADER");
        QVERIFY(named);
        // Native formats do not need it.
        qputenv("GRASPFORGE_MESH_LOADER", "/nonexistent/graspforge-mesh-loader");
        const TriMesh m = loadMesh(kModels + "/OBJ/box.obj");
        qunsetenv("GRASPFORGE_MESH_LOADER");
        QCOMPARE(m.faces.size(), std::size_t(12));
    }

    void nativeLimitIsChecked() {
        const fs::path f = dir() / "big.obj";
        writeBytes(f, objText(primitives::sphere(0.05, 4), false));
        LoadOptions lim;
        lim.memoryBytes = 64 * 1024; // far less than the file needs
        try {
            loadMesh(f, lim);
            QFAIL("loaded");
        } catch (const MeshError& e) {
            QVERIFY2(std::string(e.what()).find("mesh.load_memory") != std::string::npos, e.what());
        }
    }

    void fuzzCorpusFailsCleanly() {
        // Bases of every format the native parsers and assimp read, each truncated and
        // byte-flipped; plus the killer files. Every load either gives a sane mesh or a
        // MeshError naming the file; nothing else escapes, no loader is left behind.
        const TriMesh box = primitives::box(0.04, 0.05, 0.06, 1);
        std::vector<std::pair<std::string, std::string>> bases = {
            {"obj", objText(box, true, true)},
            {"stl", stlAscii(box)},
            {"stl", stlBinary(box)},
            {"ply", plyText(box, 0, true, true)},
            {"ply", plyText(box, 1, false)},
            {"ply", plyText(box, 2, true)},
            {"off", offText(box)},
            {"gltf", gltf("[{\"mesh\":0}]")},
            {"dae", collada("0 1 2")},
            {"glb", slurp(kModels + "/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb")},
            {"3ds", slurp(kModels + "/3DS/fels.3ds")},
            {"fbx", slurp(kModels + "/FBX/box.fbx")},
        };
        std::vector<std::pair<fs::path, std::string>> corpus;
        int n = 0;
        for (const auto& [ext, base] : bases)
            for (const std::string& m : mutations(base, 10, 7))
                corpus.push_back({dir() / ("fuzz" + std::to_string(n++) + "." + ext), m});
        corpus.push_back({dir() / "fuzz_ply22.ply", "ply\nformat ascii 1.0\n"});
        corpus.push_back({dir() / "fuzz_nan.dae", collada("0 1 nan")});
        corpus.push_back({dir() / "fuzz_empty.obj", ""});
        corpus.push_back({dir() / "fuzz_zero.stl", std::string(84, '\0')});
        const int fds = openDescriptors();
        int loaded = 0, failed = 0;
        std::map<std::string, int> kinds;
        for (const auto& [path, bytes] : corpus) {
            writeBytes(path, bytes);
            try {
                const TriMesh m = loadMesh(path, quickLimits());
                QVERIFY(!m.faces.empty());
                for (const Face& f : m.faces)
                    for (int i : f)
                        QVERIFY(i >= 0 && std::size_t(i) < m.vertices.size());
                for (const Vec3& v : m.vertices)
                    QVERIFY(v.allFinite());
                ++loaded;
            } catch (const MeshError& e) {
                const std::string msg = e.what();
                QVERIFY2(msg.rfind(path.string() + ": ", 0) == 0 &&
                             msg.size() > path.string().size() + 10,
                         msg.c_str());
                ++failed;
                ++kinds[msg.find("crashed") != std::string::npos        ? "crashed"
                        : msg.find("load_timeout") != std::string::npos ? "timeout"
                        : msg.find("load_memory") != std::string::npos  ? "memory"
                                                                        : "error"];
            }
        }
        qInfo("fuzz corpus: %d files, %d loaded, %d failed (%d crashes, %d timeouts, %d memory)",
              int(corpus.size()), loaded, failed, kinds["crashed"], kinds["timeout"],
              kinds["memory"]);
        QVERIFY(corpus.size() >= 200);
        QVERIFY(failed > 0 && loaded > 0);
        QCOMPARE(openDescriptors(), fds);
        QVERIFY(noChildren());
    }
};

QTEST_GUILESS_MAIN(TestMeshLoaders)
#include "test_mesh_loaders.moc"
