# The isolated mesh loader: loadMesh() runs assimp in this small executable (it links only the
# mesh module), found at <bindir>/../libexec/graspforge/ (core/mesh/MeshChild.cpp). The build
# tree mirrors the installed layout, so build/app, build/tests and build/bench find it too.
include(GNUInstallDirs)
add_executable(graspforge-mesh-loader main.cpp)
target_link_libraries(graspforge-mesh-loader PRIVATE gf_mesh)
set_target_properties(graspforge-mesh-loader PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/libexec/graspforge)
target_link_options(graspforge-mesh-loader PRIVATE LINKER:-z,now)
install(TARGETS graspforge-mesh-loader
  RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/graspforge)
