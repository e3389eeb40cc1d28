#include "ui/MainWindow.h"

#include "core/common/Error.h"
#include "core/geometry/RayScene.h"
#include "core/grippers/Gripper.h"
#include "core/metrics/Metric.h"
#include "core/options/Options.h"
#include "ui/CandidateTable.h"
#include "ui/Controller.h"
#include "ui/DatasetObjects.h"
#include "ui/DepthView.h"
#include "ui/ExportRunner.h"
#include "ui/FunnelPanel.h"
#include "ui/InputPaths.h"
#include "ui/MainActions.h"
#include "ui/ParameterPanel.h"
#include "ui/PruneWhereDialog.h"
#include "ui/ReviewSession.h"
#include "ui/Scene3D.h"
#include "ui/TrialPanel.h"
#include "ui/VtkView.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDateTime>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QFrame>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QMenu>
#include <QMessageBox>
#include <QMimeData>
#include <QPlainTextEdit>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QStatusBar>
#include <QUndoStack>
#include <QUndoView>
#include <QVBoxLayout>
#include <QtConcurrent>

#include <algorithm>
#include <fstream>

namespace gf::ui {

namespace {
/// Bumped when the docks change, so that an old saved layout is not applied to new docks.
constexpr int kLayoutVersion = 3;

// The mesh folder named for each dataset (by its folder's absolute path), and the last one named.
constexpr const char* kMeshFolders = "review/meshFolders";
constexpr const char* kLastMeshFolder = "review/lastMeshFolder";
constexpr int kMeshFoldersKept = 100;

QString rememberedMeshFolder(const QString& dataset) {
    QSettings s;
    const QVariantMap m = s.value(kMeshFolders).toMap();
    if (m.contains(dataset))
        return m.value(dataset).toString();
    return s.value(kLastMeshFolder).toString();
}

void rememberMeshFolder(const QString& dataset, const QString& folder) {
    QSettings s;
    QVariantMap m = s.value(kMeshFolders).toMap();
    m.insert(dataset, folder);
    while (m.size() > kMeshFoldersKept) // bounded (not by age: the settings hold no times)
        m.remove(m.firstKey() != dataset ? m.firstKey() : m.lastKey());
    s.setValue(kMeshFolders, m);
    s.setValue(kLastMeshFolder, folder);
}
} // namespace

MainWindow::MainWindow(const Config& cfg, const std::vector<ObjectSource>& objects, QWidget* parent)
    : QMainWindow(parent), cfg_(cfg) {
    setObjectName("mainWindow");
    setWindowTitle(tr("GraspForge inspector"));
    setAcceptDrops(true);
    setDockNestingEnabled(true);

    controller_ = new Controller(cfg_, this);
    export_ = new ExportRunner(this);

    view3d_ = new VtkView;
    view3d_->setObjectName("view3d");
    scene_ = new Scene3D(view3d_, this);
    setCentralWidget(view3d_);

    review_ = new ReviewSession(this);
    actions_ = new MainActions(this);
    buildDocks();
    actions_->buildMenus(docks_, params_->presetNames(), review_->undoStack());
    updateRecentMenu();

    busy_ = new QProgressBar;
    busy_->setObjectName("busy");
    busy_->setMaximumWidth(180);
    busy_->setRange(0, 100);
    busy_->setTextVisible(false);
    busy_->hide();
    status_ = new QLabel(tr("Ready"));
    status_->setObjectName("statusText");
    // Long candidate descriptions must not widen the window: the label takes what is left.
    status_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
    statusBar()->addWidget(status_, 1);
    reviewProgress_ = new QLabel;
    reviewProgress_->setObjectName("reviewProgress");
    statusBar()->addPermanentWidget(reviewProgress_);
    statusBar()->addPermanentWidget(busy_);
    connect(review_, &ReviewSession::statesChanged, this, &MainWindow::reviewChanged);
    connect(review_->undoStack(), &QUndoStack::cleanChanged, this,
            [this] { setWindowModified(review_->modified()); });

    connectActions();
    connect(controller_, &Controller::busyChanged, this, [this](bool b) {
        busy_->setVisible(b);
        busy_->setValue(0);
        if (!b)
            status_->setText(tr("Up to date"));
    });
    connect(controller_, &Controller::progress, this, [this](double f) {
        if (int(f * 100) != busy_->value()) // QProgressBar repaints at once
            busy_->setValue(int(f * 100));
    });
    connect(controller_, &Controller::objectsChanged, this, &MainWindow::refreshObjectList);
    connect(controller_, &Controller::currentChanged, this, [this](int i) {
        const QSignalBlocker b(objects_);
        objects_->setCurrentRow(i);
        selected_ = -1;
        loadDatasetObject(i);
        showCurrent();
        reviewChanged();
    });
    connect(controller_, &Controller::objectUpdated, this, [this](int i) {
        refreshObjectList();
        if (i == controller_->current()) {
            showCurrent();
            reviewChanged(); // a recompute brings candidates without the review's statuses
        }
    });
    connect(controller_, &Controller::viewsUpdated, this, [this](int i) {
        if (i == controller_->current())
            showViews();
    });
    connect(controller_, &Controller::errorRaised, this, [this](int i, const QString& msg) {
        const QString title =
            i >= 0 && i < controller_->objectCount()
                ? tr("Problem with %1")
                      .arg(QString::fromStdString(controller_->object(i).source.name))
                : tr("Computation failed");
        showError(title, msg);
    });
    connect(controller_, &Controller::logMessage, this, &MainWindow::log);
    connect(view3d_, &VtkView::clicked, this, [this](QPoint p) {
        const CandidateId id = scene_->pick(p);
        if (id >= 0)
            selectCandidate(id);
    });
    connect(view3d_, &VtkView::resetRequested, scene_, &Scene3D::resetCamera);
    connect(view3d_, &VtkView::rectSelected, this, [this](QRect r) {
        const std::vector<long long> ids = scene_->candidatesInRect(r);
        table_->selectCandidates(ids);
        status_->setText(
            tr("%n candidate(s) selected (Delete prunes, K keeps)", nullptr, int(ids.size())));
    });
    connect(view3d_, &VtkView::filesDropped, this, &MainWindow::openPaths);
    connect(view3d_, &VtkView::rendered, this, [this] {
        if (!awaitingFrame_)
            return;
        awaitingFrame_ = false;
        latencyMs_ = controller_->msSinceChange();
        launchLatencyMs_ = controller_->msSinceLaunch();
        log(tr("parameter change -> candidates on screen: %1 ms (%2 ms from the worker's start; "
               "selection %3 ms + metrics %4 ms on the worker, views rebuilt in %5 ms)")
                .arg(latencyMs_, 0, 'f', 1)
                .arg(launchLatencyMs_, 0, 'f', 1)
                .arg(selectMs_, 0, 'f', 1)
                .arg(evaluateMs_, 0, 'f', 1)
                .arg(guiMs_, 0, 'f', 1));
        emit currentShown();
    });
    connect(export_, &ExportRunner::logLine, this, &MainWindow::log);
    connect(export_, &ExportRunner::finished, this, [this](bool ok, const QString& msg) {
        status_->setText(msg);
        emit exportFinished(ok, msg);
    });

    restoreLayout();
    controller_->addObjects(objects);
    log(tr("GraspForge inspector: %1 objects").arg(objects.size()));
}

MainWindow::~MainWindow() {
    // Stop every worker before the views they report to go away: the export (its records stay
    // valid), the trials (TrialPanel joins its worker), the pipeline (Controller joins); the
    // mesh search stops at its next object and reports to no one.
    if (meshCancel_)
        meshCancel_->store(true);
    export_->cancel();
    trials_->cancel();
    controller_->cancel();
}

void MainWindow::connectActions() {
    MainActions* a = actions_;
    connect(a->open, &QAction::triggered, this, [this] {
        const QStringList f = QFileDialog::getOpenFileNames(
            this, tr("Open meshes"), {},
            tr("Meshes (*.obj *.stl *.ply *.off *.gltf *.glb *.dae *.fbx *.3ds);;All files (*)"));
        if (!f.isEmpty())
            openPaths(f);
    });
    connect(a->openFolder, &QAction::triggered, this, [this] {
        const QString d = QFileDialog::getExistingDirectory(this, tr("Open a folder of meshes"));
        if (!d.isEmpty())
            openPaths({d});
    });
    connect(a->openDataset, &QAction::triggered, this, [this] {
        const QString f =
            QFileDialog::getOpenFileName(this, tr("Open dataset for review"), {},
                                         tr("Dataset manifest (dataset.json);;All files (*)"));
        if (!f.isEmpty())
            openDataset(f);
    });
    connect(a->locateMeshes, &QAction::triggered, this, [this] {
        const QString d = folderPicker_
                              ? folderPicker_()
                              : QFileDialog::getExistingDirectory(
                                    this, tr("Folder holding the dataset's meshes"), meshDir_);
        if (!d.isEmpty())
            setMeshFolder(d);
    });
    connect(a->closeObject, &QAction::triggered, this, [this] {
        const int cur = controller_->current();
        // The review finds a dataset's objects by their place in it, which is their place in the
        // window: closing one would shift every later one onto another object's labels.
        if (cur >= 0 && controller_->object(cur).frozen) {
            status_->setText(tr("The objects of a dataset under review stay open together; open "
                                "another dataset or meshes to leave it"));
            return;
        }
        controller_->removeObject(cur);
    });
    connect(a->saveReview, &QAction::triggered, this, &MainWindow::saveReview);
    connect(a->prune, &QAction::triggered, this, [this] { pruneSelected(true); });
    connect(a->keep, &QAction::triggered, this, [this] { pruneSelected(false); });
    connect(a->markReviewed, &QAction::triggered, this, &MainWindow::toggleReviewed);
    connect(a->nextCandidate, &QAction::triggered, this, [this] { stepCandidate(1); });
    connect(a->previousCandidate, &QAction::triggered, this, [this] { stepCandidate(-1); });
    connect(a->pruneWhere, &QAction::triggered, this, &MainWindow::openPruneWhere);
    connect(a->hidePruned, &QAction::toggled, scene_, &Scene3D::setHidePruned);
    connect(a->loadConfig, &QAction::triggered, this, [this] {
        const QString f = QFileDialog::getOpenFileName(this, tr("Load config"), {},
                                                       tr("Config (*.json);;All files (*)"));
        if (!f.isEmpty())
            loadConfig(f);
    });
    connect(a->saveConfig, &QAction::triggered, this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, tr("Save config"), "graspforge.json",
                                                       tr("Config (*.json)"));
        if (!f.isEmpty())
            saveConfig(f);
    });
    connect(a->exportDataset, &QAction::triggered, this, [this] {
        const QString d = QFileDialog::getExistingDirectory(this, tr("Export into folder"));
        if (!d.isEmpty())
            startExport(d);
    });
    connect(a->screenshot3d, &QAction::triggered, this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, tr("Save screenshot"),
                                                       "graspforge-3d.png", tr("PNG (*.png)"));
        if (!f.isEmpty())
            saveScreenshot(f, false);
    });
    connect(a->screenshotDepth, &QAction::triggered, this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, tr("Save screenshot"),
                                                       "graspforge-depth.png", tr("PNG (*.png)"));
        if (!f.isEmpty())
            saveScreenshot(f, true);
    });
    connect(a->quit, &QAction::triggered, this, &QWidget::close);
    connect(a->recompute, &QAction::triggered, this, [this] { controller_->recomputeNow(); });
    connect(a->cancel, &QAction::triggered, this, [this] { controller_->cancel(); });
    const QStringList presets = params_->presetNames();
    for (std::size_t i = 0; i < a->presetActions().size(); ++i) {
        const QString p = presets[int(i)];
        connect(a->presetActions()[i], &QAction::triggered, this,
                [this, p] { params_->applyPreset(p); });
    }

    connect(a->meshStyle, &QComboBox::currentIndexChanged, this,
            [this](int i) { scene_->setMeshStyle(Scene3D::MeshStyle(i)); });
    // Transparent by default: the segments joining the contacts run through the object.
    a->meshStyle->setCurrentIndex(int(Scene3D::MeshStyle::Transparent));
    connect(a->showSamples, &QAction::toggled, scene_, &Scene3D::setShowSamples);
    connect(a->curvature, &QAction::toggled, scene_, &Scene3D::setColorSamplesByCurvature);
    connect(a->rejected, &QAction::toggled, scene_, &Scene3D::setShowRejected);
    connect(a->cameras, &QAction::toggled, scene_, &Scene3D::setShowCameras);
    a->colorMetric->setCurrentText("epsilon");
    connect(a->colorMetric, &QComboBox::currentTextChanged, this, [this] {
        if (!shownGripper_.empty())
            colorMetricOfGripper_[shownGripper_] = colorMetric();
        scene_->setColorMetric(colorMetric());
        shownSelection_ = nullptr;
        showCurrent();
    });
    scene_->setColorMetric(colorMetric());
    connect(a->resetView, &QAction::triggered, scene_, &Scene3D::resetCamera);
    connect(a->frameSelected, &QAction::triggered, scene_, &Scene3D::frameSelected);
    connect(a->resetLayout, &QAction::triggered, this, &MainWindow::resetLayout);
    connect(a->about, &QAction::triggered, this, [this] {
        QMessageBox::about(
            this, tr("About GraspForge"),
            tr("GraspForge inspector: tune sampling, gripper and metric parameters "
               "live, then export the same dataset as <tt>graspforge --headless</tt>."));
    });
}

