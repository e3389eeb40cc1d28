// Per-object label files (docs/DATASET.md, "Label files"): JSON (labels/<id>.json) or HDF5
// (labels/<id>.h5). One file holds the object's record, its candidates once in the object frame
// (with T_object_gripper), and per view the camera pose and the visible candidates (ids, pixels,
// per-contact visibility), then every file it references with size and SHA-256, the counts the
// manifest keeps, and the resume key. Camera-frame grasps are not stored: they are
// T_world_camera^-1 applied to the object-frame candidate. Views are appended as they are
// rendered, so a label file of any number of views is written in bounded memory. HDF5 stays in
// LabelHdf5.cpp.
#pragma once

#include "core/common/Types.h"
#include "core/dataset/Publish.h"
#include "core/dataset/Records.h"
#include "core/grasp/Candidate.h"
#include "core/render/Visibility.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace gf {

enum class LabelFormat { Json, Hdf5 };
/// "json" / "hdf5"; throws ConfigError for anything else.
LabelFormat labelFormatFromName(const std::string& name);
const char* labelFormatName(LabelFormat f);
const char* labelExtension(LabelFormat f); ///< ".json" / ".h5"
/// labels/<id><extension>
std::string labelPath(const std::string& id, LabelFormat f);

/// Who the object is, at the top of its label file.
struct LabelIdentity {
    std::string id, name, source, sha256;
    std::string resumeKey; ///< version, config hash, id and content hash: never the input index
    std::string gripper;
};

/// What the manifest keeps of an object.
struct LabelCounts {
    long long candidates = 0, kept = 0, pruned = 0, reviewed = 0, views = 0, viewGrasps = 0;
    bool operator==(const LabelCounts&) const = default;
};

/// The cheap part of a label file: enough to decide a resume and to write the manifest.
struct LabelSummary {
    std::string format, version;
    LabelIdentity identity;
    LabelCounts counts;
    std::vector<FileRecord> files;
};

/// What a label file holds beyond the candidates when it is rewritten from a file that was read
/// (a review) instead of from the stages' results: the stored poses (recomputing them from the
/// rounded contacts could move their last digit) and the reviewed flags.
struct LabelExtras {
    const std::vector<Mat4>* T_object_gripper = nullptr; ///< else gripperPose() of each
    const std::vector<char>* reviewed = nullptr;         ///< else none reviewed
};

class LabelWriter {
public:
    virtual ~LabelWriter() = default;
    /// Write to `file` (normally a temporary name). Throws WriteError.
    static std::unique_ptr<LabelWriter>
    create(LabelFormat format, const std::filesystem::path& file, int jsonIndent = -1);
    /// Each view's grasps carry their candidate's status, so `candidates` must hold them.
    virtual void begin(const LabelIdentity& who, const nlohmann::json& objectRecord,
                       const std::vector<GraspCandidate>& candidates,
                       const LabelExtras& extras = {}) = 0;
    virtual void addView(int index, const ViewFiles& files, const Isometry& T_world_camera,
                         const std::string& noise, const std::vector<ViewGrasp>& grasps) = 0;
    /// The files the label references, the counts and the review history (a JSON list of
    /// docs/DATASET.md's review entries; nothing is written while it is empty); closes the file
    /// (a kill leaves it incomplete under its temporary name, which the next run removes).
    virtual void finish(const std::vector<FileRecord>& files, const LabelCounts& counts,
                        const nlohmann::json& review = nlohmann::json::array()) = 0;
};

/// One view as read back.
struct LabelView {
    int index = 0;
    ViewFiles files;
    Mat4 T_world_camera = Mat4::Identity();
    std::string noise;
    std::vector<int> candidates; ///< per visible grasp, its candidate's row in `candidates`
    std::vector<std::vector<Vec2>> pixels;  ///< per grasp, per contact
    std::vector<std::vector<char>> visible; ///< per grasp, per contact
    std::vector<std::string> status;        ///< per grasp (2.1; empty when read from 2.0)
};

/// A whole label file as read back (one object).
struct LabelData {
    LabelSummary summary;
    nlohmann::json object;                  ///< the object record (Records.h)
    std::vector<GraspCandidate> candidates; ///< object frame; metrics NaN where null
    std::vector<Mat4> T_object_gripper;
    std::vector<char> reviewed;
    std::vector<LabelView> views;
    nlohmann::json review = nlohmann::json::array(); ///< the review entries, oldest first
};

/// Throws IoError naming the file (and what is wrong) for a missing or malformed file.
LabelSummary readLabelSummary(const std::filesystem::path& file);
LabelData readLabels(const std::filesystem::path& file);
/// Versions of the label files and manifests this build reads ("2.0", "2.1").
bool isReadableVersion(const std::string& version);

/// Write `data` as a label file the way the exporter writes one, so that a file read and written
/// back unchanged keeps its bytes (apart from the version, when it was older): the review saves
/// through this. The counts written are data.summary.counts. Throws WriteError.
void writeLabelFile(const LabelData& data, LabelFormat format, const std::filesystem::path& file,
                    int jsonIndent = -1);

/// Where a JSON label file holds the values a review changes: byte ranges [begin, end) and how
/// many containers enclose each value (its indentation).
struct LabelEditSpans {
    struct Span {
        std::size_t begin = 0, end = 0;
        int depth = 0;
    };
    Span version, status, reviewed, counts, review;
    bool hasReview = false;
    std::vector<Span> viewStatus;   ///< per view, its grasps' status list
    bool spliceable = false;        ///< every value the writer writes is there (not 2.0)
    std::size_t size = 0, hash = 0; ///< of the bytes scanned: unchanged since then?
    std::size_t views() const { return viewStatus.size(); }
};

/// What a review reads of a label file: the summary, the object record, per candidate its id,
/// width, mode, free approaches, metrics and status, the reviewed flags, per view its index,
/// files, noise and its grasps' candidate rows and statuses, the review history. Contacts,
/// normals, centre, axes, poses, trials, camera poses, pixels and visibility are left empty
/// (readLabels reads them). JSON: one pass over `bytes` checking the grammar everywhere and
/// converting only those values, with `spans` (if given) receiving where a review edits.
/// Throws IoError naming `where`, the byte or key and what was expected.
LabelData skimJsonLabels(std::string_view bytes, const std::string& where,
                         LabelEditSpans* spans = nullptr);
/// The label file `bytes` (skimmed into `spans`) with the statuses, reviewed flags, counts and
/// review history of `labels` (a skim of it, changed): the bytes writeLabelFile would write
/// for the full labels so changed, with the same indent; `after` receives the spans of the
/// result. Throws WriteError when the file cannot be edited in place (a 2.0 file): write it
/// whole then.
std::string spliceJsonLabels(std::string_view bytes, const LabelEditSpans& spans,
                             const LabelData& labels, int jsonIndent = -1,
                             LabelEditSpans* after = nullptr);

namespace detail {
std::unique_ptr<LabelWriter> createHdf5Writer(const std::filesystem::path& file);
LabelSummary readHdf5Summary(const std::filesystem::path& file);
/// `skim`: what skimJsonLabels reads of a JSON file, the rest left empty.
LabelData readHdf5Labels(const std::filesystem::path& file, bool skim = false);
/// The candidate columns both formats share, rounded.
nlohmann::json filesJson(const std::vector<FileRecord>& files);
std::vector<FileRecord> filesFromJson(const nlohmann::json& j, const std::string& where);
nlohmann::json countsJson(const LabelCounts& c);
LabelCounts countsFromJson(const nlohmann::json& j);
} // namespace detail

} // namespace gf
