// The batch exporter (docs/DESIGN.md 3.6, 4.1), shared by --headless and the GUI's export dialog.
// Objects run in parallel (TBB, `jobs` threads); each object's output depends only on the config
// and the object, and dataset.json is assembled in input order, so any thread count gives the
// same bytes. Each finished object leaves an atomic record in OUT/.graspforge/objects/, which
// --resume reuses; dataset.json is written atomically at the end (and on cancellation, marked
// "complete": false), so an interrupted run never leaves a truncated file.
#pragma once

#include "core/options/Config.h"
#include "core/pipeline/ObjectSession.h"

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace gf {

/// Expand --input arguments: files (any extension), folders (recursively, by mesh extension),
/// and list files (*.txt / *.lst: one path per line, '#' comments, relative to the list's
/// folder). Sorted by path, names made unique. Throws ConfigError for a missing path.
std::vector<ObjectSource> collectInputs(const std::vector<std::string>& args);
/// Mesh extensions picked up in folders (lower case, with the dot).
const std::vector<std::string>& meshExtensions();

struct ExportEvent {
    enum Kind { Started, Finished, Failed, Skipped } kind;
    int index = 0; ///< object index
    int total = 0; ///< number of objects
    std::string name;
    std::string message; ///< error (Failed) or a one-line summary (Finished)
    std::vector<std::string> warnings;
    int done = 0; ///< objects finished so far (any outcome)
};

struct ExportOptions {
    std::filesystem::path output;
    int jobs = 0; ///< 0 = all cores
    bool resume = false;
    /// Called from worker threads (serialize in the callback if needed).
    std::function<void(const ExportEvent&)> onEvent;
    /// Fraction of the whole export in [0, 1]; worker threads.
    std::function<void(double)> onProgress;
    const std::atomic<bool>* cancel = nullptr;
};

struct StageSeconds {
    double load = 0, prepare = 0, sample = 0, select = 0, collision = 0, evaluate = 0, render = 0,
           label = 0, write = 0;
    StageSeconds& operator+=(const StageSeconds& o);
    double total() const {
        return load + prepare + sample + select + collision + evaluate + render + label + write;
    }
};

struct ExportSummary {
    int objects = 0, done = 0, failed = 0, resumed = 0;
    long long candidates = 0, images = 0, grasps = 0;
    std::vector<std::pair<std::string, std::string>> failures; ///< name, error
    StageSeconds seconds;                                      ///< summed over objects
    double wallSeconds = 0;
    bool cancelled = false;
    std::filesystem::path dataset; ///< path of dataset.json
};

/// Check that `dir` can be created and written; throws IoError naming it otherwise.
void checkOutputWritable(const std::filesystem::path& dir);

/// Run the export. Throws IoError when the output folder is unusable; per-object errors are
/// reported in the summary and in dataset.json's "failures", never thrown.
ExportSummary runExport(const Config& cfg, const std::vector<ObjectSource>& objects,
                        const ExportOptions& opts);

} // namespace gf
