# The engine library: plain C++20, no Qt, no VTK. Third-party types stay in .cpp files.
file(GLOB GF_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
file(GLOB GF_CORE_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.h
     ${CMAKE_CURRENT_SOURCE_DIR}/*/*.def)

add_library(graspforge_core STATIC ${GF_CORE_SOURCES} ${GF_CORE_HEADERS})
target_include_directories(graspforge_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(graspforge_core PUBLIC GRASPFORGE_VERSION="${PROJECT_VERSION}")
# CGAL is header-only and slow to compile; only a few .cpp files include it. Its warnings are
# not ours.
target_include_directories(graspforge_core SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
# Bullet in double precision (Debian ships the -float64 builds): our objects are centimetres
# across and contacts must be resolved to well below a millimetre. Only core/physics includes it.
target_compile_definitions(graspforge_core PRIVATE BT_USE_DOUBLE_PRECISION)
set(GF_BULLET_LIBRARIES BulletDynamics-float64 BulletCollision-float64 LinearMath-float64
    HACD-float64)
target_link_libraries(graspforge_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json TBB::tbb Threads::Threads
  PRIVATE CGAL::CGAL assimp::assimp embree OpenEXR::OpenEXR Qhull::qhull_r PNG::PNG
          ${GF_BULLET_LIBRARIES})
set_target_properties(graspforge_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
