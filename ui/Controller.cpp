#include "ui/Controller.h"

#include "core/common/Error.h"
#include "core/options/Options.h"
#include "ui/BackgroundWork.h"

#include <QtConcurrent/QtConcurrent>

#include <algorithm>

namespace gf::ui {

namespace {
/// Views rendered per object in the inspector (the exporter renders all): bounds memory and
/// time when render.views is large; the table's "views" column then counts these.
constexpr int kMaxGuiViews = 50;
} // namespace

Controller::Controller(const Config& cfg, QObject* parent) : QObject(parent), cfg_(cfg) {
    pool_.setMaxThreadCount(1); // one job at a time touches the sessions
    debounce_.setSingleShot(true);
    debounce_.setInterval(100);
    connect(&debounce_, &QTimer::timeout, this, [this] {
        if (pending_) {
            pending_ = false;
            launch();
            debounce_.start(); // keep coalescing while changes keep coming
        }
    });
    clock_.start();
    lastProgressNs_ = std::make_shared<std::atomic<qint64>>(0);
}

Controller::~Controller() {
    if (cancel_)
        cancel_->store(true);
    pool_.waitForDone();
}

void Controller::setConfig(const Config& cfg) {
    cfg_ = cfg;
    changeNs_ = clock_.nsecsElapsed();
    // Cancel the running job right away: its result is already stale.
    if (cancel_)
        cancel_->store(true);
    ++generation_;
    if (debounce_.isActive()) {
        pending_ = true;
        return;
    }
    pending_ = false;
    launch();
    debounce_.start();
}

void Controller::recomputeNow() {
    debounce_.stop();
    pending_ = false;
    launch();
}

void Controller::addObjects(const std::vector<ObjectSource>& objects) {
    for (const auto& src : objects) {
        ObjectState st;
        st.source = src;
        st.session = std::make_shared<ObjectSession>(src);
        st.session->setKeepRejected(true);
        objects_.push_back(std::move(st));
    }
    if (current_ < 0 && !objects_.empty())
        current_ = int(objects_.size()) - int(objects.size());
    emit objectsChanged();
    emit currentChanged(current_);
    recomputeNow();
}

void Controller::setFrozenObjects(std::vector<ObjectState> objects, const Config& cfg) {
    cancel();
    ++generation_; // results of a running job are dropped
    cfg_ = cfg;
    objects_ = std::move(objects);
    for (auto& o : objects_)
        o.frozen = true;
    current_ = objects_.empty() ? -1 : 0;
    emit objectsChanged();
    emit currentChanged(current_);
}

void Controller::updateObject(int index, const std::function<void(ObjectState&)>& fn) {
    if (index < 0 || index >= objectCount())
        return;
    fn(objects_[std::size_t(index)]);
    emit objectUpdated(index);
    emit viewsUpdated(index);
}

void Controller::removeObject(int index) {
    if (index < 0 || index >= objectCount())
        return;
    objects_.erase(objects_.begin() + index);
    if (current_ >= objectCount())
        current_ = objectCount() - 1;
    emit objectsChanged();
    emit currentChanged(current_);
    recomputeNow();
}

std::vector<ObjectSource> Controller::sources() const {
    std::vector<ObjectSource> out;
    for (const auto& o : objects_)
        out.push_back(o.source);
    return out;
}

void Controller::setCurrent(int index) {
    if (index == current_ || index < 0 || index >= objectCount())
        return;
    current_ = index;
    emit currentChanged(current_);
    recomputeNow(); // cached stages return at once; renders the views of the new current object
}

void Controller::cancel() {
    debounce_.stop();
    pending_ = false;
    if (cancel_)
        cancel_->store(true);
}

double Controller::msSinceChange() const {
    return (clock_.nsecsElapsed() - changeNs_) / 1e6;
}
double Controller::msSinceLaunch() const {
    return (clock_.nsecsElapsed() - launchNs_) / 1e6;
}

void Controller::post(std::function<void()> fn) {
    QMetaObject::invokeMethod(this, std::move(fn), Qt::QueuedConnection);
}

void Controller::launch() {
    if (cancel_)
        cancel_->store(true);
    Job job;
    job.generation = ++generation_;
    job.cfg = cfg_;
    job.current = current_;
    job.cancel = std::make_shared<std::atomic<bool>>(false);
    cancel_ = job.cancel;
    const std::string prepHash = configHash(cfg_, Stage::Prepare);
    auto add = [&](int i) {
        const ObjectState& o = objects_[std::size_t(i)];
        if (o.frozen)
            return; // read from a dataset: nothing to compute
        if (!o.failedHash.empty() && o.failedHash == prepHash)
            return; // failed under these options already; retry only when they change
        job.order.emplace_back(i, o.session);
    };
    if (current_ >= 0)
        add(current_);
    for (int i = 0; i < objectCount(); ++i)
        if (i != current_)
            add(i);
    // Views of objects computed under an older config are stale.
    for (auto& o : objects_) {
        if (o.frozen)
            continue;
        o.views.clear();
        o.visibleViews.clear();
    }
    launchNs_ = clock_.nsecsElapsed();
    if (running_++ == 0)
        emit busyChanged(true);
    (void)QtConcurrent::run(&pool_, [this, job] { runJob(job); });
}

void Controller::runJob(const Job& job) {
    runAsBackground();
    TaskContext task;
    task.cancelFlag = job.cancel.get();
    auto lastNs = lastProgressNs_;
    QElapsedTimer* clock = &clock_;
    task.onProgress = [this, lastNs, clock](double f) {
        const qint64 now = clock->nsecsElapsed();
        // At most 4 updates per second: with the 3D view in the window, every repaint of the
        // progress bar composites the whole window through OpenGL (on a software rasterizer
        // that cost the GUI thread ~20 ms each, 20 times per second).
        if (now - lastNs->load() < 250'000'000)
            return;
        lastNs->store(now);
        post([this, f] { emit progress(f); });
    };
    const long long gen = job.generation;
    // Find the object of a session on the GUI thread (indices shift when objects are removed).
    auto withObject = [this, gen](const std::shared_ptr<ObjectSession>& s,
                                  std::function<void(int, ObjectState&)> fn) {
        post([this, gen, s, fn] {
            if (gen != generation_)
                return; // a newer change superseded this job
            for (int i = 0; i < objectCount(); ++i)
                if (objects_[std::size_t(i)].session == s) {
                    fn(i, objects_[std::size_t(i)]);
                    return;
                }
        });
    };
    bool cancelled = false;
    // The current object's evaluated selection, when it was computed (its views follow).
    std::shared_ptr<const SelectionResult> currentSelection;
    // An error of one object is shown once per object and logged; the others go on.
    auto reportError = [&](const std::shared_ptr<ObjectSession>& s, const QString& msg,
                           bool objectFailed) {
        const std::string hash = configHash(job.cfg, Stage::Prepare);
        withObject(s, [this, msg, hash, objectFailed](int i, ObjectState& o) {
            if (objectFailed) {
                o.error = msg;
                o.failedHash = hash;
                o.prepared.reset();
                o.samples.reset();
                o.selection.reset();
                o.poses.clear();
                emit objectUpdated(i);
            }
            // A box once per failed object, and once per new message otherwise (the same
            // failure comes back with every recompute).
            bool show = false;
            if (objectFailed) {
                show = !o.errorShown;
                o.errorShown = true;
            } else {
                show = o.viewError != msg;
                o.viewError = msg;
            }
            if (show)
                emit errorRaised(i, msg);
            emit logMessage(QStringLiteral("error: ") + msg);
        });
    };
    try {
        for (const auto& [index, s] : job.order) {
            task.checkCancel();
            try {
                auto prep = s->prepared(job.cfg, task);
                auto samp = s->samples(job.cfg, task);
                auto publish = [&](std::shared_ptr<const SelectionResult> sel) {
                    auto poses = s->cameraPoses(job.cfg, task);
                    auto collision = s->cachedCollisionModel(job.cfg);
                    const std::string collisionHash = configHash(job.cfg, Stage::Collision);
                    const ObjectSession::Timing timing = s->timing;
                    withObject(s, [this, prep, samp, sel, poses, timing, collision,
                                   collisionHash](int i, ObjectState& o) {
                        o.prepared = prep;
                        o.samples = samp;
                        o.selection = sel;
                        o.collision = collision;
                        o.collisionHash = collisionHash;
                        o.poses = poses;
                        o.timing = timing;
                        o.error.clear();
                        o.failedHash.clear();
                        emit objectUpdated(i);
                    });
                };
                // The current object shows its filtered candidates at once; metric colours
                // follow when the (slower) metrics are done.
                if (index == job.current)
                    publish(s->filtered(job.cfg, task));
                auto sel = s->selection(job.cfg, task);
                publish(sel);
                if (index == job.current)
                    currentSelection = sel;
            } catch (const Error& e) {
                reportError(s, QString::fromStdString(e.what()), true);
            }
        }
        // The depth views of the current object (for the depth panel and the table's
        // visible-in-N-views column).
        if (currentSelection) {
            const auto& s = job.order.front().second;
            const int n = std::min(job.cfg.render.views, kMaxGuiViews);
            try {
                std::vector<int> counts(currentSelection->candidates.size(), 0);
                for (int v = 0; v < n; ++v) {
                    auto vr = s->view(job.cfg, v, task);
                    for (const auto& g : vr->grasps)
                        if (g.index >= 0 && std::size_t(g.index) < counts.size())
                            ++counts[std::size_t(g.index)];
                    withObject(s, [this, v, vr](int i, ObjectState& o) {
                        o.views[v] = vr;
                        emit viewsUpdated(i);
                    });
                }
                withObject(s, [this, counts](int i, ObjectState& o) {
                    o.visibleViews = counts;
                    emit viewsUpdated(i);
                });
            } catch (const Error& e) {
                // The candidates stand; the depth views could not be made.
                reportError(s,
                            QStringLiteral("%1: depth views: %2")
                                .arg(QString::fromStdString(s->source().name),
                                     QString::fromStdString(e.what())),
                            false);
            }
        }
    } catch (const Cancelled&) {
        cancelled = true;
    } catch (const std::exception& e) {
        // Not an input error (those are gf::Error, per object, above): a bug or out of memory.
        // Say it; the results shown so far stay.
        const QString msg = QStringLiteral("computation failed: %1").arg(e.what());
        post([this, msg] {
            emit errorRaised(-1, msg);
            emit logMessage(QStringLiteral("error: ") + msg);
        });
    }
    post([this, cancelled] {
        if (cancelled) {
            ++cancelledJobs_;
            emit logMessage(QStringLiteral("computation cancelled"));
        }
        if (--running_ == 0)
            emit busyChanged(false);
    });
}

} // namespace gf::ui
