// graspforge-mesh-loader: the isolated mesh reader started by loadMesh() (see
// core/mesh/MeshChild.cpp). Not meant to be run by hand.
#include "core/mesh/MeshLoaderChild.h"

int main(int argc, char** argv) {
    return gf::meshLoaderChildMain(argc, argv);
}
