// The review of an exported dataset (docs/DATASET.md, "Review"): candidates are kept or pruned
// and marked reviewed, never removed. The inspector and `graspforge prune` drive the same model:
//
//   ReviewDataset ds = ReviewDataset::open("out/");      // manifest + every label file
//   ReviewRule r = ds.parseRule("epsilon < 0.002");       // errors name the column
//   ReviewAction a = ds.pruneWhere(r);                    // a value: what would change
//   ds.apply(a);  ds.revert(a);  ds.apply(a);             // undo / redo (the GUI's QUndoStack)
//   ds.save({.by = "alice", .tool = "graspforge prune"}); // only changed label files + manifest
//
// An action records, per candidate it touches, the state before and after, so applying and
// reverting are exact whatever happened in between. Saving rewrites the label files of the
// objects whose state differs from the disk (each atomically: temporary name, fsync, rename)
// and then the manifest; in them only the statuses (of the candidates and of each view's grasps),
// the reviewed flags, the counts and the `review` history change. A save holds the folder's
// run lock, so it never interleaves with an export, and refuses when the manifest or a label
// file it rewrites changed on disk since the dataset was opened.
#pragma once

#include "core/dataset/LabelFile.h"
#include "core/dataset/ReviewRule.h"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace gf {

/// One candidate's review state: kReviewPruned | kReviewReviewed bits.
using ReviewState = std::uint8_t;
inline constexpr ReviewState kReviewPruned = 1;
inline constexpr ReviewState kReviewReviewed = 2;

/// A candidate of the dataset: the object's index and the candidate's index in it (not its id).
struct CandidateRef {
    int object = 0;
    int candidate = 0;
    bool operator==(const CandidateRef&) const = default;
};

struct ReviewChange {
    CandidateRef at;
    ReviewState before = 0, after = 0;
};

/// One undoable step of a review: a bulk rule is one action.
struct ReviewAction {
    std::string text;                  ///< "Prune 3 candidates", "Prune where epsilon < 0.002"
    std::string rule;                  ///< the rule text for "prune where", else empty
    std::vector<ReviewChange> changes; ///< only candidates whose state changes
    bool empty() const { return changes.empty(); }
};

struct ReviewCounts {
    long long candidates = 0, kept = 0, pruned = 0, reviewed = 0;
    bool operator==(const ReviewCounts&) const = default;
};

/// One object of the dataset under review.
struct ReviewObject {
    std::string id, name, source, sha256;
    LabelFormat format = LabelFormat::Json;
    FileRecord label; ///< its label file as on disk (path relative to the root)
    /// As last read or saved, skimmed: what the review reads (skimJsonLabels); the geometry
    /// is in ReviewDataset::fullLabels.
    LabelData labels;
    LabelEditSpans spans;                    ///< where a save edits its JSON label file in place
    std::vector<ReviewState> state;          ///< current, per candidate
    std::vector<ReviewState> saved;          ///< as on disk
    std::vector<int> views;                  ///< per candidate: how many views list it
    std::unordered_map<long long, int> byId; ///< candidate id -> index
};

struct ReviewSaveOptions {
    std::string by;                  ///< who reviewed; empty: the user's login name
    std::string tool = "graspforge"; ///< "graspforge prune", "graspforge inspector"
    std::string at;                  ///< ISO 8601 UTC time; empty: now
};

struct ReviewSaveResult {
    std::vector<std::string> objects; ///< ids whose label files were rewritten
    nlohmann::json entry;             ///< the review entry added to the manifest
};

class ReviewDataset {
public:
    /// Open a dataset folder or its dataset.json. Throws IoError naming the file and what is
    /// wrong (not a manifest, a single-file JSON, an unknown version, an unreadable label file).
    static ReviewDataset open(const std::filesystem::path& path);

    const std::filesystem::path& root() const { return root_; }
    const nlohmann::json& manifestMetrics() const { return metrics_; }
    /// The resolved config the dataset was exported with (the manifest's `config`).
    const nlohmann::json& manifestConfig() const { return config_; }
    const std::string& gripper() const { return gripper_; }
    const std::vector<ReviewObject>& objects() const { return objects_; }
    /// An object's whole label file (contacts, poses, pixels...), read on first use and kept;
    /// its statuses are those on disk. Throws IoError when the file changed or is unreadable.
    std::shared_ptr<const LabelData> fullLabels(int object) const;
    /// Index of the object with this id, -1 when none.
    int findObject(const std::string& id) const;

    /// What a rule can name: every metric of the dataset, then width and mode (parallel jaw),
    /// id, views (views listing the candidate), free_approaches (how many), reviewed, status.
    const std::vector<RuleField>& fields() const { return fields_; }
    ReviewRule parseRule(std::string_view text) const { return ReviewRule::parse(text, fields_); }
    double number(const CandidateRef& c, int field) const;
    std::string_view text(const CandidateRef& c, int field) const;

    bool pruned(const CandidateRef& c) const { return state(c) & kReviewPruned; }
    bool reviewed(const CandidateRef& c) const { return state(c) & kReviewReviewed; }
    ReviewState state(const CandidateRef& c) const {
        return objects_[std::size_t(c.object)].state[std::size_t(c.candidate)];
    }
    ReviewCounts counts() const;
    ReviewCounts counts(int object) const;

    /// Candidates the rule matches, in object then candidate order (every object, or one).
    std::vector<CandidateRef> matches(const ReviewRule& rule, int object = -1) const;
    /// The action that sets (or clears) a state bit of these candidates; those already so are
    /// left out.
    ReviewAction setState(const std::vector<CandidateRef>& cands, ReviewState bit, bool on) const;
    ReviewAction setPruned(const std::vector<CandidateRef>& cands, bool pruned) const {
        return setState(cands, kReviewPruned, pruned);
    }
    ReviewAction setReviewed(const std::vector<CandidateRef>& cands, bool reviewed) const {
        return setState(cands, kReviewReviewed, reviewed);
    }
    /// Prune every kept candidate the rule matches.
    ReviewAction pruneWhere(const ReviewRule& rule, int object = -1) const;

    void apply(const ReviewAction& a);  ///< do / redo
    void revert(const ReviewAction& a); ///< undo
    bool modified() const;
    std::vector<int> modifiedObjects() const;

    /// Write the review (see the file comment). Throws LockedError (an export runs in the
    /// folder), IoError (the dataset changed on disk since it was opened) or WriteError; what
    /// was written before a failure is complete and consistent per file.
    ReviewSaveResult save(const ReviewSaveOptions& opts = {});

private:
    enum class FieldKind { Metric, Width, Mode, Id, Views, FreeApproaches, Reviewed, Status };
    void buildFields();
    void index(ReviewObject& o) const;

    std::filesystem::path root_;
    std::string manifestSha_;
    nlohmann::json metrics_, config_;
    std::string gripper_;
    int indent_ = -1;
    std::vector<ReviewObject> objects_;
    std::vector<RuleField> fields_;
    std::vector<FieldKind> kinds_;
    std::vector<std::string> metricName_; ///< per field (Metric)
    /// Rules applied since the last save, with the objects each changed (undo removes them).
    std::vector<std::pair<std::string, std::vector<int>>> rules_;
    /// Objects whose label file was rewritten but not yet recorded in the manifest.
    std::set<int> pending_;
    /// fullLabels' cache, per object (shared by copies: it holds what the disk holds).
    std::shared_ptr<std::mutex> fullMutex_ = std::make_shared<std::mutex>();
    mutable std::vector<std::shared_ptr<const LabelData>> full_;
};

} // namespace gf