void MainWindow::buildDocks() {
    auto dock = [this](const QString& title, const QString& name, QWidget* w,
                       Qt::DockWidgetArea a) {
        auto* d = new QDockWidget(title, this);
        d->setObjectName(name);
        d->setWidget(w);
        addDockWidget(a, d);
        docks_.push_back(d);
        return d;
    };
    objects_ = new QListWidget;
    objects_->setObjectName("objectList");
    connect(objects_, &QListWidget::currentRowChanged, this, [this](int r) {
        if (r >= 0)
            controller_->setCurrent(r);
    });
    // Over the list, while some of an opened dataset's meshes are not found: what and a way out.
    meshBanner_ = new QFrame;
    meshBanner_->setObjectName("meshBanner");
    meshBanner_->setFrameShape(QFrame::StyledPanel);
    meshBanner_->setStyleSheet("#meshBanner { background: #fff3cd; border: 1px solid #e0b84c; }"
                               "#meshBanner QLabel { color: #4a3b00; }");
    auto* bl = new QVBoxLayout(meshBanner_);
    bl->setContentsMargins(6, 4, 6, 4);
    meshBannerText_ = new QLabel;
    meshBannerText_->setObjectName("meshBannerText");
    meshBannerText_->setWordWrap(true);
    bl->addWidget(meshBannerText_);
    auto* locate = new QPushButton(tr("Locate meshes…"));
    locate->setObjectName("meshBannerLocate");
    connect(locate, &QPushButton::clicked, this, [this] { actions_->locateMeshes->trigger(); });
    bl->addWidget(locate, 0, Qt::AlignLeft);
    meshBanner_->hide();
    auto* objectsPanel = new QWidget;
    auto* ol = new QVBoxLayout(objectsPanel);
    ol->setContentsMargins(0, 0, 0, 0);
    ol->setSpacing(2);
    ol->addWidget(meshBanner_);
    ol->addWidget(objects_, 1);
    auto* dObjects = dock(tr("Objects"), "objectsDock", objectsPanel, Qt::LeftDockWidgetArea);

    params_ = new ParameterPanel(cfg_);
    params_->setObjectName("parameterPanel");
    connect(params_, &ParameterPanel::configEdited, this, [this](const Config& c) {
        cfg_ = c;
        measuring_ = true;
        controller_->setConfig(c);
        status_->setText(tr("Recomputing…"));
    });
    connect(params_, &ParameterPanel::message, this, &MainWindow::log);
    auto* dParams = dock(tr("Parameters"), "parametersDock", params_, Qt::LeftDockWidgetArea);

    funnel_ = new FunnelPanel;
    funnel_->setObjectName("funnelPanel");
    auto* dFunnel = dock(tr("Selection funnel"), "funnelDock", funnel_, Qt::RightDockWidgetArea);

    trials_ = new TrialPanel(scene_);
    trials_->setObjectName("trialPanel");
    auto* dTrials = dock(tr("Physics trials"), "trialsDock", trials_, Qt::RightDockWidgetArea);

    table_ = new CandidateTable;
    table_->setObjectName("candidatePanel");
    connect(table_, &CandidateTable::candidateSelected, this, &MainWindow::selectCandidate);
    connect(table_, &CandidateTable::shownChanged, this, &MainWindow::applyTableFilter);
    auto* dTable = dock(tr("Candidates"), "candidatesDock", table_, Qt::RightDockWidgetArea);

    auto* depthPanel = new QWidget;
    auto* dl = new QVBoxLayout(depthPanel);
    dl->setContentsMargins(4, 4, 4, 4);
    auto* row = new QHBoxLayout;
    row->addWidget(new QLabel(tr("Camera")));
    camera_ = new QComboBox;
    camera_->setObjectName("cameraChoice");
    camera_->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
    camera_->setMinimumContentsLength(12);
    connect(camera_, &QComboBox::currentIndexChanged, this, [this](int i) {
        if (i >= 0)
            setCamera(i);
    });
    row->addWidget(camera_, 1);
    noisy_ = new QCheckBox(tr("Noisy"));
    noisy_->setObjectName("depthNoisy");
    noisy_->setChecked(true);
    noisy_->setToolTip(tr("Show the depth with render.noise applied (off: clean depth)"));
    connect(noisy_, &QCheckBox::toggled, this, [this](bool on) {
        depth_->setNoisy(on);
        if (cloud_->isChecked())
            scene_->setPointCloud(depth_->view(), cfg_, on);
    });
    row->addWidget(noisy_);
    cloud_ = new QCheckBox(tr("Cloud in 3D"));
    cloud_->setObjectName("depthCloud");
    cloud_->setToolTip(tr("Show this view's point cloud in the 3D view"));
    connect(cloud_, &QCheckBox::toggled, this, [this](bool on) {
        scene_->setPointCloud(on ? depth_->view() : nullptr, cfg_, noisy_->isChecked());
    });
    row->addWidget(cloud_);
    dl->addLayout(row);
    depth_ = new DepthView;
    connect(depth_, &DepthView::candidateClicked, this, &MainWindow::selectCandidate);
    connect(actions_->hidePruned, &QAction::toggled, depth_, &DepthView::setHidePruned);
    connect(depth_, &DepthView::candidatesSelected, this, [this](std::vector<CandidateId> ids) {
        table_->selectCandidates(std::vector<long long>(ids.begin(), ids.end()));
        status_->setText(
            tr("%n candidate(s) selected (Delete prunes, K keeps)", nullptr, int(ids.size())));
    });
    dl->addWidget(depth_, 1);
    auto* dDepth = dock(tr("Depth view"), "depthDock", depthPanel, Qt::BottomDockWidgetArea);

    log_ = new QPlainTextEdit;
    log_->setObjectName("log");
    log_->setReadOnly(true);
    log_->setMaximumBlockCount(5000);
    auto* dLog = dock(tr("Log"), "logDock", log_, Qt::BottomDockWidgetArea);

    auto* history = new QUndoView(review_->undoStack());
    history->setObjectName("reviewHistory");
    history->setEmptyLabel(tr("<opened>"));
    auto* dHistory = dock(tr("Review history"), "historyDock", history, Qt::BottomDockWidgetArea);

    // Laid out for a 1280 x 800 screen: objects over the parameters on the left, the funnel (and
    // the trials behind it) over the candidates on the right, the depth view (and the log
    // behind it) under the 3D view.
    setCorner(Qt::BottomLeftCorner, Qt::LeftDockWidgetArea);
    setCorner(Qt::BottomRightCorner, Qt::RightDockWidgetArea);
    tabifyDockWidget(dFunnel, dTrials);
    tabifyDockWidget(dDepth, dLog);
    tabifyDockWidget(dLog, dHistory);
    dFunnel->raise();
    dDepth->raise();
    resizeDocks({dObjects, dParams}, {130, 600}, Qt::Vertical);
    resizeDocks({dObjects, dFunnel}, {300, 380}, Qt::Horizontal);
    resizeDocks({dFunnel, dTable}, {300, 400}, Qt::Vertical);
    resizeDocks({dDepth}, {250}, Qt::Vertical);
}

