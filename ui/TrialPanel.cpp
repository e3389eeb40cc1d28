#include "ui/TrialPanel.h"

#include "core/common/Error.h"
#include "core/grippers/Gripper.h"
#include "core/options/Options.h"
#include "ui/BackgroundWork.h"
#include "ui/Scene3D.h"

#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QProgressBar>
#include <QPushButton>
#include <QSlider>
#include <QToolButton>
#include <QVBoxLayout>
#include <QtConcurrent>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace gf::ui {

namespace {

/// Replay frames are recorded at about this rate of simulated time.
constexpr double kRecordHz = 200.0;
constexpr int kTickMs = 33;

QString vecText(const Vec3& v) {
    return QStringLiteral("(%1, %2, %3)")
        .arg(v.x(), 0, 'f', 2)
        .arg(v.y(), 0, 'f', 2)
        .arg(v.z(), 0, 'f', 2);
}

QString outcomeText(const TrialOutcome& t) {
    return QStringLiteral("g %1: %2, %3 mm, %4 deg")
        .arg(vecText(t.gravity), QString::fromStdString(t.result))
        .arg(1000 * t.translation, 0, 'f', 2)
        .arg(t.rotation, 0, 'f', 2);
}

} // namespace

TrialPanel::TrialPanel(Scene3D* scene, QWidget* parent) : QWidget(parent), scene_(scene) {
    pool_.setMaxThreadCount(1);
    auto* v = new QVBoxLayout(this);
    v->setContentsMargins(4, 4, 4, 4);
    title_ = new QLabel(tr("Select a candidate, then run its physics trials."));
    title_->setObjectName("trialTitle");
    title_->setWordWrap(true);
    v->addWidget(title_);

    auto* buttons = new QHBoxLayout;
    run_ = new QPushButton(tr("Run trials"));
    run_->setObjectName("runTrials");
    run_->setToolTip(tr("Simulate this grasp with gravity along every physics.gravity_directions "
                        "direction and record the motion for replay"));
    cancelButton_ = new QPushButton(tr("Cancel"));
    cancelButton_->setObjectName("cancelTrials");
    bar_ = new QProgressBar;
    bar_->setRange(0, 1000);
    bar_->setTextVisible(false);
    buttons->addWidget(run_);
    buttons->addWidget(cancelButton_);
    buttons->addWidget(bar_, 1);
    v->addLayout(buttons);
    phaseLabel_ = new QLabel;
    phaseLabel_->setObjectName("trialPhase");
    phaseLabel_->setWordWrap(true);
    v->addWidget(phaseLabel_);

    list_ = new QListWidget;
    list_->setObjectName("trialDirections");
    list_->setToolTip(tr("One trial per gravity direction (object frame); click to replay it"));
    v->addWidget(list_, 1);

    auto* transport = new QHBoxLayout;
    play_ = new QToolButton;
    play_->setObjectName("playTrials");
    play_->setCheckable(true);
    play_->setText(tr("Play"));
    slider_ = new QSlider(Qt::Horizontal);
    slider_->setObjectName("trialTime");
    speed_ = new QComboBox;
    speed_->setObjectName("trialSpeed");
    for (const char* s : {"0.1x", "0.25x", "0.5x", "1x", "2x"})
        speed_->addItem(s);
    speed_->setCurrentIndex(2);
    speed_->setToolTip(tr("Replay speed relative to simulated time"));
    transport->addWidget(play_);
    transport->addWidget(slider_, 1);
    transport->addWidget(speed_);
    v->addLayout(transport);
    time_ = new QLabel;
    time_->setObjectName("trialTimeLabel");
    v->addWidget(time_);

    connect(run_, &QPushButton::clicked, this, &TrialPanel::runTrials);
    connect(cancelButton_, &QPushButton::clicked, this, &TrialPanel::cancel);
    connect(play_, &QToolButton::toggled, this, &TrialPanel::setPlaying);
    connect(slider_, &QSlider::valueChanged, this, &TrialPanel::showFrame);
    connect(list_, &QListWidget::currentRowChanged, this, [this](int row) {
        for (int i = 0; i < int(timeline_.size()); ++i)
            if (timeline_[std::size_t(i)].first == row) {
                if (slider_->value() != i)
                    slider_->setValue(i);
                return;
            }
    });
    connect(&watcher_, &QFutureWatcher<Result>::finished, this, &TrialPanel::finished);
    timer_.setInterval(kTickMs);
    connect(&timer_, &QTimer::timeout, this, &TrialPanel::tick);
    progressTimer_.setInterval(100);
    connect(&progressTimer_, &QTimer::timeout, this, &TrialPanel::showProgress);
    updateButtons();
}

