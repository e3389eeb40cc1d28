// The inspector's review (docs/DATASET.md, "Review"): statuses and reviewed flags of candidates,
// changed by undoable commands on a QUndoStack (a bulk rule is one command), and saved through
// the core. Two sources of candidates share it:
//  - an opened dataset (File > Open dataset): the core's ReviewDataset holds the states and saves
//    them into the dataset's label files and manifest;
//  - live tuning (meshes): the states are kept per object id and candidate id, so they survive
//    recomputes that keep the candidate's id, and the export writes them (ExportOptions::review).
// Views ask state(object, id); every change emits statesChanged().
#pragma once

#include "core/dataset/Review.h"

#include <QObject>
#include <QString>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

class QUndoStack;

namespace gf::ui {

class ReviewSession : public QObject {
    Q_OBJECT
public:
    explicit ReviewSession(QObject* parent = nullptr);
    ~ReviewSession() override;

    QUndoStack* undoStack() const { return undo_; }

    /// Open a dataset for review (replaces what was reviewed before; the undo history is
    /// cleared). Throws gf::IoError.
    void openDataset(const std::string& path);
    bool hasDataset() const { return dataset_.has_value(); }
    const ReviewDataset& dataset() const { return *dataset_; }
    /// Back to live review (no dataset).
    void closeDataset();

    /// The state of candidate `id` of object `objectId` (the dataset's id, or the live object's).
    ReviewState state(const std::string& objectId, long long id) const;
    bool pruned(const std::string& objectId, long long id) const {
        return state(objectId, id) & kReviewPruned;
    }
    /// Prune / keep / mark reviewed these candidates of one object: one undo step (nothing
    /// when none changes). Returns the number of candidates changed.
    int setPruned(const std::string& objectId, const std::vector<long long>& ids, bool pruned);
    int setReviewed(const std::string& objectId, const std::vector<long long>& ids, bool reviewed);
    /// The fields a rule may name (dataset mode: the dataset's; live: `fields` given).
    std::vector<RuleField> fields() const;
    /// Dataset mode: prune what the rule matches, in one object (-1: all). One undo step.
    int pruneWhere(const ReviewRule& rule, int object = -1);
    /// Live mode: what a rule can name of these candidates (their metrics, then width and mode
    /// when they have them, id, views, free_approaches, reviewed, status: as for a dataset),
    /// and the kept candidates a rule matches (`views`: per candidate row, how many views list
    /// it; may be empty).
    static std::vector<RuleField> liveFields(const std::vector<GraspCandidate>& cands);
    std::vector<long long> liveMatches(const std::string& objectId,
                                       const std::vector<GraspCandidate>& cands,
                                       const std::vector<int>& views, const ReviewRule& rule) const;
    /// Live mode: prune these candidates as the result of `rule` (one undo step named by it).
    int pruneMatched(const std::string& objectId, const std::vector<long long>& ids,
                     const std::string& rule);

    /// "312 of 1000 reviewed, 41 pruned" for one object (`total` candidates in it).
    QString progressText(const std::string& objectId, long long total) const;
    bool modified() const;
    /// Dataset mode: write the review (core ReviewDataset::save). False with `error` set.
    bool save(QString* error);
    /// Live mode: the states to carry into an export.
    const std::map<std::string, std::map<long long, std::uint8_t>>& liveStates() const {
        return live_;
    }

    // Used by the undo commands.
    void applyDataset(const ReviewAction& a, bool undo);
    struct LiveChange {
        std::string object;
        long long id = 0;
        ReviewState before = 0, after = 0;
    };
    void applyLive(const std::vector<LiveChange>& changes, bool undo);

signals:
    /// Statuses changed (undo, redo, a new action, a save, an opened dataset).
    void statesChanged();

private:
    int pushDataset(ReviewAction a);
    int pushLive(const std::string& text, std::vector<LiveChange> changes);
    int liveSet(const std::string& objectId, const std::vector<long long>& ids, ReviewState bit,
                bool on, const std::string& text);

    QUndoStack* undo_;
    std::optional<ReviewDataset> dataset_;
    std::map<std::string, std::map<long long, std::uint8_t>> live_;
    bool liveModified_ = false;
};

} // namespace gf::ui