void MainWindow::saveLayout() {
    QSettings s;
    s.setValue("window/geometry", saveGeometry());
    s.setValue("window/state", saveState(kLayoutVersion));
}

void MainWindow::restoreLayout() {
    // The default size: what fits the screen, up to 1500 x 950.
    QSize size(1500, 950);
    if (const QScreen* screen = QApplication::primaryScreen())
        size = size.boundedTo(screen->availableGeometry().size());
    resize(size);
    defaultState_ = saveState(kLayoutVersion);
    QSettings s;
    const QByteArray geometry = s.value("window/geometry").toByteArray();
    const QByteArray state = s.value("window/state").toByteArray();
    if (!geometry.isEmpty())
        restoreGeometry(geometry);
    if (!state.isEmpty() && !restoreState(state, kLayoutVersion))
        restoreState(defaultState_, kLayoutVersion);
}

void MainWindow::resetLayout() {
    restoreState(defaultState_, kLayoutVersion);
    for (QDockWidget* d : docks_)
        if (d->isFloating())
            d->setFloating(false);
}

void MainWindow::refreshObjectList() {
    const QSignalBlocker b(objects_);
    objects_->clear();
    for (int i = 0; i < controller_->objectCount(); ++i) {
        const ObjectState& o = controller_->object(i);
        QString text = QString::fromStdString(o.source.name);
        auto* it = new QListWidgetItem(objects_);
        // A frozen object's mesh that was looked for and not found, or found changed.
        const MeshLookup* mesh =
            o.frozen && std::size_t(i) < meshes_.size() ? &meshes_[std::size_t(i)] : nullptr;
        const bool meshLost =
            mesh && (mesh->status == MeshStatus::Missing || mesh->status == MeshStatus::Changed);
        if (meshLost) {
            text += mesh->status == MeshStatus::Missing ? tr(" — mesh not found")
                                                        : tr(" — mesh changed");
            if (o.selection)
                text += ", " + candidateCountText(*o.selection);
            it->setForeground(QColor(176, 110, 0));
            it->setToolTip(QString::fromStdString(mesh->describe()));
        } else if (!o.error.isEmpty()) {
            text += tr(" — error");
            it->setForeground(QColor(200, 50, 40));
            it->setToolTip(o.error);
        } else if (o.selection) {
            text += tr(" — %1").arg(candidateCountText(*o.selection));
            if (o.prepared)
                it->setToolTip(
                    tr("%1\n%2 triangles, %3")
                        .arg(QString::fromStdString(o.source.sourceLabel()))
                        .arg(o.prepared->mesh.report.triangles)
                        .arg(o.prepared->mesh.report.closed ? tr("closed") : tr("open")));
        } else {
            text += tr(" — computing…");
        }
        it->setText(text);
    }
    objects_->setCurrentRow(controller_->current());
}

