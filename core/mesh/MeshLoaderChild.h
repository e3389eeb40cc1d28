// Entry point of graspforge-mesh-loader, the helper executable that reads one mesh file with
// assimp under time, memory and stack limits on behalf of loadMesh() (core/mesh/MeshChild.cpp).
#pragma once

namespace gf {

/// main() of the loader executable: `--parent PID --memory BYTES --stack BYTES [--native] --
/// FILE`; writes one message to file descriptor 3 and exits.
int meshLoaderChildMain(int argc, char** argv);

} // namespace gf