TrialPanel::~TrialPanel() {
    cancel();
    watcher_.waitForFinished();
}

void TrialPanel::setCandidate(std::shared_ptr<const PreparedObject> object, const GraspCandidate* c,
                              const Config& cfg, std::shared_ptr<const CollisionModel> model,
                              const std::string& modelHash) {
    if (model && object && model != model_ && modelHash == configHash(cfg, Stage::Collision)) {
        model_ = std::move(model);
        modelObject_ = object.get();
        modelHash_ = modelHash;
        modelSeconds_ = 0;
    }
    const bool same = c && candidate_ && object == object_ && c->id == candidate_->id &&
                      c->contacts == candidate_->contacts;
    cfg_ = cfg;
    if (same && !running_)
        return;
    if (running_)
        cancel();
    setPlaying(false);
    scene_->endTrialReplay();
    object_ = std::move(object);
    candidate_.reset();
    if (c)
        candidate_ = *c;
    runs_.clear();
    timeline_.clear();
    slider_->setRange(0, 0);
    list_->clear();
    time_->clear();
    if (!running_)
        phaseLabel_->clear();
    if (!candidate_) {
        title_->setText(tr("Select a candidate, then run its physics trials."));
    } else {
        title_->setText(tr("Candidate %1 (%2)")
                            .arg(candidate_->id)
                            .arg(QString::fromStdString(cfg_.gripper.type)));
        if (!candidate_->trials.empty())
            showOutcomes(candidate_->trials, tr("from the evaluation"));
    }
    updateButtons();
}

void TrialPanel::showOutcomes(const std::vector<TrialOutcome>& outcomes, const QString& origin) {
    const QSignalBlocker block(list_);
    list_->clear();
    int held = 0;
    for (const TrialOutcome& t : outcomes) {
        auto* item = new QListWidgetItem(outcomeText(t));
        item->setForeground(t.success ? QColor(20, 130, 40) : QColor(190, 30, 30));
        list_->addItem(item);
        held += t.success ? 1 : 0;
    }
    title_->setText(
        tr("Candidate %1: simulated_success %2 (%3 of %4 directions held, %5)")
            .arg(candidate_ ? candidate_->id : -1)
            .arg(outcomes.empty() ? 0.0 : double(held) / double(outcomes.size()), 0, 'f', 3)
            .arg(held)
            .arg(outcomes.size())
            .arg(origin));
}

