#include "core/options/Presets.h"

#include "core/common/Error.h"
#include "core/options/Options.h"
#include "internal/JsonText.h"
#include "internal/OptionsInternal.h"

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

namespace gf {

namespace fs = std::filesystem;

namespace {

/// The "$name" of a preset file, or a note when it has none or cannot be parsed.
std::string titleOf(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    jsontext::Node root;
    jsontext::SyntaxError err;
    if (!in || !jsontext::parse(ss.str(), root, err))
        return "(unreadable: " + file.string() + ")";
    for (std::size_t k = 0; k < root.keys.size(); ++k)
        if (root.keys[k].text == "$name" && root.items[k].kind == jsontext::Node::Kind::String)
            return root.items[k].string;
    return "";
}

} // namespace

std::vector<PresetInfo> listPresets(const std::vector<fs::path>& dirs) {
    std::map<std::string, PresetInfo> found;
    for (const fs::path& dir : dirs) {
        std::error_code ec;
        if (dir.empty() || !fs::is_directory(dir, ec))
            continue;
        for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator();
             it.increment(ec)) {
            const fs::path& p = it->path();
            if (p.extension() != ".json" || !it->is_regular_file(ec))
                continue;
            const std::string name = p.stem().string();
            if (!found.count(name))
                found[name] = {name, titleOf(p), p};
        }
    }
    std::vector<PresetInfo> out;
    for (auto& [name, info] : found)
        out.push_back(std::move(info));
    return out;
}

PresetInfo findPreset(const std::string& name, const std::vector<fs::path>& dirs) {
    const auto all = listPresets(dirs);
    for (const auto& p : all)
        if (p.name == name)
            return p;
    std::vector<std::string> names;
    for (const auto& p : all)
        names.push_back(p.name);
    std::string where;
    for (const auto& d : dirs)
        if (!d.empty())
            where += (where.empty() ? "" : ", ") + d.string();
    // A prefix ("franka") names its preset; otherwise the closest name by edit distance.
    std::string near;
    for (const auto& n : names)
        if (near.empty() && !name.empty() && n.rfind(name, 0) == 0)
            near = n;
    if (near.empty())
        near = detail::closest(name, names);
    throw ConfigError("unknown preset " + jsontext::quote(name) +
                      (near.empty() ? "" : "; did you mean \"" + near + "\"?") +
                      (names.empty() ? " (no presets found in " + where + ")"
                                     : " (available: " + detail::joinChoices(names) +
                                           "; searched " + where + ")"));
}

} // namespace gf
