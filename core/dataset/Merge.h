// Sharded datasets (docs/CLUSTER.md): reading a shard's manifest, what is done, failed and
// missing in a set of shards (`graspforge status`), and combining shards into one dataset
// (`graspforge merge`) that is byte-identical to a single run over the same inputs. The merge
// streams: it holds the manifests' small per-object summaries, never a label file's contents
// beyond the one being copied, and links (or copies) every file into place with the same
// publish steps as the exporter (ObjectPublisher, OutputLock).
#pragma once

#include "core/common/Error.h"
#include "core/dataset/Manifest.h"

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gf {

/// The shards cannot be merged (mismatched runs, duplicated or missing objects or shards,
/// incomplete shards): bad usage, exit code 2. what() holds every problem, one per line.
class MergeRefused : public Error {
public:
    using Error::Error;
};

/// One dataset.json as merge and status read it.
struct DatasetManifest {
    std::filesystem::path dir;
    bool complete = false;
    std::optional<ShardRecord> shard; ///< absent for a single run or a merged dataset
    ManifestHeader header;
    std::vector<ObjectSummary> objects;
    std::vector<FailureRecord> failures;
};

/// Read DIR/dataset.json. Throws IoError naming the file and what is wrong (missing, not JSON,
/// not a 2.0 manifest, a key of the wrong type).
DatasetManifest readDatasetManifest(const std::filesystem::path& dir);

/// The state of one shard folder.
struct ShardState {
    std::filesystem::path dir;
    int index = -1, count = 0;     ///< from the manifest; -1 when unknown
    bool present = false;          ///< dataset.json read
    std::string error;             ///< why it could not be read (present == false)
    bool complete = false;         ///< the manifest says complete
    bool isShard = false;          ///< it has a shard record
    long long owned = 0;           ///< objects the shard owns
    std::vector<std::string> done; ///< exported ids
    std::vector<FailureRecord> failed;
    std::vector<std::string> missing; ///< owned ids neither exported nor failed
    std::vector<std::string> command; ///< the arguments that rerun it (from its record)
    /// A dataset that is not a shard and not complete (a killed or running single run): the ids
    /// of the label files present under labels/ (the commit records of finished objects), which
    /// a manifest refreshed at most every 30 s may not list yet. Empty otherwise.
    std::vector<std::string> committed;
};

struct StatusReport {
    std::vector<ShardState> shards;
    int count = 0;                     ///< N when the shards agree on it, else 0
    std::vector<int> missingShards;    ///< indices of 0 .. N-1 no given folder holds
    std::vector<std::string> problems; ///< what keeps a merge from running, one per line
    /// Some problem is a conflict (mismatched runs, duplicates, an unreadable manifest) that no
    /// rerun with --resume fixes, rather than work not done yet.
    bool conflict = false;
    /// Shards to rerun (incomplete, missing or with failed objects), with their commands.
    std::vector<std::pair<int, std::vector<std::string>>> reruns;
    bool allDone() const; ///< nothing incomplete, missing or failed
};

/// The status of the given shard folders (docs/CLUSTER.md, "Status"). `wholeRun`: the folders
/// should make up the whole run (every shard 0 .. N-1, their objects the whole input list), as a
/// merge needs; otherwise only the given shards are checked. `missingDir(k)` names the folder a
/// missing shard k would have (for its rerun command); may be empty.
StatusReport shardStatus(const std::vector<std::filesystem::path>& dirs, bool wholeRun,
                         const std::function<std::filesystem::path(int)>& missingDir = {});

struct MergeStats {
    long long objects = 0, failed = 0, files = 0, linked = 0, copied = 0, reused = 0;
    /// Failed objects per shard index.
    std::vector<std::pair<int, FailureRecord>> failures;
};

/// Merge `shardDirs` into `out` (created if needed). Validates first (MergeRefused with every
/// problem); then takes OUT's lock (LockedError), writes an empty manifest, publishes every
/// object's files (hard links where the file system allows, else copies; each verified against
/// its recorded size and SHA-256; objects already in place are kept) and writes the manifest a
/// single run would have. Throws IoError when a shard's file is missing or does not match its
/// record, WriteError when OUT cannot be written. `progress(done, total)` after each object.
MergeStats mergeShards(const std::filesystem::path& out,
                       const std::vector<std::filesystem::path>& shardDirs,
                       const std::function<void(long long, long long)>& progress = {});

/// "a, b, c" of the first `limit` ids, then ", ... (N in all)" when there are more.
std::string listIds(const std::vector<std::string>& ids, std::size_t limit = 10);

} // namespace gf
