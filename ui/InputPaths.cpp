#include "ui/InputPaths.h"

#include "core/common/Error.h"
#include "core/pipeline/BatchExporter.h"

#include <filesystem>
#include <fstream>

namespace gf::ui {

OpenedPaths collectOpenable(const std::vector<std::string>& paths) {
    namespace fs = std::filesystem;
    OpenedPaths out;
    std::vector<std::string> usable;
    for (const std::string& p : paths) {
        std::error_code ec;
        if (!fs::exists(p, ec)) {
            out.errors << QStringLiteral("cannot open \"%1\": no such file or folder")
                              .arg(QString::fromStdString(p));
            continue;
        }
        try {
            // collectInputs names its origin "--input"; a path given here is checked alone
            // first so that its own problem (a bad line of a list file) is named, and the
            // others still open.
            if (collectInputs({p}).empty()) {
                QString exts;
                for (const auto& e : meshExtensions())
                    exts += QString::fromStdString(" " + e);
                out.errors << QStringLiteral("no mesh files found in \"%1\" (looked for%2)")
                                  .arg(QString::fromStdString(p), exts);
                continue;
            }
            usable.push_back(p);
        } catch (const Error& e) {
            out.errors << QString::fromStdString(e.what());
        }
    }
    if (!usable.empty()) {
        try {
            out.objects = collectInputs(usable);
        } catch (const Error& e) { // changed on disk in between
            out.errors << QString::fromStdString(e.what());
        }
    }
    return out;
}

bool isDatasetPath(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path manifest = path;
    if (fs::is_directory(manifest, ec))
        manifest /= "dataset.json";
    if (manifest.extension() != ".json" || !fs::is_regular_file(manifest, ec))
        return false;
    // The manifest names its format in its first line or so; a config or a glTF does not.
    std::ifstream in(manifest, std::ios::binary);
    std::string head(512, '\0');
    in.read(head.data(), std::streamsize(head.size()));
    head.resize(std::size_t(in.gcount()));
    return head.find("\"graspforge-dataset\"") != std::string::npos;
}

} // namespace gf::ui
