#include "ui/InputPaths.h"

#include "core/common/Error.h"
#include "core/pipeline/BatchExporter.h"

#include <filesystem>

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

} // namespace gf::ui
