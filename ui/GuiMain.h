// Entry point of the desktop inspector, called by app/main.cpp when --headless is not given.
#pragma once

#include "core/options/Config.h"
#include "core/pipeline/ObjectSession.h"

#include <QStringList>

#include <optional>
#include <string>
#include <vector>

namespace gf::ui {

/// What the command line asks of the inspector.
struct GuiArguments {
    std::string config;             ///< --config job.json (empty: the defaults)
    std::vector<std::string> paths; ///< meshes, folders and list files (positional and --input)
    std::optional<long long> seed;  ///< --seed
};

/// The config and objects the inspector starts with, and what went wrong on the way: a config
/// that cannot be loaded (the defaults are used), each path that gives nothing (the others are
/// opened). No paths: the demo objects.
struct GuiStartup {
    Config cfg;
    std::vector<ObjectSource> objects;
    QStringList datasets; ///< exports to open for review (`graspforge out/`)
    QStringList errors;
};
GuiStartup prepareStartup(const GuiArguments& args);

/// The OpenGL format VTK needs (3.2 core, RGBA8, depth, no multisampling); must be set before
/// the QApplication exists.
void setDefaultSurfaceFormat();
/// Create the QApplication and the main window for `args` and run; errors of the command line
/// go to stderr and to a message box.
int runGui(int argc, char** argv, const GuiArguments& args);

} // namespace gf::ui
