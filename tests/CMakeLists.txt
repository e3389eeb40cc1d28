# Every tests/<label>/<stage>/test_*.cpp (or tests/<label>/test_*.cpp) is one Qt Test executable,
# registered with CTest and labelled by its top folder (core, render, gui, cli, cluster).
find_package(Qt6 REQUIRED COMPONENTS Test)

# Test data kept in the repository: the GUI tests' baseline images (data/baselines).
set(GF_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
if(NOT IS_DIRECTORY ${GF_TEST_DATA_DIR}/baselines)
  message(FATAL_ERROR "GF_TEST_DATA_DIR: ${GF_TEST_DATA_DIR}/baselines is missing")
endif()
file(GLOB_RECURSE GF_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)

add_library(gf_test_support INTERFACE)
# Tests may reach any header, internal ones included (they test modules from inside).
target_include_directories(gf_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
# support/DatasetReader.h reads HDF5 label files on its own (independently of core/dataset).
target_link_libraries(gf_test_support INTERFACE HDF5::HDF5)
target_compile_definitions(gf_test_support INTERFACE
  GF_TEST_DATA_DIR="${GF_TEST_DATA_DIR}"
  GF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GF_ASSIMP_MODELS="/usr/share/assimp/models"
  GF_PYTHON="/usr/bin/python3")

foreach(src IN LISTS GF_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${src})
  string(REGEX MATCH "^[^/]+" label ${rel})
  if(label STREQUAL "gui" AND NOT GRASPFORGE_BUILD_GUI)
    continue() # the headless preset builds no GUI
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE graspforge_core gf_test_support Qt6::Test)
  if(label STREQUAL "gui")
    target_link_libraries(${name} PRIVATE graspforge_ui)
    # GUI tests compare the GUI export with the headless binary.
    add_dependencies(${name} graspforge)
    target_compile_definitions(${name} PRIVATE GF_APP_PATH="$<TARGET_FILE:graspforge>")
  endif()
  if(name STREQUAL "test_report")
    # reads the report's PNGs back (QImage) for their pixel statistics
    find_package(Qt6 REQUIRED COMPONENTS Gui)
    target_link_libraries(${name} PRIVATE Qt6::Gui)
  endif()
  if(name STREQUAL "test_layers")
    target_compile_definitions(${name} PRIVATE GF_LAYER_MANIFEST="${CMAKE_BINARY_DIR}/layers.txt"
      GF_CXX_COMPILER="${CMAKE_CXX_COMPILER}")
  endif()
  if(label STREQUAL "cli" OR label STREQUAL "cluster")
    add_dependencies(${name} graspforge)
    target_compile_definitions(${name} PRIVATE GF_APP_PATH="$<TARGET_FILE:graspforge>")
  endif()
  if(label STREQUAL "packaging")
    # The man page, completion and .deb tests read the generated files and run cpack on this
    # build tree.
    target_link_libraries(${name} PRIVATE graspforge_cli)
    add_dependencies(${name} graspforge graspforge_docs graspforge_changelog)
    target_compile_definitions(${name} PRIVATE GF_APP_PATH="$<TARGET_FILE:graspforge>"
      GF_BUILD_DIR="${PROJECT_BINARY_DIR}" GF_DOCS_DIR="${PROJECT_BINARY_DIR}/app"
      GF_PACKAGE_HAS_GUI=$<BOOL:${GRASPFORGE_BUILD_GUI}>)
  endif()
  add_test(NAME ${name} COMMAND ${name})
  # QOpenGLWidget needs a real platform: GUI tests run on xcb (packaging/test.sh wraps ctest in
  # xvfb-run); everything else runs offscreen.
  if(label STREQUAL "gui")
    set(gf_platform xcb)
  else()
    set(gf_platform offscreen)
  endif()
  # Collision models are cached in the build tree, not in the user's ~/.cache.
  set_tests_properties(${name} PROPERTIES LABELS ${label} TIMEOUT 900
    ENVIRONMENT "QT_QPA_PLATFORM=${gf_platform};GRASPFORGE_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")
endforeach()

# The Python package (python/graspforge) is tested with pytest against real exports that its
# fixtures make with the built binary, with Debian's python3 (numpy, Pillow, h5py, pytest from
# packaging/setup.sh).
find_program(GF_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT GF_SYSTEM_PYTHON)
  message(FATAL_ERROR "test_python needs /usr/bin/python3 (packaging/setup.sh installs it)")
endif()
add_test(NAME test_python
  COMMAND ${GF_SYSTEM_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(test_python PROPERTIES LABELS python TIMEOUT 900
  ENVIRONMENT "GRASPFORGE_APP=$<TARGET_FILE:graspforge>;PYTHONDONTWRITEBYTECODE=1;QT_QPA_PLATFORM=offscreen;GRASPFORGE_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/cache")
