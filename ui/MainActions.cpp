#include "ui/MainActions.h"

#include "core/metrics/Metric.h"

#include <QAction>
#include <QComboBox>
#include <QDockWidget>
#include <QLabel>
#include <QMainWindow>
#include <QMenu>
#include <QMenuBar>
#include <QToolBar>
#include <QUndoStack>

namespace gf::ui {

namespace {

QAction* makeAction(QObject* parent, const QString& text, const QKeySequence& key = {},
                    const QString& tip = {}) {
    auto* a = new QAction(text, parent);
    if (!key.isEmpty())
        a->setShortcut(key);
    if (!tip.isEmpty())
        a->setToolTip(tip);
    return a;
}

QAction* makeToggle(QObject* parent, const QString& text, bool on, const QString& tip) {
    QAction* a = makeAction(parent, text, {}, tip);
    a->setCheckable(true);
    a->setChecked(on);
    return a;
}

} // namespace

MainActions::MainActions(QMainWindow* window) : QObject(window), window_(window) {
    open = makeAction(this, tr("&Open meshes…"), QKeySequence::Open);
    openFolder = makeAction(this, tr("Open &folder…"), QKeySequence("Ctrl+Shift+O"));
    openDataset =
        makeAction(this, tr("Open &dataset for review…"), QKeySequence("Ctrl+Alt+O"),
                   tr("Open an export (its folder or dataset.json) to review its labels"));
    openDataset->setObjectName("openDataset");
    locateMeshes =
        makeAction(this, tr("&Locate meshes…"), {},
                   tr("Name a folder to look for the dataset's meshes that were not found "
                      "(by file name and relative path; each checked against its SHA-256)"));
    locateMeshes->setObjectName("locateMeshes");
    locateMeshes->setEnabled(false); // while a dataset is open
    closeObject = makeAction(this, tr("Close object"), QKeySequence("Ctrl+W"));
    saveReview = makeAction(this, tr("&Save review"), QKeySequence::Save,
                            tr("Write the statuses and reviewed flags into the dataset (Ctrl+S)"));
    saveReview->setObjectName("saveReview");
    loadConfig = makeAction(this, tr("&Load config…"), QKeySequence("Ctrl+L"));
    saveConfig = makeAction(this, tr("Save &config…"), QKeySequence("Ctrl+Alt+S"));
    prune = makeAction(this, tr("&Prune selected"), QKeySequence::Delete,
                       tr("Prune the selected candidates (Delete); they keep their records"));
    prune->setObjectName("pruneSelected");
    keep = makeAction(this, tr("&Keep selected"), QKeySequence("K"),
                      tr("Keep the selected candidates (K)"));
    keep->setObjectName("keepSelected");
    markReviewed = makeAction(this, tr("&Mark reviewed"), QKeySequence("M"),
                              tr("Mark the selected candidates reviewed, or unmark them (M)"));
    markReviewed->setObjectName("markReviewed");
    nextCandidate = makeAction(this, tr("&Next candidate"), QKeySequence("N"),
                               tr("Select the next candidate in the table's order and frame it"));
    nextCandidate->setObjectName("nextCandidate");
    previousCandidate = makeAction(this, tr("Pre&vious candidate"), QKeySequence("P"));
    previousCandidate->setObjectName("previousCandidate");
    pruneWhere = makeAction(this, tr("Prune &where…"), QKeySequence("Ctrl+Shift+P"),
                            tr("Prune the candidates a rule on metrics and fields matches"));
    pruneWhere->setObjectName("pruneWhere");
    hidePruned = makeToggle(this, tr("Hide pruned"), false,
                            tr("Hide pruned candidates in the 3D and depth views (H)"));
    hidePruned->setShortcut(QKeySequence("H"));
    hidePruned->setObjectName("hidePruned");
    exportDataset = makeAction(this, tr("&Export dataset…"), QKeySequence("Ctrl+E"));
    screenshot3d = makeAction(this, tr("Screenshot of the 3D view…"), QKeySequence("Ctrl+Shift+S"));
    screenshotDepth =
        makeAction(this, tr("Screenshot of the depth view…"), QKeySequence("Ctrl+Shift+D"));
    quit = makeAction(this, tr("&Quit"), QKeySequence::Quit);
    recompute = makeAction(this, tr("Recompute now"), QKeySequence("F5"));
    cancel = makeAction(this, tr("Cancel computation"), QKeySequence("Esc"));

    showSamples = makeToggle(this, tr("Samples"), true, tr("Show the sampled surface points"));
    curvature = makeToggle(this, tr("Curvature"), false, tr("Colour the samples by curvature"));
    rejected = makeToggle(this, tr("Rejected"), false,
                          tr("Show rejected pairs (parallel jaw) or samples (vacuum, three "
                             "fingers) coloured by the filter that rejected them"));
    cameras =
        makeToggle(this, tr("Cameras"), true, tr("Show the sampled camera poses as frustums"));
    resetView = makeAction(this, tr("Reset view"), QKeySequence("Ctrl+R"),
                           tr("Frame the object (R in the view, Ctrl+R)"));
    frameSelected = makeAction(this, tr("Frame selected"), QKeySequence("F"),
                               tr("Frame the selected candidate and its gripper (F)"));
    frameSelected->setObjectName("frameSelected");
    resetLayout = makeAction(this, tr("Reset window layout"));
    about = makeAction(this, tr("About GraspForge"));

    // The view toolbar.
    toolbar = window->addToolBar(tr("View"));
    toolbar->setObjectName("viewToolbar");
    toolbar->addWidget(new QLabel(tr(" Mesh ")));
    meshStyle = new QComboBox;
    meshStyle->setObjectName("meshStyle");
    meshStyle->addItems({tr("Solid"), tr("Transparent"), tr("Wireframe")});
    toolbar->addWidget(meshStyle);
    toolbar->addSeparator();
    for (QAction* a : {showSamples, curvature, rejected, cameras})
        toolbar->addAction(a);
    toolbar->addSeparator();
    toolbar->addWidget(new QLabel(tr(" Colour by ")));
    colorMetric = new QComboBox;
    colorMetric->setObjectName("colorMetric");
    colorMetric->addItem("width");
    for (const auto& m : metricRegistry())
        colorMetric->addItem(QString::fromStdString(m->info().name));
    colorMetric->setToolTip(tr("Metric colouring the candidates (colour bar) and the histogram"));
    toolbar->addWidget(colorMetric);
    toolbar->addSeparator();
    toolbar->addAction(resetView);
    toolbar->addAction(frameSelected);
}

void MainActions::buildMenus(const std::vector<QDockWidget*>& docks, const QStringList& presets,
                             QUndoStack* undoStack) {
    QMenuBar* bar = window_->menuBar();
    QMenu* file = bar->addMenu(tr("&File"));
    file->addAction(open);
    file->addAction(openFolder);
    file->addAction(openDataset);
    file->addAction(locateMeshes);
    recent = file->addMenu(tr("Open &recent"));
    file->addAction(closeObject);
    file->addSeparator();
    file->addAction(saveReview);
    file->addSeparator();
    file->addAction(loadConfig);
    file->addAction(saveConfig);
    file->addSeparator();
    file->addAction(exportDataset);
    file->addAction(screenshot3d);
    file->addAction(screenshotDepth);
    file->addSeparator();
    file->addAction(quit);

    QMenu* edit = bar->addMenu(tr("&Edit"));
    undo = undoStack->createUndoAction(this, tr("&Undo"));
    undo->setShortcuts({QKeySequence::Undo});
    undo->setObjectName("undo");
    redo = undoStack->createRedoAction(this, tr("&Redo"));
    redo->setShortcuts({QKeySequence("Ctrl+Shift+Z"), QKeySequence("Ctrl+Y")});
    redo->setObjectName("redo");
    edit->addAction(undo);
    edit->addAction(redo);

    QMenu* review = bar->addMenu(tr("&Review"));
    for (QAction* a : {prune, keep, markReviewed})
        review->addAction(a);
    review->addSeparator();
    review->addAction(nextCandidate);
    review->addAction(previousCandidate);
    review->addSeparator();
    review->addAction(pruneWhere);
    review->addAction(hidePruned);

    QMenu* compute = bar->addMenu(tr("&Compute"));
    compute->addAction(recompute);
    compute->addAction(cancel);
    QMenu* presetMenu = compute->addMenu(tr("Gripper preset"));
    for (const QString& p : presets)
        presetActions_.push_back(presetMenu->addAction(p));

    QMenu* view = bar->addMenu(tr("&View"));
    for (QDockWidget* d : docks)
        view->addAction(d->toggleViewAction());
    view->addSeparator();
    for (QAction* a : {showSamples, curvature, rejected, cameras})
        view->addAction(a);
    view->addSeparator();
    view->addAction(resetView);
    view->addAction(frameSelected);
    view->addAction(resetLayout);

    QMenu* help = bar->addMenu(tr("&Help"));
    help->addAction(about);
}

} // namespace gf::ui
