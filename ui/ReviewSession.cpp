#include "ui/ReviewSession.h"

#include "core/common/Error.h"

#include <QUndoCommand>
#include <QUndoStack>

#include <cmath>
#include <set>

namespace gf::ui {

namespace {

class DatasetCommand : public QUndoCommand {
public:
    DatasetCommand(ReviewSession* s, ReviewAction a)
        : QUndoCommand(QString::fromStdString(a.text)), s_(s), a_(std::move(a)) {}
    void redo() override { s_->applyDataset(a_, false); }
    void undo() override { s_->applyDataset(a_, true); }

private:
    ReviewSession* s_;
    ReviewAction a_;
};

class LiveCommand : public QUndoCommand {
public:
    LiveCommand(ReviewSession* s, const QString& text,
                std::vector<ReviewSession::LiveChange> changes)
        : QUndoCommand(text), s_(s), c_(std::move(changes)) {}
    void redo() override { s_->applyLive(c_, false); }
    void undo() override { s_->applyLive(c_, true); }

private:
    ReviewSession* s_;
    std::vector<ReviewSession::LiveChange> c_;
};

std::string plural(std::size_t n) {
    return std::to_string(n) + (n == 1 ? " candidate" : " candidates");
}

} // namespace

ReviewSession::ReviewSession(QObject* parent) : QObject(parent), undo_(new QUndoStack(this)) {}

ReviewSession::~ReviewSession() {
    // The commands point back at this session: drop them first.
    undo_->clear();
}

void ReviewSession::openDataset(const std::string& path) {
    ReviewDataset ds = ReviewDataset::open(path);
    undo_->clear();
    dataset_ = std::move(ds);
    emit statesChanged();
}

void ReviewSession::closeDataset() {
    undo_->clear();
    dataset_.reset();
    emit statesChanged();
}

ReviewState ReviewSession::state(const std::string& objectId, long long id) const {
    if (dataset_) {
        const int o = dataset_->findObject(objectId);
        if (o < 0)
            return 0;
        const auto& by = dataset_->objects()[std::size_t(o)].byId;
        const auto it = by.find(id);
        return it == by.end() ? 0 : dataset_->state({o, it->second});
    }
    const auto o = live_.find(objectId);
    if (o == live_.end())
        return 0;
    const auto it = o->second.find(id);
    return it == o->second.end() ? 0 : it->second;
}

void ReviewSession::applyDataset(const ReviewAction& a, bool undo) {
    if (!dataset_)
        return;
    if (undo)
        dataset_->revert(a);
    else
        dataset_->apply(a);
    emit statesChanged();
}

void ReviewSession::applyLive(const std::vector<LiveChange>& changes, bool undo) {
    for (const LiveChange& c : changes) {
        const ReviewState s = undo ? c.before : c.after;
        auto& m = live_[c.object];
        if (s == 0)
            m.erase(c.id);
        else
            m[c.id] = s;
    }
    liveModified_ = true;
    emit statesChanged();
}

int ReviewSession::pushDataset(ReviewAction a) {
    const int n = int(a.changes.size());
    if (n > 0)
        undo_->push(new DatasetCommand(this, std::move(a)));
    return n;
}

int ReviewSession::pushLive(const std::string& text, std::vector<LiveChange> changes) {
    const int n = int(changes.size());
    if (n > 0)
        undo_->push(new LiveCommand(this, QString::fromStdString(text), std::move(changes)));
    return n;
}

int ReviewSession::liveSet(const std::string& objectId, const std::vector<long long>& ids,
                           ReviewState bit, bool on, const std::string& text) {
    std::vector<LiveChange> changes;
    std::set<long long> seen;
    for (long long id : ids) {
        if (!seen.insert(id).second)
            continue;
        const ReviewState s = state(objectId, id);
        const ReviewState t = on ? ReviewState(s | bit) : ReviewState(s & ~bit);
        if (s != t)
            changes.push_back({objectId, id, s, t});
    }
    return pushLive(text + " " + plural(changes.size()), std::move(changes));
}

namespace {

std::vector<CandidateRef> refsOf(const ReviewDataset& ds, const std::string& objectId,
                                 const std::vector<long long>& ids) {
    std::vector<CandidateRef> refs;
    const int o = ds.findObject(objectId);
    if (o < 0)
        return refs;
    const auto& by = ds.objects()[std::size_t(o)].byId;
    for (long long id : ids)
        if (const auto it = by.find(id); it != by.end())
            refs.push_back({o, it->second});
    return refs;
}

} // namespace

int ReviewSession::setPruned(const std::string& objectId, const std::vector<long long>& ids,
                             bool prune) {
    if (dataset_)
        return pushDataset(dataset_->setPruned(refsOf(*dataset_, objectId, ids), prune));
    return liveSet(objectId, ids, kReviewPruned, prune, prune ? "Prune" : "Keep");
}

int ReviewSession::setReviewed(const std::string& objectId, const std::vector<long long>& ids,
                               bool reviewed) {
    if (dataset_)
        return pushDataset(dataset_->setReviewed(refsOf(*dataset_, objectId, ids), reviewed));
    return liveSet(objectId, ids, kReviewReviewed, reviewed, reviewed ? "Mark reviewed" : "Unmark");
}

std::vector<RuleField> ReviewSession::fields() const {
    return dataset_ ? dataset_->fields() : std::vector<RuleField>{};
}

int ReviewSession::pruneWhere(const ReviewRule& rule, int object) {
    if (!dataset_)
        return 0;
    return pushDataset(dataset_->pruneWhere(rule, object));
}

std::vector<RuleField> ReviewSession::liveFields(const std::vector<GraspCandidate>& cands) {
    std::set<std::string> metrics;
    bool width = false;
    for (const auto& c : cands) {
        for (const auto& [name, v] : c.metrics)
            metrics.insert(name);
        width = width || !c.mode.empty();
    }
    std::vector<RuleField> f;
    for (const auto& m : metrics)
        f.push_back({m, RuleField::Number, {}});
    if (width) {
        f.push_back({"width", RuleField::Number, {}});
        f.push_back({"mode", RuleField::Text, {"squeeze", "expand"}});
    }
    for (const char* n : {"id", "views", "free_approaches", "reviewed"})
        f.push_back({n, RuleField::Number, {}});
    f.push_back({"status", RuleField::Text, {"kept", "pruned"}});
    return f;
}

namespace {

/// A live candidate as a rule sees it (the fields of liveFields, in their order).
struct LiveRow : RuleRow {
    const GraspCandidate* c = nullptr;
    const std::vector<RuleField>* fields = nullptr;
    int views = 0;
    ReviewState state = 0;
    double number(int i) const override {
        const std::string& n = (*fields)[std::size_t(i)].name;
        if (n == "width")
            return c->mode.empty() ? NAN : c->width;
        if (n == "id")
            return double(c->id);
        if (n == "views")
            return views;
        if (n == "free_approaches")
            return double(c->freeApproaches.size());
        if (n == "reviewed")
            return (state & kReviewReviewed) ? 1 : 0;
        const auto it = c->metrics.find(n);
        return it == c->metrics.end() ? NAN : it->second;
    }
    std::string_view text(int i) const override {
        const std::string& n = (*fields)[std::size_t(i)].name;
        if (n == "mode")
            return c->mode;
        if (n == "status")
            return (state & kReviewPruned) ? "pruned" : "kept";
        return {};
    }
};

} // namespace

std::vector<long long> ReviewSession::liveMatches(const std::string& objectId,
                                                  const std::vector<GraspCandidate>& cands,
                                                  const std::vector<int>& views,
                                                  const ReviewRule& rule) const {
    // The rule was parsed against liveFields of these candidates: field indices are theirs.
    const std::vector<RuleField> fields = liveFields(cands);
    std::vector<long long> out;
    LiveRow row;
    row.fields = &fields;
    for (std::size_t i = 0; i < cands.size(); ++i) {
        row.c = &cands[i];
        row.views = i < views.size() ? views[i] : 0;
        row.state = state(objectId, cands[i].id);
        if (!(row.state & kReviewPruned) && rule.matches(row))
            out.push_back((long long)cands[i].id);
    }
    return out;
}

int ReviewSession::pruneMatched(const std::string& objectId, const std::vector<long long>& ids,
                                const std::string& rule) {
    std::vector<LiveChange> changes;
    for (long long id : ids) {
        const ReviewState s = state(objectId, id);
        if (!(s & kReviewPruned))
            changes.push_back({objectId, id, s, ReviewState(s | kReviewPruned)});
    }
    return pushLive("Prune where " + rule + " (" + plural(changes.size()) + ")",
                    std::move(changes));
}

QString ReviewSession::progressText(const std::string& objectId, long long total) const {
    long long reviewed = 0, pruned = 0;
    if (dataset_) {
        const int o = dataset_->findObject(objectId);
        if (o >= 0) {
            const ReviewCounts c = dataset_->counts(o);
            reviewed = c.reviewed;
            pruned = c.pruned;
            total = c.candidates;
        }
    } else if (const auto it = live_.find(objectId); it != live_.end()) {
        for (const auto& [id, s] : it->second) {
            reviewed += (s & kReviewReviewed) ? 1 : 0;
            pruned += (s & kReviewPruned) ? 1 : 0;
        }
    }
    return tr("%1 of %2 reviewed, %3 pruned").arg(reviewed).arg(total).arg(pruned);
}

bool ReviewSession::modified() const {
    return dataset_ ? dataset_->modified() : !undo_->isClean();
}

bool ReviewSession::save(QString* error) {
    if (!dataset_)
        return false;
    try {
        ReviewSaveOptions so;
        so.tool = "graspforge inspector";
        dataset_->save(so);
    } catch (const std::exception& e) {
        if (error)
            *error = QString::fromStdString(e.what());
        return false;
    }
    undo_->setClean();
    emit statesChanged();
    return true;
}

} // namespace gf::ui
