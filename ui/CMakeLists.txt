# The desktop inspector: Qt6 widgets with VTK 9.1 embedded in a native OpenGL window (QOpenGLWindow)
# through vtkGenericOpenGLRenderWindow. Debian's VTK Qt modules (GUISupportQt, RenderingQt) are built
# against Qt5 and must never be requested here (docs: docs/STACK.md, "VTK 9.1 + Qt6").
file(GLOB GF_UI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*.h)

# Debian's VTK-targets.cmake references MPI::MPI_C.
find_package(MPI COMPONENTS C)
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonTransforms CommonColor
  FiltersCore FiltersSources FiltersGeneral
  RenderingCore RenderingOpenGL2 RenderingAnnotation RenderingFreeType
  InteractionStyle InteractionWidgets)

qt_add_resources(GF_UI_RESOURCES ${CMAKE_CURRENT_SOURCE_DIR}/resources.qrc)

add_library(graspforge_ui STATIC ${GF_UI_SOURCES} ${GF_UI_RESOURCES})
target_link_libraries(graspforge_ui PUBLIC graspforge_core Qt6::Widgets Qt6::OpenGL
  Qt6::OpenGLWidgets Qt6::Concurrent TBB::tbb ${VTK_LIBRARIES})
# Users of the inspector library include "ui/X.h"; core stays behind its staged headers.
file(GLOB GF_UI_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
gf_stage_headers(${GF_STAGED_INCLUDES}/ui ui ${GF_UI_HEADERS})
target_include_directories(graspforge_ui PUBLIC ${GF_STAGED_INCLUDES}/ui)
# Register the OpenGL2 / FreeType factory overrides (without this vtkRenderer is abstract).
vtk_module_autoinit(TARGETS graspforge_ui MODULES ${VTK_LIBRARIES})
