# Qt6 widgets and VTK views (the desktop inspector). Filled by the inspector issue.
file(GLOB GF_UI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
if(GF_UI_SOURCES)
  add_library(graspforge_ui STATIC ${GF_UI_SOURCES})
  target_link_libraries(graspforge_ui PUBLIC graspforge_core Qt6::Widgets Qt6::OpenGLWidgets Qt6::Concurrent)
else()
  add_library(graspforge_ui INTERFACE)
endif()
