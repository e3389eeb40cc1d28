// Reading a mesh file with assimp (docs/DESIGN.md 3.1): every format assimp knows ends up as one
// indexed triangle soup in file units; cleaning (weld, degenerate/duplicate faces) is
// prepareMesh's job. This runs only inside the isolated loader process (MeshChild.cpp) or in
// tests: assimp is not safe on hostile input (stack overflows, unbounded memory, endless loops).
#include "core/common/Error.h"
#include "core/mesh/Mesh.h"
#include "internal/MeshLoad.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace gf {
namespace {

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& what) {
    throw MeshError(file.string() + ": " + what);
}

/// Appends the triangles of one assimp mesh, transformed by the node's global matrix.
/// Returns the number of triangles added.
std::size_t appendMesh(const aiMesh& m, const aiMatrix4x4& global, TriMesh& out) {
    if (m.mNumVertices == 0 || m.mVertices == nullptr || m.mFaces == nullptr) {
        return 0;
    }
    // A mirroring transform (negative determinant) reverses the winding; flip the faces back
    // so the normals keep pointing to the same side of the surface as in the file.
    const aiMatrix3x3 linear(global);
    const bool mirrored = linear.Determinant() < 0;

    const int base = static_cast<int>(out.vertices.size());
    out.vertices.reserve(out.vertices.size() + m.mNumVertices);
    for (unsigned i = 0; i < m.mNumVertices; ++i) {
        const aiVector3D p = global * m.mVertices[i];
        out.vertices.emplace_back(p.x, p.y, p.z);
    }
    std::size_t added = 0;
    for (unsigned f = 0; f < m.mNumFaces; ++f) {
        const aiFace& face = m.mFaces[f];
        // Points and lines (1 or 2 indices) carry no surface; polygons were triangulated.
        if (face.mNumIndices != 3 || face.mIndices == nullptr) {
            continue;
        }
        Face tri{};
        bool valid = true;
        for (int k = 0; k < 3; ++k) {
            const unsigned idx = face.mIndices[k];
            if (idx >= m.mNumVertices) {
                valid = false;
                break;
            }
            tri[k] = base + static_cast<int>(idx);
        }
        if (!valid) {
            // assimp validates indices, but a loader bug must not turn into a crash later.
            continue;
        }
        if (mirrored) {
            std::swap(tri[1], tri[2]);
        }
        out.faces.push_back(tri);
        ++added;
    }
    return added;
}

/// assimp's OFF reader trusts the header counts and allocates (and loops) for them before it
/// notices the file is short: invalid/OutOfMemory.off keeps it busy for a minute. Plain-text
/// OFF needs at least 6 bytes per vertex ("0 0 0\n") and 8 per face ("3 0 1 2\n"), so a
/// header promising more than the file can hold is rejected up front. Returns "" when fine or
/// not an OFF file.
std::string checkOffHeader(const std::filesystem::path& file, std::uintmax_t size) {
    std::ifstream in(file, std::ios::binary);
    std::string head(4096, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
    std::vector<std::string> tokens;
    std::size_t i = 0;
    while (i < head.size() && tokens.size() < 4) {
        const char c = head[i];
        if (c == '#') {
            while (i < head.size() && head[i] != '\n') {
                ++i;
            }
        } else if (std::isspace(static_cast<unsigned char>(c))) {
            ++i;
        } else {
            const std::size_t j = i;
            while (i < head.size() && !std::isspace(static_cast<unsigned char>(head[i])) &&
                   head[i] != '#') {
                ++i;
            }
            tokens.push_back(head.substr(j, i - j));
        }
    }
    if (tokens.size() < 3) {
        return {};
    }
    const std::string& magic = tokens[0];
    // OFF, COFF, NOFF, STOFF, 4OFF, ...; nOFF (a dimension follows) and binary OFF are left to
    // assimp.
    if (magic.size() < 3 || magic.size() > 6 || magic.compare(magic.size() - 3, 3, "OFF") != 0 ||
        magic.find('n') != std::string::npos || tokens[1] == "BINARY") {
        return {};
    }
    auto count = [](const std::string& t, unsigned long long& out) {
        if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 19) {
            return false;
        }
        out = std::stoull(t);
        return true;
    };
    unsigned long long nv = 0, nf = 0;
    if (!count(tokens[1], nv) || !count(tokens[2], nf)) {
        return {};
    }
    if (nv > size / 6 || nf > size / 8) {
        return "the OFF header declares " + std::to_string(nv) + " vertices and " +
               std::to_string(nf) + " faces, more than a " + std::to_string(size) +
               "-byte file can hold";
    }
    return {};
}

