// The batch exporter (docs/DESIGN.md 3.6, 4.1; the on-disk contract is docs/DATASET.md), shared by
// --headless and the GUI's export dialog. Objects run in parallel (TBB, `jobs` threads); each
// object's output depends only on the config and the object, and the manifest lists objects by
// id, so any thread count and any input order give the same bytes.
//
// Per object: its views are rendered one at a time and streamed into its label file; images go
// to temporary names, then are renamed, then the label file (the object's commit record, listing
// every file with size and SHA-256) is renamed last. The object is then dropped from memory; the
// manifest is built from small per-object summaries. A run holds OUT/.graspforge/lock, starts by
// writing an empty manifest (complete: false), refreshes it as objects finish, and writes the
// final one (complete: true only when every object is accounted for and every file it references
// was written or verified). --resume reuses an object only when its label file has the same
// resume key (version, config, id, content hash: never the input index) and every file it lists
// matches.
#pragma once

#include "core/dataset/LabelFile.h"
#include "core/dataset/Manifest.h"
#include "core/options/Config.h"
#include "core/pipeline/ObjectSession.h"

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace gf {

/// Expand --input arguments: files (any extension), folders (recursively, by mesh extension),
/// and list files (*.txt / *.lst: one path per line, '#' comments, relative to the list's
/// folder). Each object gets its dataset id (docs/DATASET.md, "Object ids": the path relative to
/// the folder argument it was found under, extension stripped and escaped; a file given directly
/// uses its stem; ids that would still collide keep their extension, then their root folder's
/// name). Sorted by id; the same ids for any argument order. Throws ConfigError for a missing
/// path or one that is not a file or folder (FIFO, device, dangling symlink, symlink loop: said
/// as such).
std::vector<ObjectSource> collectInputs(const std::vector<std::string>& args);
/// Mesh extensions picked up in folders (lower case, with the dot).
const std::vector<std::string>& meshExtensions();
/// What a path is when it is not a regular file or folder ("a FIFO (named pipe)", "a dangling
/// symbolic link to X", ...); empty for a regular file or a folder.
std::string describeNonRegular(const std::filesystem::path& p);

struct ExportEvent {
    enum Kind { Started, Finished, Failed, Skipped, Progress } kind = Started;
    int index = 0;                          ///< object index (in id order)
    int total = 0;                          ///< number of objects
    std::string name = {};                  ///< the object's id
    std::string message = {};               ///< error (Failed) or a one-line summary (Finished)
    std::vector<std::string> warnings = {}; ///< mesh warnings (Finished)
    int done = 0;                           ///< objects finished so far (any outcome)
    std::string stage = {};                 ///< Progress: load, sample, select, metrics, render
    double fraction = -1;     ///< Progress: of the stage, in [0, 1]; < 0 = the stage starts
    long long candidates = 0; ///< Finished / Skipped
};

struct ExportOptions {
    std::filesystem::path output;
    int jobs = 0; ///< 0 = all cores
    bool resume = false;
    /// Replace label files that hold a review (pruned or reviewed candidates). Without it a run
    /// that would replace or drop one is refused before any work (ReviewedLabelsError).
    bool overwriteReview = false;
    /// Review states to write into the labels (the inspector's live review): per object id, per
    /// candidate id, kReviewPruned | kReviewReviewed bits (core/dataset/Review.h). Candidates not
    /// listed are kept and not reviewed.
    const std::map<std::string, std::map<long long, std::uint8_t>>* review = nullptr;
    /// Called from worker threads (serialize in the callback if needed).
    std::function<void(const ExportEvent&)> onEvent;
    /// Fraction of the whole export in [0, 1]; worker threads.
    std::function<void(double)> onProgress;
    const std::atomic<bool>* cancel = nullptr;
    /// Seconds between refreshes of the manifest while the run goes on.
    double manifestInterval = 30;
    /// Set for a shard (--shard K/N): recorded in the manifest (docs/CLUSTER.md); the objects
    /// passed to runExport are then that shard's (selectShard).
    const ShardRecord* shard = nullptr;
    /// Seconds the process ran before runExport (loading the libraries, reading the config,
    /// finding the inputs), for report.json's wall-time account; negative: not known (the
    /// inspector), left out.
    double startupSeconds = -1;
};

/// Shard `index` of `count` of `all` (docs/CLUSTER.md): the objects whose position in the list
/// sorted by id is index mod count, and the record its manifest keeps (`command` left empty).
/// Throws ConfigError when index or count is out of range or two objects share an id.
std::vector<ObjectSource> selectShard(const std::vector<ObjectSource>& all, int index, int count,
                                      ShardRecord& record);

/// The output folder holds reviewed labels the run would replace (bad usage: exit code 2).
class ReviewedLabelsError : public ConfigError {
public:
    using ConfigError::ConfigError;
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
    std::vector<std::pair<std::string, std::string>> failures; ///< id, error
    std::vector<std::string> noCandidates; ///< ids of exported objects with zero candidates
    StageSeconds seconds;                  ///< summed over objects
    double wallSeconds = 0;                ///< runExport, start to end: setup + objects + finish
    /// Where wallSeconds went: checks, lock and the empty manifest before the first object; the
    /// objects (in parallel); the final manifest and report.json after the last.
    double setupSeconds = 0, objectsSeconds = 0, finishSeconds = 0;
    int jobs = 0; ///< objects processed in parallel
    bool cancelled = false;
    bool complete = false;  ///< what the manifest says
    std::string writeError; ///< the output could not be written (disk full, read-only...)
    bool manifestWritten = false;
    int lockTakenFrom = 0;    ///< PID of a dead run whose lock was taken over
    int staleTemporaries = 0; ///< temporaries of killed runs removed at the start
    double peakRssMb = 0;
    std::filesystem::path dataset; ///< path of dataset.json
};

/// Check that `dir` can be created and written. Throws ConfigError when it exists and is not a
/// folder, WriteError when it cannot be created or written (read-only, no space).
void checkOutputWritable(const std::filesystem::path& dir);

/// Refuse, before any work, a config whose per-view buffers cannot fit in the memory available
/// to `jobs` parallel objects (ConfigError with the numbers).
void checkMemoryFits(const Config& cfg, int jobs);

/// Run the export. Throws LockedError (another run holds the folder), ReviewedLabelsError (the
/// folder holds reviewed labels this run would replace or drop, without overwriteReview; with
/// resume, reviewed labels of unchanged objects are reused and allowed), ConfigError or WriteError
/// when the output folder is unusable; write failures during the run end it early and are
/// reported in ExportSummary::writeError; per-object errors are reported in the summary and in
/// the manifest's "failures", never thrown.
ExportSummary runExport(const Config& cfg, const std::vector<ObjectSource>& objects,
                        const ExportOptions& opts);

} // namespace gf
