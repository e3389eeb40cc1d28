// The inspector's main window (docs/DESIGN.md 4.2): a VTK 3D view in the centre; docks for the
// object list, the generated parameter panel, the selection funnel with a metric histogram, the
// physics trials, the candidate table, the depth view of a chosen camera and a log; a status bar
// with a progress indicator. It lays the window out and wires the Controller's results into the
// views; it computes nothing itself. The actions and menus are built by MainActions, the export
// runs in ExportRunner.
//
// An opened dataset's meshes are looked for on a worker (core/dataset/MeshLocator.h); when some
// are not found or changed, a banner over the object list says so and offers File > Locate
// meshes…: the folder picked there is searched and remembered per dataset (QSettings
// "review/meshFolders", and "review/lastMeshFolder" for datasets not seen before).
//
// The window fits a 1280 x 800 screen (its minimum size is smaller) and the dock layout is saved
// on close and restored at the next start (QSettings "window/geometry", "window/state").
#pragma once

#include "core/dataset/MeshLocator.h"
#include "core/options/Config.h"
#include "core/pipeline/BatchExporter.h"

#include <QElapsedTimer>
#include <QMainWindow>

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

class QCheckBox;
class QFrame;
class QComboBox;
class QLabel;
class QListWidget;
class QPlainTextEdit;
class QProgressBar;
class QDockWidget;

namespace gf::ui {

class Controller;
class VtkView;
class Scene3D;
class ParameterPanel;
class FunnelPanel;
class CandidateTable;
class TrialPanel;
class DepthView;
class MainActions;
class ExportRunner;
class ReviewSession;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(const Config& cfg, const std::vector<ObjectSource>& objects,
                        QWidget* parent = nullptr);
    ~MainWindow() override;

    Controller* controller() const { return controller_; }
    VtkView* view3d() const { return view3d_; }
    Scene3D* scene() const { return scene_; }
    ParameterPanel* parameters() const { return params_; }
    FunnelPanel* funnel() const { return funnel_; }
    CandidateTable* table() const { return table_; }
    TrialPanel* trialPanel() const { return trials_; }
    DepthView* depthView() const { return depth_; }
    MainActions* actions() const { return actions_; }
    ExportRunner* exportRunner() const { return export_; }
    ReviewSession* review() const { return review_; }

    /// Open an exported dataset (its folder or dataset.json) for review: its objects replace
    /// the open ones, shown as exported (no recomputation). False, with a message box, when it
    /// cannot be read.
    bool openDataset(const QString& path);
    /// The dataset under review ("" in live tuning).
    QString datasetPath() const { return datasetPath_; }
    /// Look for the dataset's meshes (those not found relative to it or as written) in `folder`
    /// too, remember it for this dataset, and show the meshes found without reopening. The
    /// search runs on a worker (meshesChecked() at its end). File > Locate meshes… asks for
    /// the folder and calls this.
    void setMeshFolder(const QString& folder);
    /// The folder searched for this dataset's meshes ("" when none).
    QString meshFolder() const { return meshDir_; }
    /// Per object of the dataset, where its mesh was found (or not), once meshesChecked().
    const std::vector<MeshLookup>& meshLookups() const { return meshes_; }
    bool meshCheckRunning() const { return meshChecking_; }
    /// What Locate meshes… asks the user for a folder with (a folder dialog by default; tests
    /// give another, since a file dialog cannot be driven). Returns "" when cancelled.
    void setFolderPicker(std::function<QString()> pick) { folderPicker_ = std::move(pick); }
    /// Prune (or keep) the candidates selected in the table: one undo step.
    void pruneSelected(bool prune);
    /// Mark the selected candidates reviewed (or unmark them when all are).
    void toggleReviewed();
    /// Select the next (+1) or previous (-1) candidate in the table's order and frame it.
    void stepCandidate(int delta);
    /// Save the review (dataset mode); false with a message box on failure.
    bool saveReview();
    /// "312 of 1000 reviewed, 41 pruned" for the current object.
    QString reviewProgress() const;
    /// The "Prune where..." dialog (modeless; null when closed).
    void openPruneWhere();