/// Structural sanity of a scene straight from the loader; returns what is wrong or "".
std::string checkRawScene(const aiScene& scene) {
    if (scene.mNumMeshes > 0 && scene.mMeshes == nullptr) {
        return "mesh table missing";
    }
    for (unsigned mi = 0; mi < scene.mNumMeshes; ++mi) {
        const aiMesh* m = scene.mMeshes[mi];
        if (m == nullptr) {
            return "mesh " + std::to_string(mi) + " is null";
        }
        if ((m->mNumVertices > 0 && m->mVertices == nullptr) ||
            (m->mNumFaces > 0 && m->mFaces == nullptr)) {
            return "mesh " + std::to_string(mi) + " has missing vertex or face arrays";
        }
        for (unsigned f = 0; f < m->mNumFaces; ++f) {
            const aiFace& face = m->mFaces[f];
            if (face.mNumIndices == 0 || face.mIndices == nullptr) {
                return "mesh " + std::to_string(mi) + " face " + std::to_string(f) +
                       " has no vertex indices";
            }
            for (unsigned k = 0; k < face.mNumIndices; ++k) {
                if (face.mIndices[k] >= m->mNumVertices) {
                    return "mesh " + std::to_string(mi) + " face " + std::to_string(f) +
                           " references vertex " + std::to_string(face.mIndices[k]) +
                           ", but the mesh has " + std::to_string(m->mNumVertices) + " vertices";
                }
            }
        }
    }
    return {};
}

} // namespace

TriMesh detail::readWithAssimp(const std::filesystem::path& file) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(file, ec);
    if (!ec) {
        const std::string bad = checkOffHeader(file, size);
        if (!bad.empty()) {
            fail(file, bad);
        }
    }

    // No DefaultLogger is created, so assimp logs into its NullLogger and prints nothing.
    Assimp::Importer importer;
    // Post-processing: only what turns the file into triangles. Deliberately NOT used:
    // GenNormals/FixInfacingNormals/FindDegenerates/OptimizeMeshes etc., which would invent or
    // alter geometry and hide problems the prepare stage must report.
    // ValidateDataStructure is left out too: it rejects whole files for one empty sub-mesh or a
    // point cloud, with less helpful messages; appendMesh() checks indices itself.
    const unsigned flags =
        aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType;
    const aiScene* scene = nullptr;
    try {
        // Two steps: read raw, check the data ourselves, then post-process. Debian's assimp is
        // built with assertions that abort() the process when a post-processing step meets
        // inconsistent loader output (e.g. invalid/OutOfMemory.off aborts in Triangulate), so
        // such scenes must be rejected before they reach it.
        scene = importer.ReadFile(file.string(), 0);
        if (scene != nullptr) {
            const std::string bad = checkRawScene(*scene);
            if (!bad.empty()) {
                fail(file, "malformed mesh data: " + bad);
            }
            scene = importer.ApplyPostProcessing(flags);
        }
    } catch (const MeshError&) {
        throw;
    } catch (const std::exception& e) {
        // assimp catches its own errors, but allocation failures on corrupt headers can escape.
        fail(file, std::string("assimp failed: ") + e.what());
    } catch (...) {
        fail(file, "assimp failed with an unknown error");
    }
    if (scene == nullptr) {
        std::string err = importer.GetErrorString();
        if (err.empty()) {
            err = "unknown error";
        }
        fail(file, "assimp could not read the file: " + err);
    }
    if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0 || scene->mNumMeshes == 0 ||
        scene->mMeshes == nullptr) {
        fail(file, "the scene contains no meshes (empty scene)");
    }

    TriMesh out;
    std::size_t triangles = 0;
    std::vector<bool> used(scene->mNumMeshes, false);
    if (scene->mRootNode != nullptr) {
        // Walk the node tree iteratively with accumulated transforms. The visit budget guards
        // against malformed files whose node graph is cyclic.
        std::vector<std::pair<const aiNode*, aiMatrix4x4>> stack;
        stack.emplace_back(scene->mRootNode, scene->mRootNode->mTransformation);
        std::size_t visits = 0;
        constexpr std::size_t kMaxVisits = 1u << 20;
        while (!stack.empty()) {
            auto [node, global] = stack.back();
            stack.pop_back();
            if (++visits > kMaxVisits) {
                fail(file, "the node hierarchy is too deep or cyclic");
            }
            for (unsigned i = 0; i < node->mNumMeshes; ++i) {
                const unsigned mi = node->mMeshes[i];
                if (mi >= scene->mNumMeshes || scene->mMeshes[mi] == nullptr) {
                    continue;
                }
                used[mi] = true;
                triangles += appendMesh(*scene->mMeshes[mi], global, out);
            }
            // Push children in reverse so they are visited in file order (deterministic merge).
            for (unsigned c = node->mNumChildren; c-- > 0;) {
                const aiNode* child = node->mChildren[c];
                if (child != nullptr) {
                    stack.emplace_back(child, global * child->mTransformation);
                }
            }
        }
    }
    bool anyUsed = false;
    for (bool u : used) {
        anyUsed = anyUsed || u;
    }
    if (!anyUsed) {
        // No node references a mesh (some exporters omit the hierarchy): take them as they are.
        for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
            if (scene->mMeshes[mi] != nullptr) {
                triangles += appendMesh(*scene->mMeshes[mi], aiMatrix4x4(), out);
            }
        }
    }
    (void)triangles;
    return out;
}

} // namespace gf