std::string MainWindow::colorMetric() const {
    return actions_->colorMetric->currentText().toStdString();
}

void MainWindow::adaptColorMetric(const std::string& gripper) {
    if (gripper == shownGripper_)
        return;
    shownGripper_ = gripper;
    auto applies = [&](const std::string& m) {
        if (m == "width") { // a numeric column of the gripper's (the jaw's width)
            const Gripper* g = findGripper(gripper);
            if (!g)
                return false;
            const auto cols = g->columns();
            return std::any_of(cols.begin(), cols.end(), [](const CandidateColumn& c) {
                return c.name == "width" && !c.text;
            });
        }
        const Metric* metric = findMetric(m);
        if (!metric)
            return false;
        const auto g = metric->info().grippers;
        return std::find(g.begin(), g.end(), gripper) != g.end();
    };
    std::string pick;
    auto it = colorMetricOfGripper_.find(gripper);
    if (it != colorMetricOfGripper_.end() && applies(it->second))
        pick = it->second;
    else if (applies(colorMetric()))
        pick = colorMetric();
    else {
        const auto& enabled = controller_->config().metrics.enabled;
        for (const auto& m : metricRegistry()) {
            const std::string n = m->info().name;
            if (!applies(n))
                continue;
            if (std::find(enabled.begin(), enabled.end(), n) != enabled.end()) {
                pick = n;
                break;
            }
            if (pick.empty())
                pick = n; // applies but not enabled: only if no enabled one does
        }
    }
    if (pick.empty() || pick == colorMetric()) {
        colorMetricOfGripper_[gripper] = colorMetric();
        return;
    }
    colorMetricOfGripper_[gripper] = pick;
    {
        const QSignalBlocker b(actions_->colorMetric);
        actions_->colorMetric->setCurrentText(QString::fromStdString(pick));
    }
    scene_->setColorMetric(colorMetric());
}

