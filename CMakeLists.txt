cmake_minimum_required(VERSION 3.25)
# C is required: Debian's VTK config references MPI::MPI_C (see docs/ARCHITECTURE.md).
project(GraspForge VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GRASPFORGE_BUILD_GUI "Build the Qt6 + VTK desktop inspector" ON)
option(GRASPFORGE_BUILD_TESTS "Build the Qt Test suites" ON)
option(GRASPFORGE_BUILD_BENCH "Build the benchmark executables" ON)
option(GRASPFORGE_STRICT "Treat warnings as errors" OFF)

add_compile_options(-Wall -Wextra)
if(GRASPFORGE_STRICT)
  add_compile_options(-Werror)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(Bullet REQUIRED)
find_package(assimp REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(Qhull REQUIRED)
find_package(PNG REQUIRED)
# Label files in HDF5 (core/dataset/LabelHdf5.cpp only): the C API of Debian's libhdf5-dev.
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Threads REQUIRED)

# Public headers of each library are staged (symbolic links) under build/include/<target>/ so that a
# target sees only what it links (core/CMakeLists.txt, gf_stage_headers). Set here: app/ and ui/
# stage theirs too.
set(GF_STAGED_INCLUDES ${CMAKE_BINARY_DIR}/include)
add_subdirectory(core)

# Qt: the inspector needs the GUI modules; tests are Qt Test executables. The headless build
# (GRASPFORGE_BUILD_GUI=OFF) links no Qt into the app at all.
if(GRASPFORGE_BUILD_GUI)
  find_package(Qt6 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Concurrent)
endif()
if(GRASPFORGE_BUILD_TESTS)
  find_package(Qt6 REQUIRED COMPONENTS Core Test)
endif()
set(CMAKE_AUTOMOC ON)
if(GRASPFORGE_BUILD_GUI)
  add_subdirectory(ui)
endif()
add_subdirectory(app)

if(GRASPFORGE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRASPFORGE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Installation (/usr/bin/graspforge, man page, completion, desktop entry, icons, presets) and the
# Debian package: `cmake --build build --target package` (packaging/Packaging.cmake).
include(packaging/Packaging.cmake)
