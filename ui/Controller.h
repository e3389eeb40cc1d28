// The inspector's controller (docs/DESIGN.md 4.2): owns one gf::ObjectSession per object and runs
// the cached pipeline on a worker thread (QtConcurrent on a one-thread pool, so a session is only
// ever touched by one thread) on a COPY of the config. Every change bumps a generation counter
// and raises the previous job's cancel flag (polled by the core through TaskContext), so a newer
// change cancels an older computation; results come back to the GUI thread as queued calls and
// results of stale generations are dropped. Nothing geometric is computed here.
#pragma once

#include "core/options/Config.h"
#include "core/pipeline/ObjectSession.h"

#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <QThreadPool>
#include <QTimer>

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <vector>

namespace gf::ui {

/// What the GUI knows about one object; immutable results shared with the worker.
struct ObjectState {
    ObjectSource source;
    std::shared_ptr<ObjectSession> session; ///< worker thread only
    std::shared_ptr<const PreparedObject> prepared;
    std::shared_ptr<const SampleSet> samples;
    std::shared_ptr<const SelectionResult> selection;
    /// The physics collision model, when the selection's metrics built one (shared, immutable).
    std::shared_ptr<const CollisionModel> collision;
    std::string collisionHash; ///< configHash of the collision settings it was built under
    std::vector<CameraPose> poses;
    /// Views of this object computed for the current config (index -> result).
    std::map<int, std::shared_ptr<const ViewResult>> views;
    /// Per kept candidate, in how many views it is visible; empty until all views are done.
    std::vector<int> visibleViews;
    ObjectSession::Timing timing;
    QString error;          ///< last error (bad mesh), empty when fine
    std::string failedHash; ///< prepare-options hash under which it failed (skip until changed)
    bool errorShown = false;
    QString viewError; ///< last depth-view error shown (shown again only when it changes)
    /// From an opened dataset: shown as read from its files, never recomputed (no session).
    bool frozen = false;
};

class Controller : public QObject {
    Q_OBJECT
public:
    explicit Controller(const Config& cfg, QObject* parent = nullptr);
    ~Controller() override;

    const Config& config() const { return cfg_; }
    /// Apply a new config. The first change after a quiet period starts at once (leading edge);
    /// changes arriving within the next ~100 ms (a dragged spin box) are coalesced into one
    /// computation when the interval ends (trailing edge).
    void setConfig(const Config& cfg);
    /// Start the computation now (no debounce).
    void recomputeNow();

    void addObjects(const std::vector<ObjectSource>& objects);
    /// Replace every object by these frozen ones (an opened dataset) and take `cfg` (its
    /// export config) without recomputing anything.
    void setFrozenObjects(std::vector<ObjectState> objects, const Config& cfg);
    /// Change object `index` on the GUI thread (e.g. a frozen object's mesh arrived); emits
    /// objectUpdated and viewsUpdated.
    void updateObject(int index, const std::function<void(ObjectState&)>& fn);
    void removeObject(int index);
    int objectCount() const { return int(objects_.size()); }
    const ObjectState& object(int i) const { return objects_[std::size_t(i)]; }
    std::vector<ObjectSource> sources() const;

    int current() const { return current_; }
    void setCurrent(int index);

    bool busy() const { return running_ > 0; }
    long long generation() const { return generation_; }
    /// Cancel the running computation (the results so far stay).
    void cancel();
    /// Number of jobs that ended by gf::Cancelled (tests).
    int cancelledJobs() const { return cancelledJobs_; }
    /// Debounce interval (ms).
    void setDebounce(int ms) { debounce_.setInterval(ms); }

    /// Milliseconds since the last config change (for the change-to-screen latency).
    double msSinceChange() const;
    double msSinceLaunch() const;

signals:
    void busyChanged(bool busy);
    /// An object's stage results (prepared/samples/selection/poses) changed.
    void objectUpdated(int index);
    /// A view of an object became available (or visibility counts changed).
    void viewsUpdated(int index);
    void objectsChanged();
    void currentChanged(int index);
    /// An error to show the user: object `index` failed (its mesh), its depth views failed, or
    /// (index -1) the computation failed as a whole. Also logged.
    void errorRaised(int index, QString message);
    void logMessage(QString message);
    void progress(double fraction);

private:
    struct Job {
        long long generation = 0;
        Config cfg;
        int current = -1;
        std::vector<std::pair<int, std::shared_ptr<ObjectSession>>> order; ///< current first
        std::vector<std::string> failedHashes;
        std::shared_ptr<std::atomic<bool>> cancel;
    };
    void launch();
    void runJob(const Job& job); ///< worker thread
    void post(std::function<void()> fn);

    Config cfg_;
    std::vector<ObjectState> objects_;
    int current_ = -1;
    long long generation_ = 0;
    std::shared_ptr<std::atomic<bool>> cancel_;
    QThreadPool pool_;
    QTimer debounce_;
    bool pending_ = false; ///< a change arrived during the debounce interval
    int running_ = 0;
    int cancelledJobs_ = 0;
    QElapsedTimer clock_;
    qint64 changeNs_ = 0, launchNs_ = 0;
    std::shared_ptr<std::atomic<qint64>> lastProgressNs_;
};

} // namespace gf::ui
