// Presets: config files (resources/presets/*.json) with a title in "$name", found by name in a
// list of folders. `graspforge --preset NAME` applies one over the config; the GUI offers the
// same files in its preset menu.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace gf {

struct PresetInfo {
    std::string name;  ///< file stem, what --preset takes ("franka_panda")
    std::string title; ///< its "$name" ("Franka Panda (0.08 m opening, 0.04 m fingers)")
    std::filesystem::path file;
};

/// The presets (*.json) in `dirs`, sorted by name. A name found in an earlier folder hides the
/// same name in later ones; folders that do not exist are skipped. A file that cannot be read
/// is listed with a title saying so (loading it reports the problem).
std::vector<PresetInfo> listPresets(const std::vector<std::filesystem::path>& dirs);

/// The preset called `name` in `dirs`; throws ConfigError naming the closest preset and the
/// folders searched when there is none.
PresetInfo findPreset(const std::string& name, const std::vector<std::filesystem::path>& dirs);

} // namespace gf