void TrialPanel::runTrials() {
    if (!candidate_ || !object_ || running_)
        return;
    setPlaying(false);
    cancel_ = std::make_shared<std::atomic<bool>>(false);
    progress_ = std::make_shared<std::atomic<int>>(-1);
    phase_ = std::make_shared<std::atomic<int>>(0);
    directions_ = int(gravityDirections(cfg_).size());
    running_ = true;
    const std::string hash = configHash(cfg_, Stage::Collision);
    std::shared_ptr<const CollisionModel> cached =
        (model_ && modelObject_ == object_.get() && modelHash_ == hash) ? model_ : nullptr;
    if (cached) {
        phase_->store(1);
        progress_->store(0);
    }
    showProgress();
    progressTimer_.start();
    updateButtons();
    modelObject_ = object_.get();
    modelHash_ = hash;
    const Config cfg = cfg_;
    const GraspCandidate c = *candidate_;
    auto object = object_;
    auto cancel = cancel_;
    auto progress = progress_;
    auto phase = phase_;
    const int every = std::max(1, (int)std::lround(1.0 / (kRecordHz * cfg.physics.time_step)));
    frameDt_ = every * cfg.physics.time_step;
    watcher_.setFuture(QtConcurrent::run(&pool_, [=]() -> Result {
        runAsBackground();
        Result r;
        TaskContext task;
        task.cancelFlag = cancel.get();
        // Both phases report into the same per-mille counter; the GUI polls it with the phase.
        task.onProgress = [progress](double f) {
            progress->store(int(1000 * std::clamp(f, 0.0, 1.0)));
        };
        try {
            r.model = cached;
            if (!r.model) {
                const auto t0 = std::chrono::steady_clock::now();
                r.model = CollisionModel::build(object->mesh, cfg, task);
                r.modelSeconds =
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            }
            progress->store(0);
            phase->store(1);
            r.runs = gf::runTrials(c, *r.model, cfg, cfg.gripper.type, every, task);
        } catch (const Cancelled&) {
            r.cancelled = true;
        } catch (const std::exception& e) {
            r.error = QString::fromStdString(e.what());
        }
        return r;
    }));
}

void TrialPanel::cancel() {
    if (cancel_)
        cancel_->store(true);
    if (running_) {
        showProgress();
        updateButtons();
    }
}

void TrialPanel::showProgress() {
    if (!running_ || !progress_ || !phase_) {
        return;
    }
    const int p = progress_->load();
    if (cancel_ && cancel_->load()) {
        bar_->setRange(0, 0); // busy until the worker stops at its next poll
        phaseLabel_->setText(tr("Cancelling…"));
        return;
    }
    if (phase_->load() == 0) {
        // The decomposition of a scan can take a while; without a fraction from the core the
        // bar shows activity.
        const std::string& mode = cfg_.physics.collision;
        const QString what = mode == "hull"   ? tr("convex hull")
                             : mode == "hacd" ? tr("HACD convex decomposition")
                                              : tr("convex hull or HACD decomposition");
        if (p < 0) {
            bar_->setRange(0, 0);
            phaseLabel_->setText(tr("Building the collision model (%1)…").arg(what));
        } else {
            bar_->setRange(0, 1000);
            bar_->setValue(p);
            phaseLabel_->setText(
                tr("Building the collision model (%1)… %2 %").arg(what).arg(p / 10));
        }
        return;
    }
    bar_->setRange(0, 1000);
    bar_->setValue(std::max(0, p));
    const int done = int(std::lround(std::max(0, p) / 1000.0 * directions_));
    phaseLabel_->setText(tr("Trials: %1 of %2 directions done…").arg(done).arg(directions_));
}

QString TrialPanel::phaseText() const {
    return phaseLabel_->text();
}

void TrialPanel::finished() {
    running_ = false;
    progressTimer_.stop();
    Result r = watcher_.result();
    bar_->setRange(0, 1000);
    bar_->setValue(r.cancelled || !r.error.isEmpty() ? 0 : 1000);
    phaseLabel_->setText(
        r.cancelled          ? tr("Cancelled.")
        : !r.error.isEmpty() ? tr("Failed.")
        : r.modelSeconds > 0
            ? tr("Done (collision model built in %1 s).").arg(r.modelSeconds, 0, 'f', 1)
            : tr("Done."));
    if (r.model) {
        model_ = r.model;
        modelSeconds_ = r.modelSeconds;
    }
    if (r.cancelled || !r.error.isEmpty()) {
        title_->setText(r.cancelled ? tr("Trials cancelled.")
                                    : tr("Trials failed: %1").arg(r.error));
        updateButtons();
        emit trialsFinished(false);
        return;
    }
    runs_ = std::move(r.runs);
    timeline_.clear();
    std::vector<TrialOutcome> outcomes;
    for (std::size_t d = 0; d < runs_.size(); ++d) {
        outcomes.push_back(runs_[d].outcome);
        for (std::size_t f = 0; f < runs_[d].frames.size(); ++f)
            timeline_.push_back({int(d), int(f)});
    }
    showOutcomes(outcomes, tr("collision model %1, %2 piece(s)")
                               .arg(QString::fromStdString(model_->kind()))
                               .arg(model_->pieces().size()));
    {
        const QSignalBlocker block(slider_);
        slider_->setRange(0, std::max(0, int(timeline_.size()) - 1));
        slider_->setValue(0);
    }
    updateButtons();
    if (!timeline_.empty())
        showFrame(0);
    emit trialsFinished(true);
}

