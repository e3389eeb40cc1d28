// Cheap checks of a mesh file's own size claims before a parser trusts them. A header that
// declares billions of vertices in a 300-byte file makes a parser allocate gigabytes and the
// process die (assimp's OFF/invalid/OutOfMemory.off does exactly this); we refuse such files
// with a clear error instead.
#pragma once

#include <filesystem>

namespace gf {

/// Throws MeshError naming the file when a declared element count (OFF, PLY, binary STL)
/// cannot fit in the file's size.
void preflightMeshFile(const std::filesystem::path& file);

} // namespace gf
