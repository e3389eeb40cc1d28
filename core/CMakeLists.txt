# The engine: plain C++20, no Qt, no VTK. One static library per module (core/<module>/), each
# linking only the modules below it (docs/ARCHITECTURE.md, "Layers"). A module sees the public
# headers (core/<module>/*.h) of the modules it links and nothing else: its include path holds
# a staged copy of exactly those headers (symbolic links under build/include/<module>/), so an
# include that climbs a layer, or reaches into another module's internal/ folder, does not
# compile. tests/core/layers checks that for every pair of modules.


# gf_stage_headers(<stage dir> <prefix> <headers...>): symbolic links <stage dir>/<prefix>/<name>
# to each header, and nothing else there (links of removed headers are dropped).
function(gf_stage_headers stage prefix)
  if(NOT stage MATCHES "^${CMAKE_BINARY_DIR}/")
    message(FATAL_ERROR "gf_stage_headers: ${stage} is not inside the build tree")
  endif()
  set(dir ${stage}/${prefix})
  file(MAKE_DIRECTORY ${dir})
  file(GLOB old ${dir}/*)
  set(names "")
  foreach(h IN LISTS ARGN)
    get_filename_component(n ${h} NAME)
    list(APPEND names ${dir}/${n})
    file(CREATE_LINK ${h} ${dir}/${n} SYMBOLIC)
  endforeach()
  foreach(o IN LISTS old)
    if(NOT o IN_LIST names)
      file(REMOVE ${o})
    endif()
  endforeach()
endfunction()

# gf_add_module(<name> [DEPS <modules>] [PUBLIC_LIBS <targets>] [PRIVATE_LIBS <targets>])
# Builds core/<name>/*.cpp into gf_<name>. Public headers are core/<name>/*.h (and *.def);
# headers in core/<name>/internal/ are seen by that module's own sources only (as
# "internal/X.h"). DEPS must already be defined: a module can only link what lies below it.
function(gf_add_module name)
  cmake_parse_arguments(M "" "" "DEPS;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  set(dir ${CMAKE_CURRENT_SOURCE_DIR}/${name})
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*.cpp)
  file(GLOB public CONFIGURE_DEPENDS ${dir}/*.h ${dir}/*.def)
  file(GLOB internal CONFIGURE_DEPENDS ${dir}/internal/*.h)
  set(stage ${GF_STAGED_INCLUDES}/${name})
  gf_stage_headers(${stage} core/${name} ${public})
  add_library(gf_${name} STATIC ${sources} ${public} ${internal})
  target_include_directories(gf_${name} PUBLIC $<BUILD_INTERFACE:${stage}>)
  set(closure "")
  foreach(d IN LISTS M_DEPS)
    if(NOT TARGET gf_${d})
      message(FATAL_ERROR "core/${name} depends on core/${d}, which is not defined below it")
    endif()
    target_link_libraries(gf_${name} PUBLIC gf_${d})
    get_property(dc GLOBAL PROPERTY GF_MODULE_CLOSURE_${d})
    list(APPEND closure ${d} ${dc})
  endforeach()
  list(REMOVE_DUPLICATES closure)
  list(SORT closure)
  set_property(GLOBAL PROPERTY GF_MODULE_CLOSURE_${name} "${closure}")
  set_property(GLOBAL PROPERTY GF_MODULE_HEADERS_${name} "${public}")
  set_property(GLOBAL PROPERTY GF_MODULE_INTERNAL_${name} "${internal}")
  set_property(GLOBAL APPEND PROPERTY GF_MODULES ${name})
  target_link_libraries(gf_${name} PUBLIC ${M_PUBLIC_LIBS} PRIVATE ${M_PRIVATE_LIBS})
  set_target_properties(gf_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# A description of the layers for tests/core/layers: per module its dependency closure, one
# public header, one internal header (if any) and its include flags.
function(gf_write_layer_manifest file)
  get_property(mods GLOBAL PROPERTY GF_MODULES)
  set(text "")
  foreach(m IN LISTS mods)
    get_property(closure GLOBAL PROPERTY GF_MODULE_CLOSURE_${m})
    get_property(headers GLOBAL PROPERTY GF_MODULE_HEADERS_${m})
    get_property(internal GLOBAL PROPERTY GF_MODULE_INTERNAL_${m})
    list(GET headers 0 h)
    get_filename_component(h ${h} NAME)
    set(ih "-")
    if(internal)
      list(GET internal 0 ih)
      get_filename_component(ih ${ih} NAME)
    endif()
    string(REPLACE ";" "," closure_csv "${closure}")
    if(closure_csv STREQUAL "")
      set(closure_csv "-")
    endif()
    string(APPEND text "module ${m} ${closure_csv} ${h} ${ih} "
      "$<JOIN:$<TARGET_PROPERTY:gf_${m},INCLUDE_DIRECTORIES>,|>\n")
  endforeach()
  file(GENERATE OUTPUT ${file} CONTENT "${text}")
endfunction()

set(GF_BULLET_LIBRARIES BulletDynamics-float64 BulletCollision-float64 LinearMath-float64
    HACD-float64)

gf_add_module(common
  PUBLIC_LIBS Eigen3::Eigen Threads::Threads)
gf_add_module(options DEPS common
  PUBLIC_LIBS nlohmann_json::nlohmann_json)
gf_add_module(grasp DEPS common
  PRIVATE_LIBS Qhull::qhull_r)
gf_add_module(mesh DEPS common
  PRIVATE_LIBS CGAL::CGAL assimp::assimp TBB::tbb)
gf_add_module(geometry DEPS common mesh
  PRIVATE_LIBS embree)
gf_add_module(sampling DEPS common options mesh geometry
  PRIVATE_LIBS TBB::tbb)
gf_add_module(grippers DEPS common options mesh geometry grasp sampling
  PRIVATE_LIBS TBB::tbb)
gf_add_module(physics DEPS common options mesh grasp grippers
  PRIVATE_LIBS ${GF_BULLET_LIBRARIES} TBB::tbb)
gf_add_module(metrics DEPS common options mesh geometry grasp grippers physics
  PRIVATE_LIBS TBB::tbb)
gf_add_module(render DEPS common options mesh geometry grasp
  PRIVATE_LIBS TBB::tbb)
# The renderer's per-pixel ray set-up takes square roots of values >= 1: without errno (never
# read after them) the compiler vectorises that loop; without contraction into fused
# multiply-adds its AVX-512/AVX2 clones give the same floats as the baseline build.
set_source_files_properties(render/DepthRenderer.cpp PROPERTIES COMPILE_OPTIONS
  "-fno-math-errno;-ffp-contract=off")
gf_add_module(dataset DEPS common options mesh grasp sampling grippers metrics render
  PRIVATE_LIBS OpenEXR::OpenEXR PNG::PNG HDF5::HDF5 TBB::tbb)
gf_add_module(pipeline DEPS common options mesh geometry grasp sampling grippers physics metrics
  render dataset
  PRIVATE_LIBS TBB::tbb)

# The isolated mesh loader (core/mesh/loader): an executable of its own, built before anything
# that links the engine, since loadMesh() starts it at run time.
add_subdirectory(mesh/loader)
add_dependencies(gf_pipeline graspforge-mesh-loader)

# Bullet in double precision (Debian ships the -float64 builds): our objects are centimetres
# across and contacts must be resolved to well below a millimetre. Only core/physics includes it;
# its warnings are not ours.
target_include_directories(gf_physics SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_compile_definitions(gf_physics PRIVATE BT_USE_DOUBLE_PRECISION)
target_compile_definitions(gf_common PUBLIC GRASPFORGE_VERSION="${PROJECT_VERSION}")

# The whole engine, for app/, ui/, tests and benchmarks.
add_library(graspforge_core INTERFACE)
target_link_libraries(graspforge_core INTERFACE gf_pipeline)
gf_write_layer_manifest(${CMAKE_BINARY_DIR}/layers.txt)