void MainWindow::showCurrent() {
    const int cur = controller_->current();
    if (cur < 0) {
        trials_->setCandidate(nullptr, nullptr, cfg_);
        scene_->setObject(nullptr, nullptr, nullptr, cfg_);
        scene_->setCameras({}, cfg_);
        funnel_->setSelection(nullptr, colorMetric(), {});
        table_->setData(nullptr, {});
        depth_->setView(nullptr);
        return;
    }
    const ObjectState& o = controller_->object(cur);
    const QString name = QString::fromStdString(o.source.name);
    if (o.selection && o.selection.get() == shownSelection_ && o.prepared.get() != shownPrepared_) {
        // The mesh arrived after the candidates (an opened dataset reads it on a worker, and
        // again once a mesh folder names where it is): the 3D view only, the table keeps its
        // sort and selection.
        shownPrepared_ = o.prepared.get();
        scene_->setObject(o.prepared, o.samples, o.selection, controller_->config());
        applyTableFilter();
        if (selected_ >= 0)
            scene_->setSelected(selected_);
    }
    if (o.selection.get() != shownSelection_ || !o.selection) {
        shownSelection_ = o.selection.get();
        shownPrepared_ = o.prepared.get();
        QElapsedTimer t;
        t.start();
        if (o.selection)
            adaptColorMetric(o.selection->gripper);
        trials_->setCandidate(nullptr, nullptr, controller_->config());
        // The table first: its filter decides which candidates the 3D view draws (shownChanged).
        table_->setData(o.selection, o.visibleViews);
        scene_->setObject(o.prepared, o.samples, o.selection, controller_->config());
        funnel_->setSelection(o.selection, colorMetric(), name);
        guiMs_ = t.nsecsElapsed() / 1e6;
        selected_ = -1;
        depth_->setSelected(-1);
        if (o.selection) {
            selectMs_ = 1000 * o.timing.select;
            evaluateMs_ = 1000 * o.timing.evaluate;
            if (measuring_) {
                measuring_ = false;
                awaitingFrame_ = true; // the next paintGL shows the new candidates
            }
            status_->setText(tr("%1: %2 (sample %3 ms, select %4 ms, metrics %5 ms)")
                                 .arg(name, candidateCountText(*o.selection))
                                 .arg(o.timing.sample * 1000, 0, 'f', 0)
                                 .arg(o.timing.select * 1000, 0, 'f', 0)
                                 .arg(o.timing.evaluate * 1000, 0, 'f', 0));
        }
    }
    QStringList views;
    for (const auto& p : o.poses)
        views << tr("view %1 (%2 m)")
                     .arg(p.index)
                     .arg((p.T_world_camera.translation() - p.target).norm(), 0, 'f', 2);
    QStringList listed;
    for (int i = 0; i < camera_->count(); ++i)
        listed << camera_->itemText(i);
    if (views != listed) {
        const QSignalBlocker b(camera_);
        const int keep = camera_->currentIndex();
        camera_->clear();
        camera_->addItems(views);
        cameraIndex_ = std::clamp(keep < 0 ? 0 : keep, 0, std::max(0, camera_->count() - 1));
        camera_->setCurrentIndex(cameraIndex_);
    }
    scene_->setCameras(o.poses, controller_->config());
    scene_->setActiveCamera(cameraIndex_);
    showViews();
}

void MainWindow::showViews() {
    const int cur = controller_->current();
    if (cur < 0)
        return;
    const ObjectState& o = controller_->object(cur);
    if (!o.visibleViews.empty())
        table_->setVisibleViews(o.visibleViews);
    auto it = o.views.find(cameraIndex_);
    std::shared_ptr<const ViewResult> v = it == o.views.end() ? nullptr : it->second;
    if (v != depth_->view()) {
        depth_->setView(v);
        depth_->setSelected(selected_);
        if (cloud_->isChecked())
            scene_->setPointCloud(v, cfg_, noisy_->isChecked());
    }
}

void MainWindow::applyTableFilter() {
    const auto ids = table_->shownIds();
    scene_->setShownCandidates(ids);
    depth_->setShownCandidates(ids);
}

void MainWindow::setCamera(int index) {
    cameraIndex_ = index;
    if (camera_->currentIndex() != index) {
        const QSignalBlocker b(camera_);
        camera_->setCurrentIndex(index);
    }
    scene_->setActiveCamera(index);
    showViews();
}

void MainWindow::selectCandidate(CandidateId id) {
    selected_ = id;
    const int cur = controller_->current();
    const ObjectState* o = cur >= 0 ? &controller_->object(cur) : nullptr;
    const GraspCandidate* chosen = nullptr;
    if (o && o->selection)
        for (const auto& c : o->selection->candidates)
            if (c.id == id)
                chosen = &c;
    if (chosen)
        trials_->setCandidate(o->prepared, chosen, controller_->config(), o->collision,
                              o->collisionHash);
    else
        trials_->setCandidate(nullptr, nullptr, controller_->config());
    scene_->setSelected(id);
    table_->selectCandidate(id);
    depth_->setSelected(id);
    if (!chosen)
        return;
    const GraspCandidate& c = *chosen;
    QString m;
    for (const auto& [k, v] : c.metrics)
        m += QStringLiteral(", %1 %2").arg(QString::fromStdString(k)).arg(v, 0, 'g', 3);
    // What the gripper says about its grasp (the jaw's width and mode, the cup's seal measured
    // against the scene, the three fingers' side).
    const Gripper* g = findGripper(o->selection->gripper);
    const RayScene* scene = o->prepared ? o->prepared->scene.get() : nullptr;
    std::string what = o->selection->gripper;
    try {
        if (g)
            what = g->summary(c, controller_->config(), scene);
    } catch (const Error& e) { // bad parameters: the selection said so already
        what += std::string(" (") + e.what() + ")";
    }
    status_->setText(tr("Candidate %1: %2%3").arg(id).arg(QString::fromStdString(what), m));
}

void MainWindow::openPaths(const QStringList& paths) {
    std::vector<std::string> args;
    for (const QString& p : paths) {
        // An export (its folder or its dataset.json) opens for review, not as a mesh.
        if (isDatasetPath(p.toStdString())) {
            openDataset(p);
            continue;
        }
        args.push_back(p.toStdString());
    }
    if (args.empty())
        return;
    OpenedPaths opened = collectOpenable(args);
    if (!opened.objects.empty()) {
        // Keep object names unique across what is already open.
        for (auto& o : opened.objects) {
            std::string base = o.name, n = base;
            for (int k = 2;; ++k) {
                bool clash = false;
                for (int i = 0; i < controller_->objectCount(); ++i)
                    clash = clash || controller_->object(i).source.name == n;
                if (!clash)
                    break;
                n = base + "_" + std::to_string(k);
            }
            o.name = n;
        }
        const int first = controller_->objectCount();
        controller_->addObjects(opened.objects);
        controller_->setCurrent(first);
        for (const QString& p : paths)
            addRecent(p);
        log(tr("opened %1 object(s) from %2").arg(opened.objects.size()).arg(paths.join(", ")));
    }
    reportStartupErrors(opened.errors);
}

void MainWindow::reportStartupErrors(const QStringList& errors) {
    if (errors.isEmpty())
        return;
    for (const QString& e : errors)
        log(tr("error: ") + e);
    showError(tr("Cannot open"), errors.join("\n"));
}

void MainWindow::showError(const QString& title, const QString& text) {
    auto* box = new QMessageBox(QMessageBox::Critical, title, text, QMessageBox::Ok, this);
    box->setObjectName("errorBox");
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->open();
}

void MainWindow::addRecent(const QString& path) {
    QSettings s;
    QStringList r = s.value("recent").toStringList();
    const QString abs = QFileInfo(path).absoluteFilePath();
    r.removeAll(abs);
    r.prepend(abs);
    while (r.size() > 10)
        r.removeLast();
    s.setValue("recent", r);
    updateRecentMenu();
}

