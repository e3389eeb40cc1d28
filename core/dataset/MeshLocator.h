// Finding an exported object's mesh again (docs/DATASET.md, "Finding the meshes"): a dataset
// records each object's `source` (the path as the export was given it) and the SHA-256 of its
// bytes. A dataset that was moved, copied to another machine or whose meshes were moved finds
// them here, in this order:
//
//   1. `source` relative to the dataset's folder (the meshes travelled with the dataset);
//   2. `source` as written (the export's own machine);
//   3. in a mesh folder the user names once, by the source's relative path under it, most
//      specific first: `ycb/a/mesh.obj` -> DIR/ycb/a/mesh.obj, DIR/a/mesh.obj, DIR/mesh.obj
//      (an absolute source contributes its components after the root; `..` and `.` never do,
//      so a lookup never leaves DIR).
//
// A file is accepted only when its SHA-256 equals the recorded one; a file with the right name
// but other bytes is reported as changed and not used (the labels were computed on another
// mesh). Only regular files (or links to them) are hashed: a directory or a FIFO named like the
// mesh is passed over. The inspector and scripts drive the same code.
#pragma once

#include "core/common/Task.h"

#include <filesystem>
#include <string>
#include <vector>

namespace gf {

enum class MeshStatus {
    Found,   ///< a file whose SHA-256 matches the record
    Missing, ///< no regular file at any place looked
    Changed, ///< a file with the right name, but its bytes differ from the record
    Builtin, ///< "builtin:<shape>": generated, nothing to look for
};
const char* meshStatusName(MeshStatus s); ///< "found", "missing", "changed", "builtin"

/// What was found at one place looked at.
enum class MeshProbe {
    Absent,    ///< nothing there (or not reachable)
    NotAFile,  ///< something that is not a regular file (a directory, a FIFO, ...)
    Differs,   ///< a regular file with another SHA-256
    Matches,   ///< the recorded SHA-256
    Unreadable ///< a regular file that could not be read
};

struct MeshLookup {
    MeshStatus status = MeshStatus::Missing;
    /// Found: the matching file; Changed: the first file that had the name; else empty.
    std::filesystem::path path;
    /// Every place looked at, in order, with what was there (the lookup stops at a match).
    std::vector<std::pair<std::filesystem::path, MeshProbe>> looked;
    bool found() const { return status == MeshStatus::Found; }
    /// "found at P", "not found (looked for A, B, C)", "changed: P differs from the record",
    /// "built-in shape".
    std::string describe() const;
};

/// The places to look for `source`, in order (see the file comment), without duplicates; empty
/// for a built-in or an empty source. `meshDir` empty: only the first two.
std::vector<std::filesystem::path> meshCandidatePaths(const std::string& source,
                                                      const std::filesystem::path& datasetRoot,
                                                      const std::filesystem::path& meshDir = {});

/// Look for one object's mesh (hashes each regular file met until one matches). A `meshDir`
/// that does not exist adds nothing (its candidates are absent); it is not an error.
MeshLookup locateMesh(const std::string& source, const std::string& sha256,
                      const std::filesystem::path& datasetRoot,
                      const std::filesystem::path& meshDir = {});

struct MeshRecord {
    std::string source, sha256;
};
/// Every object's lookup, in order; `task` reports the fraction of objects done and is polled
/// for cancellation between objects (throws Cancelled).
std::vector<MeshLookup> locateMeshes(const std::vector<MeshRecord>& objects,
                                     const std::filesystem::path& datasetRoot,
                                     const std::filesystem::path& meshDir = {},
                                     const TaskContext& task = noTask());

} // namespace gf
