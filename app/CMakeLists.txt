# The command line (parser, headless export, man page and completion generators) is a library so
# that tests can check the documentation against the parser; main.cpp only dispatches. Users
# include "app/X.h" (staged, like core's public headers).
file(GLOB GF_APP_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
gf_stage_headers(${GF_STAGED_INCLUDES}/app app ${GF_APP_HEADERS})
add_library(graspforge_cli STATIC HeadlessCli.cpp ShardCommands.cpp PruneCli.cpp Docs.cpp Report.cpp)
target_include_directories(graspforge_cli PUBLIC ${GF_STAGED_INCLUDES}/app)
# `graspforge report` draws with QPainter on QImage (Qt GUI, offscreen platform: no display).
find_package(Qt6 REQUIRED COMPONENTS Gui)
target_link_libraries(graspforge_cli PUBLIC graspforge_core PRIVATE Qt6::Gui)
# Last folder searched for --preset (after $GRASPFORGE_PRESET_DIR and the installed
# <prefix>/share/graspforge/presets): the source tree, so a build runs without installing.
target_compile_definitions(graspforge_cli PRIVATE
  GRASPFORGE_SOURCE_PRESET_DIR="${PROJECT_SOURCE_DIR}/resources/presets")

add_executable(graspforge main.cpp)
target_link_libraries(graspforge PRIVATE graspforge_cli)
if(GRASPFORGE_BUILD_GUI)
  target_link_libraries(graspforge PRIVATE graspforge_ui)
  target_compile_definitions(graspforge PRIVATE GRASPFORGE_HAVE_GUI=1)
  target_compile_definitions(graspforge PRIVATE GRASPFORGE_HAVE_GUI_APP=1)
endif()
# Resolve every symbol at start (BIND_NOW; with the toolchain's default RELRO the relocations
# are then read-only), as Debian builds its binaries.
target_link_options(graspforge PRIVATE LINKER:-z,now)

# The man page and the bash completion are printed by the binary just built, from the same
# tables as --help and the README's config table (app/Docs.cpp). gzip -n: no timestamp in the
# header, so the package is reproducible.
find_program(GF_GZIP gzip REQUIRED)
set(GF_MAN_PAGE ${CMAKE_CURRENT_BINARY_DIR}/graspforge.1)
set(GF_BASH_COMPLETION ${CMAKE_CURRENT_BINARY_DIR}/graspforge.bash-completion)
add_custom_command(
  OUTPUT ${GF_MAN_PAGE} ${GF_MAN_PAGE}.gz ${GF_BASH_COMPLETION}
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:graspforge> -DMAN=${GF_MAN_PAGE}
          -DCOMPLETION=${GF_BASH_COMPLETION} -DGZIP=${GF_GZIP}
          -P ${PROJECT_SOURCE_DIR}/packaging/GenerateDocs.cmake
  DEPENDS graspforge ${PROJECT_SOURCE_DIR}/packaging/GenerateDocs.cmake
  COMMENT "Generating graspforge.1 and the bash completion"
  VERBATIM)
add_custom_target(graspforge_docs ALL DEPENDS ${GF_MAN_PAGE}.gz ${GF_BASH_COMPLETION})

include(GNUInstallDirs)
install(TARGETS graspforge RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${GF_MAN_PAGE}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${GF_BASH_COMPLETION} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
        RENAME graspforge)
