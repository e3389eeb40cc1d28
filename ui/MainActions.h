// The inspector's actions with their shortcuts, the menus and the view toolbar. This builds
// them; MainWindow connects them to what they do.
//   File: Ctrl+O open meshes, Ctrl+Shift+O open folder, Ctrl+Alt+O open dataset, locate the
//         dataset's meshes in a folder, recent,
//         Ctrl+W close object, Ctrl+S save the review, Ctrl+L / Ctrl+Alt+S load / save config,
//         Ctrl+E export, Ctrl+Shift+S / Ctrl+Shift+D screenshots, Ctrl+Q quit.
//   Edit: Ctrl+Z undo, Ctrl+Shift+Z (or Ctrl+Y) redo.
//   Review: Delete prune, K keep, M mark reviewed, N / P next / previous candidate (by the
//         table's sort; the view frames it), Ctrl+Shift+P prune where..., H hide pruned.
//   Compute: F5 recompute, Esc cancel, gripper presets.
//   View: the docks, samples / curvature / rejected / cameras, R (in the view) or Ctrl+R reset
//         the view, F frame the selection, reset the window layout.
#pragma once

#include <QObject>
#include <QStringList>

#include <vector>

class QAction;
class QComboBox;
class QDockWidget;
class QMainWindow;
class QMenu;
class QToolBar;
class QUndoStack;

namespace gf::ui {

class MainActions : public QObject {
    Q_OBJECT
public:
    /// Creates the actions and the view toolbar of `window`.
    explicit MainActions(QMainWindow* window);

    /// The menu bar: File, Edit (undo and redo of `undo`), Review, Compute (with one action per
    /// preset), View (with the docks' toggles), Help.
    void buildMenus(const std::vector<QDockWidget*>& docks, const QStringList& presets,
                    QUndoStack* undo);
    /// The actions of the Compute > Gripper preset menu, in `presets` order.
    const std::vector<QAction*>& presetActions() const { return presetActions_; }

    // File
    QAction *open, *openFolder, *openDataset, *locateMeshes, *closeObject, *saveReview, *loadConfig,
        *saveConfig, *exportDataset, *screenshot3d, *screenshotDepth, *quit;
    // Edit
    QAction *undo = nullptr, *redo = nullptr;
    // Review
    QAction *prune, *keep, *markReviewed, *nextCandidate, *previousCandidate, *pruneWhere,
        *hidePruned;
    QMenu* recent = nullptr;
    // Compute
    QAction *recompute, *cancel;
    // View
    QAction *showSamples, *curvature, *rejected, *cameras, *resetView, *frameSelected, *resetLayout;
    QComboBox *meshStyle, *colorMetric;
    QToolBar* toolbar;
    // Help
    QAction* about;

private:
    QMainWindow* window_;
    std::vector<QAction*> presetActions_;
};

} // namespace gf::ui
