// Physics trials of the selected candidate, replayed in the 3D view (issue 4): "Run trials"
// simulates every gravity direction with recording (core/physics, on a worker thread, with
// progress and cancel), the list shows each direction's outcome, and play / pause / a time
// slider replay the recorded frames through Scene3D::showTrialFrame, one direction after
// another. Nothing is simulated on the GUI thread. Progress shows each phase (building the
// collision model, then the trials direction by direction); Cancel raises the flag the core
// polls in both phases, and the panel's destructor cancels and joins its worker.
#pragma once

#include "core/options/Config.h"
#include "core/physics/Physics.h"
#include "core/pipeline/ObjectSession.h"

#include <QFutureWatcher>
#include <QThreadPool>
#include <QTimer>
#include <QWidget>

#include <atomic>
#include <memory>
#include <optional>
#include <vector>

class QComboBox;
class QLabel;
class QListWidget;
class QProgressBar;
class QPushButton;
class QSlider;
class QToolButton;

namespace gf::ui {

class Scene3D;

class TrialPanel : public QWidget {
    Q_OBJECT
public:
    explicit TrialPanel(Scene3D* scene, QWidget* parent = nullptr);
    ~TrialPanel() override;

    /// The candidate the panel works on (null clears). Ends a running replay when it changes.
    /// `model` is the object's collision model when the evaluation already built one, built
    /// under the collision settings whose configHash is `modelHash`; it is reused (not rebuilt)
    /// when those match `cfg`'s.
    void setCandidate(std::shared_ptr<const PreparedObject> object, const GraspCandidate* c,
                      const Config& cfg, std::shared_ptr<const CollisionModel> model = nullptr,
                      const std::string& modelHash = {});

    /// Start the trials of the current candidate (the "Run trials" button).
    void runTrials();
    void cancel();
    void setPlaying(bool on);
    bool playing() const;
    /// Show frame `index` of the whole replay (all directions back to back).
    void showFrame(int index);

    bool running() const { return running_; }
    /// The phase line under the buttons ("Building the collision model…", "Trials: 2 of 6
    /// directions…", "Cancelling…").
    QString phaseText() const;
    int frameCount() const { return int(timeline_.size()); }
    int currentFrame() const;
    /// Direction of the shown frame, or -1.
    int currentDirection() const;
    const std::vector<TrialRun>& runs() const { return runs_; }
    /// The frame shown at `index` of the timeline.
    const TrialFrame& frame(int index) const;
    /// Seconds the last collision model took (0 when served from the panel's cache).
    double lastModelSeconds() const { return modelSeconds_; }

signals:
    void trialsFinished(bool ok);
    void frameShown(int index);

private:
    struct Result {
        std::vector<TrialRun> runs;
        std::shared_ptr<const CollisionModel> model;
        double modelSeconds = 0;
        QString error;
        bool cancelled = false;
    };
    void finished();
    void tick();
    void updateButtons();
    void showOutcomes(const std::vector<TrialOutcome>& outcomes, const QString& origin);

    Scene3D* scene_;
    std::shared_ptr<const PreparedObject> object_;
    std::optional<GraspCandidate> candidate_;
    Config cfg_;
    std::vector<TrialRun> runs_;
    std::vector<std::pair<int, int>> timeline_; ///< (direction, frame) per slider position
    std::shared_ptr<const CollisionModel> model_;
    const void* modelObject_ = nullptr;
    std::string modelHash_;
    double modelSeconds_ = 0;
    bool running_ = false;
    std::shared_ptr<std::atomic<bool>> cancel_;
    std::shared_ptr<std::atomic<int>> progress_; ///< per mille of the phase; -1 unknown
    std::shared_ptr<std::atomic<int>> phase_;    ///< 0 collision model, 1 trials
    int directions_ = 0;
    void showProgress();
    QThreadPool pool_;
    QFutureWatcher<Result> watcher_;
    QTimer timer_, progressTimer_;
    double frameDt_ = 0.01;

    QLabel* title_;
    QPushButton* run_;
    QPushButton* cancelButton_;
    QProgressBar* bar_;
    QLabel* phaseLabel_;
    QListWidget* list_;
    QToolButton* play_;
    QSlider* slider_;
    QComboBox* speed_;
    QLabel* time_;
};

} // namespace gf::ui
