// Paths given to the inspector (command line, File > Open, drag and drop) turned into objects.
// Each path is checked on its own: a missing file, an empty folder or a bad list file is
// reported by name and the other paths are still opened.
#pragma once

#include "core/pipeline/ObjectSession.h"

#include <QStringList>

#include <string>
#include <vector>

namespace gf::ui {

struct OpenedPaths {
    std::vector<ObjectSource> objects; ///< as collectInputs names them (sorted, unique names)
    QStringList errors;                ///< one line per path that gave nothing
};

/// Paths that are not datasets (see isDatasetPath); each that gives nothing is named.
OpenedPaths collectOpenable(const std::vector<std::string>& paths);

/// True for an export to review rather than a mesh: a folder holding dataset.json, or a .json
/// file that is a GraspForge dataset manifest.
bool isDatasetPath(const std::string& path);

} // namespace gf::ui
