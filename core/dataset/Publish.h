// Publishing one object's files together (docs/DATASET.md, "Safety"): every file is written
// under a temporary name beside its final one (<name>.tmp.<pid>), its size and SHA-256 taken from
// the bytes written; once all of them are written they are renamed to their final names, and the
// label file, which lists them with their sizes and digests, is renamed last. A reader (or a
// resume) that trusts only label files whose listed files match can never pair a label with
// images of another run.
#pragma once

#include "core/common/Error.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace gf {

/// Writing the output failed (disk full, read-only file system, I/O error). Not the object's
/// fault: the exporter stops the run on it instead of recording an object failure.
class WriteError : public IoError {
public:
    using IoError::IoError;
};

/// A file of the dataset as a label file lists it: path relative to the output folder.
struct FileRecord {
    std::string path;
    long long size = 0;
    std::string sha256;
    bool operator==(const FileRecord& o) const {
        return path == o.path && size == o.size && sha256 == o.sha256;
    }
};

/// The suffix of this process's temporary files: ".tmp.<pid>".
std::string temporarySuffix();
/// True for a file name carrying a temporary suffix (any process).
bool isTemporaryName(const std::string& fileName);

/// Write `bytes` to `file` (created or replaced), throwing WriteError with the reason
/// (strerror) on any failure; `durable` fsyncs before closing.
void writeBytes(const std::filesystem::path& file, std::string_view bytes, bool durable = false);
/// Rename, throwing WriteError.
void renameFile(const std::filesystem::path& from, const std::filesystem::path& to);
/// Size and SHA-256 of a file on disk; false when it cannot be read.
bool fileDigest(const std::filesystem::path& file, long long& size, std::string& sha256);
/// True when `root / rec.path` exists with the recorded size and SHA-256.
bool fileMatches(const std::filesystem::path& root, const FileRecord& rec);
/// Remove the temporaries killed runs left in an output folder (under depth/, points/, labels/,
/// gripper/, .graspforge/ and beside the manifest); call it holding the folder's lock, so that no
/// live run owns any. Returns how many were removed.
int removeStaleTemporaries(const std::filesystem::path& out);

class ObjectPublisher {
public:
    explicit ObjectPublisher(std::filesystem::path root);
    ~ObjectPublisher(); ///< discards what was not published
    ObjectPublisher(const ObjectPublisher&) = delete;
    ObjectPublisher& operator=(const ObjectPublisher&) = delete;

    /// Write `bytes` to the temporary of `rel` (folders are created); returns its record.
    FileRecord stage(const std::string& rel, std::string_view bytes);
    /// Let `write` produce the temporary of `rel` (e.g. an EXR writer), then digest it.
    FileRecord stageWith(const std::string& rel,
                         const std::function<void(const std::filesystem::path&)>& write);
    /// The temporary path of `rel`.
    std::filesystem::path temporary(const std::string& rel) const;
    /// Rename every staged file to its final name, in staging order.
    void publishFiles();
    /// The temporary of the record (label file) `rel`, its folder created; removed by discard()
    /// until publishRecord().
    std::filesystem::path recordTemporary(const std::string& rel);
    /// Rename the record (label file) last: the commit point of the object.
    void publishRecord(const std::string& rel);
    /// Remove every temporary not yet renamed (never throws).
    void discard() noexcept;
    const std::vector<FileRecord>& files() const { return files_; }

private:
    std::filesystem::path root_;
    std::string suffix_;
    std::vector<FileRecord> files_;
    std::vector<std::filesystem::path> pending_; ///< temporaries not yet renamed
};

} // namespace gf
