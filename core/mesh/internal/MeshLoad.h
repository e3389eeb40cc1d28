// The loading path of the mesh stage (docs/ARCHITECTURE.md, "Loading"): native parsers for the
// common formats run in the calling process, everything else is read by assimp inside a separate
// loader process with time, memory and stack limits. Include only from core/mesh as
// "internal/MeshLoad.h" (tests may include it too).
#pragma once

#include "core/common/Task.h"
#include "core/mesh/Mesh.h"

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gf::detail {

/// The whole file, NUL-terminated (parsers may rely on the terminator as a sentinel).
struct FileBytes {
    std::string bytes; ///< size() is the file size; bytes.c_str()[size()] == '\0'
};

/// Reads `file` into memory; throws MeshError naming the file when it cannot be read.
FileBytes readMeshFile(const std::filesystem::path& file);

/// Which native parser, if any, reads this file (by content, not only by extension):
/// "obj", "stl", "ply", "off" or "" (assimp's).
std::string nativeFormat(const std::filesystem::path& file, std::string_view head);

/// Parses OBJ, STL, PLY and OFF files into exactly the triangle soup assimp 5.2 produces with
/// Triangulate | JoinIdenticalVertices | SortByPType (same vertex order, same faces, same
/// floats). Returns std::nullopt, with the reason in `declined`, for anything it does not
/// reproduce exactly (n-gons, lines, several objects or materials, vertex colours, malformed
/// data...): those files go to assimp. Safe on any input: no recursion, every allocation
/// bounded by the file size, every index checked; polls `task` for cancellation.
std::optional<TriMesh> parseNative(const std::filesystem::path& file, const FileBytes& data,
                                   const TaskContext& task, std::string* declined);

/// Where the chunks of the parallel ASCII STL parse start in the body [from, end) (the text
/// after the "solid" line): `from`, then the line start of every first "facet" line about a
/// chunk size after the previous cut; only `from` for bodies shorter than two chunks.
std::vector<const char*> stlChunkStarts(const char* from, const char* end);

/// The chunk size of the parallel ASCII STL parse: bodies of at least two chunks are split
/// into chunks of about this many bytes at facet boundaries (0 restores the default, 16 MiB).
/// Returns the previous size. For tests, which take the chunked path on small files with it;
/// the result does not depend on it.
std::size_t setAsciiStlChunkBytes(std::size_t bytes);

/// assimp in this process (the loader process and tests only): the merged scene, no checks of
/// the result beyond the scene structure.
TriMesh readWithAssimp(const std::filesystem::path& file);

/// Checks every loader's result: at least one proper triangle, finite coordinates. Throws
/// MeshError naming the file.
void checkLoadedMesh(const std::filesystem::path& file, const TriMesh& mesh);

/// assimp in the loader process: spawns the helper executable, waits with the time limit while
/// polling `task`, decodes the mesh it sends back. Throws MeshError for every failure of the
/// child (crash, limit, timeout, bad output) and Cancelled when `task` is cancelled.
TriMesh loadInChild(const std::filesystem::path& file, const LoadOptions& opts,
                    const TaskContext& task, bool nativeInChild = false);

/// The loader executable: $GRASPFORGE_MESH_LOADER, else
/// <dir of this executable>/../libexec/graspforge/graspforge-mesh-loader.
std::filesystem::path meshLoaderExecutable();

/// The compact transfer format between the loader process and its parent: a magic, a kind, then
/// either the mesh (vertex count, face count, doubles, int32 indices) or an error message.
std::string encodeMeshMessage(const TriMesh& mesh);
std::string encodeErrorMessage(char kind, const std::string& text);

} // namespace gf::detail