const TrialFrame& TrialPanel::frame(int index) const {
    const auto [d, f] = timeline_.at(std::size_t(index));
    return runs_[std::size_t(d)].frames[std::size_t(f)];
}

int TrialPanel::currentFrame() const {
    return timeline_.empty() ? -1 : slider_->value();
}

int TrialPanel::currentDirection() const {
    const int i = currentFrame();
    return i < 0 ? -1 : timeline_[std::size_t(i)].first;
}

void TrialPanel::showFrame(int index) {
    if (index < 0 || index >= int(timeline_.size()))
        return;
    if (slider_->value() != index) {
        slider_->setValue(index); // re-enters through valueChanged
        return;
    }
    const auto [d, f] = timeline_[std::size_t(index)];
    const TrialRun& run = runs_[std::size_t(d)];
    const TrialFrame& fr = run.frames[std::size_t(f)];
    const Gripper* g = findGripper(cfg_.gripper.type);
    const std::optional<SuctionCup> cup = g ? g->suctionCup(cfg_) : std::nullopt;
    scene_->showTrialFrame(fr, cfg_.gripper.type, cfg_.physics.finger_size, cup ? cup->radius : 0.0,
                           run.outcome.gravity);
    {
        const QSignalBlocker block(list_);
        list_->setCurrentRow(d);
    }
    time_->setText(tr("Direction %1 of %2, t = %3 s, %4 - %5")
                       .arg(d + 1)
                       .arg(runs_.size())
                       .arg(fr.time, 0, 'f', 3)
                       .arg(fr.gravityOn ? tr("gravity on") : tr("closing, no gravity"))
                       .arg(QString::fromStdString(run.outcome.result)));
    emit frameShown(index);
}

void TrialPanel::setPlaying(bool on) {
    on = on && !timeline_.empty();
    if (play_->isChecked() != on) {
        const QSignalBlocker block(play_);
        play_->setChecked(on);
    }
    play_->setText(on ? tr("Pause") : tr("Play"));
    if (on) {
        if (slider_->value() >= int(timeline_.size()) - 1)
            slider_->setValue(0);
        timer_.start();
    } else {
        timer_.stop();
    }
}

bool TrialPanel::playing() const {
    return timer_.isActive();
}

void TrialPanel::tick() {
    static const double speeds[] = {0.1, 0.25, 0.5, 1.0, 2.0};
    const double speed = speeds[std::clamp(speed_->currentIndex(), 0, 4)];
    const int step = std::max(1, (int)std::lround(speed * kTickMs * 1e-3 / frameDt_));
    const int next = slider_->value() + step;
    if (next >= int(timeline_.size())) {
        slider_->setValue(int(timeline_.size()) - 1);
        setPlaying(false);
        return;
    }
    slider_->setValue(next);
}

void TrialPanel::updateButtons() {
    run_->setEnabled(candidate_.has_value() && object_ && !running_);
    cancelButton_->setEnabled(running_ && !(cancel_ && cancel_->load()));
    play_->setEnabled(!timeline_.empty() && !running_);
    slider_->setEnabled(!timeline_.empty() && !running_);
}

} // namespace gf::ui