void MainWindow::updateRecentMenu() {
    QMenu* menu = actions_->recent;
    menu->clear();
    const QStringList r = QSettings().value("recent").toStringList();
    for (const QString& p : r)
        menu->addAction(p, this, [this, p] { openPaths({p}); });
    menu->setEnabled(!r.isEmpty());
}

bool MainWindow::saveConfig(const QString& file) {
    std::ofstream out(file.toStdString(), std::ios::binary);
    out << documentedConfig(cfg_);
    if (!out) {
        QMessageBox::critical(this, tr("Save config"), tr("Cannot write %1").arg(file));
        return false;
    }
    log(tr("config saved to %1").arg(file));
    return true;
}

bool MainWindow::loadConfig(const QString& file) {
    try {
        cfg_ = loadConfigFile(file.toStdString());
    } catch (const Error& e) {
        QMessageBox::critical(this, tr("Load config"), QString::fromStdString(e.what()));
        return false;
    }
    params_->setConfig(cfg_);
    measuring_ = true;
    controller_->setConfig(cfg_);
    log(tr("config loaded from %1").arg(file));
    return true;
}

void MainWindow::startExport(const QString& dir) {
    export_->start(cfg_, controller_->sources(), dir,
                   review_->hasDataset() ? decltype(review_->liveStates()){}
                                         : review_->liveStates());
}

bool MainWindow::exportRunning() const {
    return export_->running();
}

void MainWindow::cancelExport() {
    export_->cancel();
}

bool MainWindow::saveScreenshot(const QString& file, bool depth) {
    const QImage img = depth ? depth_->grab().toImage() : view3d_->grabFramebuffer();
    const bool ok = !img.isNull() && img.save(file, "PNG");
    log(ok ? tr("screenshot saved to %1").arg(file) : tr("cannot save screenshot %1").arg(file));
    return ok;
}

void MainWindow::log(const QString& text) {
    log_->appendPlainText(QDateTime::currentDateTime().toString("hh:mm:ss  ") + text);
}

void MainWindow::dragEnterEvent(QDragEnterEvent* e) {
    if (e->mimeData()->hasUrls())
        e->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* e) {
    QStringList paths;
    for (const QUrl& u : e->mimeData()->urls())
        if (u.isLocalFile())
            paths << u.toLocalFile();
    if (!paths.isEmpty())
        openPaths(paths);
    e->acceptProposedAction();
}

void MainWindow::closeEvent(QCloseEvent* e) {
    if (review_->hasDataset() && review_->modified()) {
        QMessageBox box(QMessageBox::Question, tr("Unsaved review"),
                        tr("The review of %1 has unsaved changes.").arg(datasetPath_),
                        QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, this);
        box.setObjectName("unsavedReviewBox");
        box.setInformativeText(tr("Save them into the dataset before closing?"));
        box.setDefaultButton(QMessageBox::Save);
        const int answer = box.exec();
        if (answer == QMessageBox::Cancel || (answer == QMessageBox::Save && !saveReview())) {
            e->ignore();
            return;
        }
    }
    saveLayout();
    // Quitting must not wait for work nobody will see: every worker is told to stop now (they
    // poll their cancel flags) and joined when the window is destroyed.
    export_->cancel();
    trials_->cancel();
    controller_->cancel();
    QMainWindow::closeEvent(e);
}

// ---- review -------------------------------------------------------------------------------