    /// Open files and folders; each path that gives nothing is reported by name (message box
    /// and log) and the others are opened.
    void openPaths(const QStringList& paths);
    /// Show errors found before the window existed (command line) in a message box and the log.
    void reportStartupErrors(const QStringList& errors);
    bool saveConfig(const QString& file);
    bool loadConfig(const QString& file);
    /// Export the current objects with the current config (the headless exporter) into `dir`,
    /// on a worker with a progress dialog; a summary box follows and exportFinished() is
    /// emitted at the end.
    void startExport(const QString& dir);
    bool exportRunning() const;
    void cancelExport();
    /// PNG of the 3D view (depth = false) or of the depth view.
    bool saveScreenshot(const QString& file, bool depth);
    void selectCandidate(CandidateId id);
    void setCamera(int index);
    /// Back to the default dock layout.
    void resetLayout();
    /// Last measured time from a parameter change to the candidates on screen (ms), and the
    /// same without the debounce interval; -1 before the first measurement.
    double lastChangeToScreenMs() const { return latencyMs_; }
    double lastLaunchToScreenMs() const { return launchLatencyMs_; }
    /// Breakdown of the last update: selection and metrics on the worker, views on the GUI.
    double lastSelectMs() const { return selectMs_; }
    double lastEvaluateMs() const { return evaluateMs_; }
    double lastViewsMs() const { return guiMs_; }

signals:
    void exportFinished(bool ok, QString message);
    /// Emitted after the scene of the current object was rebuilt and drawn.
    void currentShown();
    /// The dataset's meshes were looked for: how many were not found, and found changed.
    void meshesChecked(int missing, int changed);

protected:
    void dragEnterEvent(QDragEnterEvent* e) override;
    void dropEvent(QDropEvent* e) override;
    void closeEvent(QCloseEvent* e) override;

private:
    void buildDocks();
    void connectActions();
    void saveLayout();
    void restoreLayout();
    void refreshObjectList();
    void showCurrent();
    void showViews();
    void applyTableFilter();
    void addRecent(const QString& path);
    void updateRecentMenu();
    void showError(const QString& title, const QString& text);
    /// The current object's review key (the dataset id) and its candidates' states.
    std::string reviewKey() const;
    void reviewChanged();
    void loadDatasetObject(int index);
    /// Look for every object's mesh on a worker (with meshDir_); then show what was found.
    void checkMeshes();
    void meshesFound(std::vector<MeshLookup> found);
    void updateMeshBanner();
    void log(const QString& text);
    std::string colorMetric() const;
    /// When the shown gripper changes, colour by a metric that applies to it (the one last used
    /// with that gripper, else the first enabled one that applies).
    void adaptColorMetric(const std::string& gripper);

    Config cfg_;
    Controller* controller_ = nullptr;
    MainActions* actions_ = nullptr;
    ExportRunner* export_ = nullptr;
    ReviewSession* review_ = nullptr;
    QLabel* reviewProgress_ = nullptr;
    QString datasetPath_;
    /// Per frozen object: 0 its mesh and images not asked for, 1 loading, 2 loaded.
    std::vector<char> datasetLoading_;
    std::vector<int> datasetLoadTicket_; ///< per frozen object: the latest load (older: ignored)
    QString meshDir_;                    ///< the user's mesh folder for this dataset
    std::vector<MeshLookup> meshes_;     ///< per dataset object, after a check
    bool meshChecking_ = false;
    int meshCheckTicket_ = 0;
    std::shared_ptr<std::atomic<bool>> meshCancel_;
    std::function<QString()> folderPicker_;
    QFrame* meshBanner_ = nullptr;
    QLabel* meshBannerText_ = nullptr;
    VtkView* view3d_ = nullptr;
    Scene3D* scene_ = nullptr;
    ParameterPanel* params_ = nullptr;
    FunnelPanel* funnel_ = nullptr;
    CandidateTable* table_ = nullptr;
    TrialPanel* trials_ = nullptr;
    DepthView* depth_ = nullptr;
    QListWidget* objects_ = nullptr;
    QPlainTextEdit* log_ = nullptr;
    QProgressBar* busy_ = nullptr;
    QLabel* status_ = nullptr;
    QComboBox* camera_ = nullptr;
    QCheckBox *noisy_ = nullptr, *cloud_ = nullptr;
    std::vector<QDockWidget*> docks_;
    QByteArray defaultState_; ///< the dock layout as built (Reset window layout)
    int cameraIndex_ = 0;
    CandidateId selected_ = -1;
    const void* shownSelection_ = nullptr;
    const void* shownPrepared_ = nullptr; ///< the mesh the 3D view was given with it
    std::string shownGripper_;            ///< gripper of the shown selection
    std::map<std::string, std::string> colorMetricOfGripper_; ///< last colour metric per gripper
    // Change-to-screen latency measurement.
    bool measuring_ = false, awaitingFrame_ = false;
    double latencyMs_ = -1, launchLatencyMs_ = -1, selectMs_ = 0, evaluateMs_ = 0, guiMs_ = 0;
};

} // namespace gf::ui
