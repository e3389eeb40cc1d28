# Installation of the data files and the Debian package (CPack DEB).
#   cmake --build build --target package   ->  build/graspforge_<version>_amd64.deb
# The binary, its man page and bash completion are installed by app/CMakeLists.txt; this file
# installs the desktop entry, icons, presets and the package's documentation, and configures
# CPack. Runtime dependencies come from dpkg-shlibdeps on the installed binary, so they are the
# Debian library packages it really links.
include(GNUInstallDirs)

set(GF_RESOURCES ${PROJECT_SOURCE_DIR}/resources)
set(GF_ICON_SIZES 16 22 24 32 48 64 128 256 512)

# The desktop entry starts the inspector: only a build with the GUI has one.
if(GRASPFORGE_BUILD_GUI)
  install(FILES ${GF_RESOURCES}/graspforge.desktop
          DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
  install(FILES ${GF_RESOURCES}/icons/graspforge.svg
          DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
  foreach(size IN LISTS GF_ICON_SIZES)
    install(FILES ${GF_RESOURCES}/icons/graspforge-${size}.png
            DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/${size}x${size}/apps
            RENAME graspforge.png)
  endforeach()
endif()
# graspforge looks for presets in <prefix>/share/graspforge/presets (relative to its own path).
install(DIRECTORY ${GF_RESOURCES}/presets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/graspforge/presets
        FILES_MATCHING PATTERN "*.json")

# /usr/share/doc/graspforge: the machine-readable copyright file and the changelog, compressed
# as Debian policy asks (gzip -9n: no name, no timestamp).
set(GF_DOC_DIR ${CMAKE_INSTALL_DATADIR}/doc/graspforge)
find_program(GF_GZIP gzip REQUIRED)
set(GF_CHANGELOG_GZ ${PROJECT_BINARY_DIR}/packaging/changelog.gz)
add_custom_command(
  OUTPUT ${GF_CHANGELOG_GZ}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/packaging
  COMMAND sh -c "${GF_GZIP} -9nc '${PROJECT_SOURCE_DIR}/packaging/changelog' > '${GF_CHANGELOG_GZ}'"
  DEPENDS ${PROJECT_SOURCE_DIR}/packaging/changelog
  COMMENT "Compressing the Debian changelog"
  VERBATIM)
add_custom_target(graspforge_changelog ALL DEPENDS ${GF_CHANGELOG_GZ})
install(FILES ${PROJECT_SOURCE_DIR}/packaging/copyright ${GF_CHANGELOG_GZ} DESTINATION ${GF_DOC_DIR})

# The changelog's latest entry names the package version.
file(STRINGS ${PROJECT_SOURCE_DIR}/packaging/changelog GF_CHANGELOG_TOP LIMIT_COUNT 1)
if(NOT GF_CHANGELOG_TOP MATCHES "^graspforge \\(${PROJECT_VERSION}\\) ")
  message(WARNING "packaging/changelog starts with \"${GF_CHANGELOG_TOP}\"; add an entry for "
                  "${PROJECT_VERSION} before building the package")
endif()

set(GRASPFORGE_PACKAGE_MAINTAINER
    "GraspForge maintainers <maintainers@users.noreply.graspforge.example>"
    CACHE STRING "Maintainer field of the Debian package")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME graspforge)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR GraspForge)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "depth-image datasets labeled with grasp candidates, from 3D meshes")
# Debian wants the extended description in lines of at most 80 columns (one leading space).
set(CPACK_PACKAGE_DESCRIPTION
    "GraspForge turns 3D object meshes into synthetic depth-image datasets
labeled with grasp candidates and quality metrics. Per object it samples
the surface, selects candidates for a parallel-jaw, vacuum or three-finger
gripper, computes analytic metrics (force closure, Ferrari-Canny epsilon,
seal quality, ...) and optional Bullet physics trials, renders depth images
from randomized cameras by Embree ray casting, and labels each image with
the grasps visible in it.
.
The same program is a headless batch exporter (graspforge --headless, no
display needed; byte-identical output for any number of jobs) and a Qt and
VTK desktop inspector.")
set(CPACK_PACKAGE_CONTACT "${GRASPFORGE_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${GRASPFORGE_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT) # graspforge_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_COMPRESSION_TYPE xz)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
# The package holds what the install() rules name, installed from this build tree: the
# package target builds `all`, then cpack installs into a staging folder and packs it.
include(CPack)