bool MainWindow::openDataset(const QString& path) {
    if (review_->hasDataset() && review_->modified()) {
        const auto answer = QMessageBox::question(
            this, tr("Unsaved review"),
            tr("The review of %1 has unsaved changes. Save them first?").arg(datasetPath_),
            QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
        if (answer == QMessageBox::Cancel || (answer == QMessageBox::Save && !saveReview()))
            return false;
    }
    try {
        review_->openDataset(path.toStdString());
    } catch (const std::exception& e) {
        showError(tr("Cannot open the dataset"), QString::fromStdString(e.what()));
        log(tr("error: ") + QString::fromStdString(e.what()));
        return false;
    }
    const ReviewDataset& ds = review_->dataset();
    datasetPath_ = QString::fromStdString(ds.root().string());
    const Config dcfg = datasetConfig(ds);
    cfg_ = dcfg;
    std::vector<ObjectState> objects;
    for (int i = 0; i < int(ds.objects().size()); ++i) {
        DatasetObject d = datasetObject(ds, i, false); // geometry when shown
        ObjectState st;
        st.source = d.source;
        st.selection = d.selection;
        st.poses = d.poses;
        st.visibleViews = d.visibleViews;
        objects.push_back(std::move(st));
    }
    datasetLoading_.assign(objects.size(), 0);
    datasetLoadTicket_.assign(objects.size(), 0);
    meshes_.clear();
    meshDir_ = rememberedMeshFolder(datasetPath_);
    updateMeshBanner();
    actions_->locateMeshes->setEnabled(true);
    {
        const QSignalBlocker b(params_);
        params_->setConfig(dcfg);
    }
    // The parameters are the export's: changing them would not change the labels under review.
    params_->setEnabled(false);
    setWindowTitle(tr("GraspForge inspector — reviewing %1[*]").arg(datasetPath_));
    controller_->setFrozenObjects(std::move(objects), dcfg);
    addRecent(path);
    log(tr("opened dataset %1 for review: %2 objects, %3 candidates")
            .arg(datasetPath_)
            .arg(ds.objects().size())
            .arg(ds.counts().candidates));
    reviewChanged();
    checkMeshes();
    return true;
}

void MainWindow::loadDatasetObject(int index) {
    if (!review_->hasDataset() || index < 0 || std::size_t(index) >= datasetLoading_.size() ||
        datasetLoading_[std::size_t(index)])
        return;
    datasetLoading_[std::size_t(index)] = 1;
    // The candidates' geometry and the camera poses now (one label file), the mesh and the
    // depth images on a worker.
    DatasetObjectFiles files;
    try {
        DatasetObject d = datasetObject(review_->dataset(), index);
        controller_->updateObject(index, [&](ObjectState& o) {
            o.selection = d.selection;
            o.poses = d.poses;
        });
        files = datasetObjectFiles(review_->dataset(), index, meshDir_.toStdString());
    } catch (const std::exception& e) {
        log(tr("error: ") + QString::fromStdString(e.what()));
        status_->setText(QString::fromStdString(e.what()));
        return;
    }
    const Config cfg = cfg_;
    QPointer<MainWindow> self = this;
    const QString path = datasetPath_;
    const int ticket = ++datasetLoadTicket_[std::size_t(index)];
    const QString usedDir = meshDir_;
    (void)QtConcurrent::run([self, files, cfg, index, path, ticket, usedDir] {
        LoadedDatasetObject loaded = gf::ui::loadDatasetObject(files, cfg);
        QMetaObject::invokeMethod(
            qApp,
            [self, loaded, index, path, ticket, usedDir] {
                if (!self || self->datasetPath_ != path ||
                    std::size_t(index) >= self->datasetLoadTicket_.size() ||
                    self->datasetLoadTicket_[std::size_t(index)] != ticket)
                    return; // another dataset was opened, or this object reloaded, meanwhile
                self->datasetLoading_[std::size_t(index)] = 2;
                self->controller_->updateObject(index, [&](ObjectState& o) {
                    o.prepared = loaded.prepared;
                    o.views = loaded.views;
                    o.error = loaded.meshProblem;
                });
                if (!loaded.meshProblem.isEmpty()) {
                    self->log(tr("warning: ") + loaded.meshProblem);
                    self->status_->setText(loaded.meshProblem);
                }
                if (!loaded.viewProblem.isEmpty())
                    self->log(tr("warning: depth images: ") + loaded.viewProblem);
                // The load looked again (the files may have moved since the check).
                if (loaded.mesh.status != MeshStatus::Builtin &&
                    std::size_t(index) < self->meshes_.size() &&
                    self->meshes_[std::size_t(index)].status != loaded.mesh.status) {
                    self->meshes_[std::size_t(index)] = loaded.mesh;
                    self->updateMeshBanner();
                    self->refreshObjectList();
                }
                // A mesh folder was named while this load looked without it: look again.
                if (!loaded.prepared && loaded.mesh.status != MeshStatus::Builtin &&
                    usedDir != self->meshDir_) {
                    self->datasetLoading_[std::size_t(index)] = 0;
                    if (index == self->controller_->current())
                        self->loadDatasetObject(index);
                }
            },
            Qt::QueuedConnection);
    });
}

void MainWindow::setMeshFolder(const QString& folder) {
    if (!review_->hasDataset())
        return;
    meshDir_ = QFileInfo(folder).absoluteFilePath();
    rememberMeshFolder(datasetPath_, meshDir_);
    log(tr("looking for the dataset's meshes in %1 too").arg(meshDir_));
    checkMeshes();
}

void MainWindow::checkMeshes() {
    if (!review_->hasDataset())
        return;
    if (meshCancel_)
        meshCancel_->store(true); // a search with the previous folder: its result is not wanted
    meshCancel_ = std::make_shared<std::atomic<bool>>(false);
    const int ticket = ++meshCheckTicket_;
    meshChecking_ = true;
    const std::vector<MeshRecord> records = datasetMeshRecords(review_->dataset());
    const std::filesystem::path root = review_->dataset().root();
    const std::filesystem::path dir = meshDir_.toStdString();
    const int total = int(records.size());
    status_->setText(tr("Looking for the meshes of %n object(s)…", nullptr, total));
    QPointer<MainWindow> self = this;
    auto cancel = meshCancel_;
    (void)QtConcurrent::run([self, records, root, dir, total, ticket, cancel] {
        TaskContext task;
        task.cancelFlag = cancel.get();
        int shown = -1;
        task.onProgress = [&](double f) {
            const int done = int(f * total + 0.5);
            if (done == shown)
                return;
            shown = done;
            QMetaObject::invokeMethod(
                qApp,
                [self, done, total, ticket] {
                    if (self && self->meshCheckTicket_ == ticket && self->meshChecking_)
                        self->status_->setText(
                            tr("Looking for the meshes: %1 of %2 objects").arg(done).arg(total));
                },
                Qt::QueuedConnection);
        };
        std::vector<MeshLookup> found;
        try {
            found = locateMeshes(records, root, dir, task);
        } catch (const Cancelled&) {
            return;
        }
        QMetaObject::invokeMethod(
            qApp,
            [self, found, ticket] {
                if (self && self->meshCheckTicket_ == ticket)
                    self->meshesFound(found);
            },
            Qt::QueuedConnection);
    });
}

void MainWindow::meshesFound(std::vector<MeshLookup> found) {
    meshChecking_ = false;
    meshes_ = std::move(found);
    int missing = 0, changed = 0, files = 0;
    for (std::size_t i = 0; i < meshes_.size(); ++i) {
        const MeshLookup& m = meshes_[i];
        missing += m.status == MeshStatus::Missing;
        changed += m.status == MeshStatus::Changed;
        files += m.status != MeshStatus::Builtin;
        // An object loaded without its mesh gets it now (or says it changed): loaded again,
        // the current one at once, the others when they are shown. One still loading looks
        // again when its result arrives if the folder changed meanwhile.
        const bool lookAgain = m.status == MeshStatus::Found || m.status == MeshStatus::Changed;
        if (lookAgain && int(i) < controller_->objectCount() && i < datasetLoading_.size() &&
            datasetLoading_[i] == 2 && !controller_->object(int(i)).prepared) {
            datasetLoading_[i] = 0;
            if (m.found())
                controller_->updateObject(int(i), [](ObjectState& o) { o.error.clear(); });
            if (int(i) == controller_->current())
                loadDatasetObject(int(i));
        }
    }
    updateMeshBanner();
    refreshObjectList();
    if (missing + changed == 0) {
        if (files > 0)
            status_->setText(tr("All %n mesh(es) found", nullptr, files));
    } else {
        const QString msg = meshBanner_->toolTip();
        status_->setText(msg);
        log(tr("warning: ") + msg);
        for (std::size_t i = 0; i < meshes_.size(); ++i)
            if (meshes_[i].status == MeshStatus::Missing ||
                meshes_[i].status == MeshStatus::Changed)
                log(tr("  %1: %2")
                        .arg(QString::fromStdString(review_->dataset().objects()[i].id),
                             QString::fromStdString(meshes_[i].describe())));
    }
    emit meshesChecked(missing, changed);
}

void MainWindow::updateMeshBanner() {
    int missing = 0, changed = 0;
    for (const MeshLookup& m : meshes_) {
        missing += m.status == MeshStatus::Missing;
        changed += m.status == MeshStatus::Changed;
    }
    if (missing + changed == 0) {
        meshBanner_->hide();
        return;
    }
    const int n = int(meshes_.size());
    QStringList parts;
    if (missing)
        parts << tr("%1 of %2 objects' meshes not found").arg(missing).arg(n);
    if (changed)
        parts << tr("%1 changed since the export").arg(changed);
    // Short over the list (the dock is small); the whole sentence in its tooltip and the status.
    const QString summary = parts.join(tr(", ")) + ".";
    QString text =
        summary + tr(" Their labels can still be reviewed in the table and the depth view.");
    if (!meshDir_.isEmpty())
        text += tr(" Also looked in %1.").arg(meshDir_);
    meshBannerText_->setText(summary);
    meshBanner_->setToolTip(text);
    meshBanner_->show();
}

std::string MainWindow::reviewKey() const {
    const int cur = controller_->current();
    return cur < 0 ? std::string() : controller_->object(cur).source.datasetId();
}

void MainWindow::reviewChanged() {
    const int cur = controller_->current();
    if (cur < 0) {
        reviewProgress_->clear();
        reviewProgress_->setMinimumWidth(0);
        return;
    }
    const ObjectState& o = controller_->object(cur);
    const std::string key = o.source.datasetId();
    reviewProgress_->setText(reviewProgress());
    // The status bar gives the stretching message what is left and may squeeze the readout
    // below its text ("51 prune"): it claims its whole text, the message gives way.
    reviewProgress_->setMinimumWidth(reviewProgress_->sizeHint().width());
    setWindowModified(review_->modified());
    // The views draw what the candidates say: give the current object's candidates the
    // review's statuses (a copy, only when one differs).
    if (!o.selection)
        return;
    std::vector<CandidateId> pruned;
    for (const auto& c : o.selection->candidates)
        if (review_->pruned(key, c.id))
            pruned.push_back(c.id);
    depth_->setPruned(std::move(pruned));
    bool differs = false;
    for (const auto& c : o.selection->candidates)
        if (review_->pruned(key, c.id) != (c.status == "pruned")) {
            differs = true;
            break;
        }
    if (!differs)
        return;
    auto copy = std::make_shared<SelectionResult>(*o.selection);
    for (auto& c : copy->candidates)
        c.status = review_->pruned(key, c.id) ? "pruned" : "kept";
    const int keep = selected_;
    controller_->updateObject(cur, [&](ObjectState& s) { s.selection = copy; });
    if (keep >= 0)
        selectCandidate(keep);
}

QString MainWindow::reviewProgress() const {
    const int cur = controller_->current();
    if (cur < 0)
        return {};
    const ObjectState& o = controller_->object(cur);
    const long long n = o.selection ? (long long)o.selection->candidates.size() : 0;
    return review_->progressText(o.source.datasetId(), n);
}

void MainWindow::pruneSelected(bool prune) {
    const std::vector<long long> ids = table_->selectedCandidates();
    if (ids.empty()) {
        status_->setText(tr("Select candidates in the table, the 3D view or the depth view first"));
        return;
    }
    // A decision by a person: it also marks them reviewed.
    review_->undoStack()->beginMacro(prune ? tr("Prune %n candidate(s)", nullptr, int(ids.size()))
                                           : tr("Keep %n candidate(s)", nullptr, int(ids.size())));
    review_->setPruned(reviewKey(), ids, prune);
    review_->setReviewed(reviewKey(), ids, true);
    review_->undoStack()->endMacro();
}

void MainWindow::toggleReviewed() {
    const std::vector<long long> ids = table_->selectedCandidates();
    if (ids.empty())
        return;
    bool all = true;
    for (long long id : ids)
        all = all && (review_->state(reviewKey(), id) & kReviewReviewed);
    review_->setReviewed(reviewKey(), ids, !all);
}

void MainWindow::stepCandidate(int delta) {
    const CandidateId id = table_->neighbourCandidate(delta);
    if (id < 0)
        return;
    selectCandidate(id);
    scene_->frameSelected();
}

bool MainWindow::saveReview() {
    if (!review_->hasDataset()) {
        status_->setText(tr("The live review is written by File > Export (the labels carry the "
                            "statuses); open a dataset to save into it"));
        return false;
    }
    QString err;
    if (!review_->save(&err)) {
        showError(tr("Cannot save the review"), err);
        log(tr("error: ") + err);
        return false;
    }
    log(tr("review saved into %1").arg(datasetPath_));
    status_->setText(tr("Review saved"));
    return true;
}

void MainWindow::openPruneWhere() {
    const int cur = controller_->current();
    if (cur < 0 || !controller_->object(cur).selection)
        return;
    const bool datasetWide = review_->hasDataset();
    // Live tuning: the rule runs over the current object's candidates as computed now.
    const std::vector<RuleField> fields =
        datasetWide ? review_->fields()
                    : ReviewSession::liveFields(controller_->object(cur).selection->candidates);
    const std::string key = reviewKey();
    auto liveMatches = [this, key, fields](const ReviewRule& rule) {
        const int c = controller_->current();
        if (c < 0 || !controller_->object(c).selection)
            return std::vector<long long>();
        const ObjectState& o = controller_->object(c);
        // A recompute that changed the columns: the rule's field indices are not theirs.
        const auto now = ReviewSession::liveFields(o.selection->candidates);
        if (now.size() != fields.size() ||
            !std::equal(now.begin(), now.end(), fields.begin(),
                        [](const RuleField& a, const RuleField& b) { return a.name == b.name; }))
            return std::vector<long long>();
        return review_->liveMatches(key, o.selection->candidates, o.visibleViews, rule);
    };
    auto* dlg = new PruneWhereDialog(
        fields,
        [this, key, liveMatches](const ReviewRule& rule, long long& total) {
            if (!review_->hasDataset()) {
                std::vector<long long> ids = liveMatches(rule);
                total = (long long)ids.size();
                return ids;
            }
            const ReviewDataset& ds = review_->dataset();
            std::vector<long long> ids;
            const int o = ds.findObject(key);
            total = 0;
            for (const CandidateRef& r : ds.matches(rule)) {
                if (ds.pruned(r))
                    continue;
                ++total;
                if (r.object == o)
                    ids.push_back((long long)ds.objects()[std::size_t(o)]
                                      .labels.candidates[std::size_t(r.candidate)]
                                      .id);
            }
            return ids;
        },
        datasetWide, this);
    dlg->setAttribute(Qt::WA_DeleteOnClose);
    connect(dlg, &PruneWhereDialog::previewChanged, this,
            [this](std::vector<long long> ids) { scene_->setHighlighted(ids); });
    connect(dlg, &QDialog::finished, this, [this, dlg, key, liveMatches](int result) {
        scene_->setHighlighted({});
        if (result != QDialog::Accepted || !dlg->valid())
            return;
        if (!review_->hasDataset()) {
            const int n = review_->pruneMatched(key, liveMatches(dlg->rule()), dlg->rule().text());
            log(tr("prune where %1: %2 candidates pruned")
                    .arg(QString::fromStdString(dlg->rule().text()))
                    .arg(n));
            return;
        }
        const ReviewDataset& ds = review_->dataset();
        const int n = review_->pruneWhere(dlg->rule(), dlg->allObjects() ? -1 : ds.findObject(key));
        log(tr("prune where %1: %2 candidates pruned")
                .arg(QString::fromStdString(dlg->rule().text()))
                .arg(n));
    });
    dlg->open();
}

} // namespace gf::ui
