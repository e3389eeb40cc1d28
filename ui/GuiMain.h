// Entry point of the desktop inspector, called by app/main.cpp when --headless is not given.
#pragma once

#include <string>
#include <vector>

namespace gf::ui {

/// The OpenGL format VTK needs (3.2 core, RGBA8, depth, no multisampling); must be set before
/// the QApplication exists.
void setDefaultSurfaceFormat();
/// Create the QApplication and the main window with `files` (or the demo objects) and run.
int runGui(int argc, char** argv, const std::vector<std::string>& files);

} // namespace gf::ui
