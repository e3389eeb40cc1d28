#include "ui/MainWindow.h"

#include "core/common/Error.h"
#include "core/geometry/RayScene.h"
#include "core/grippers/Gripper.h"
#include "core/metrics/Metric.h"
#include "core/options/Options.h"
#include "ui/CandidateTable.h"
#include "ui/Controller.h"
#include "ui/DepthView.h"
#include "ui/FunnelPanel.h"
#include "ui/ParameterPanel.h"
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
#include <QFutureWatcher>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QProgressDialog>
#include <QSettings>
#include <QStatusBar>
#include <QToolBar>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrent>

#include <algorithm>
#include <fstream>

namespace gf::ui {

MainWindow::MainWindow(const Config& cfg, const std::vector<ObjectSource>& objects, QWidget* parent)
    : QMainWindow(parent), cfg_(cfg) {
    setObjectName("mainWindow");
    setWindowTitle(tr("GraspForge inspector"));
    setAcceptDrops(true);
    resize(1500, 950);
    setDockNestingEnabled(true);

    controller_ = new Controller(cfg_, this);

    auto* center = new QWidget;
    auto* cl = new QVBoxLayout(center);
    cl->setContentsMargins(0, 0, 0, 0);
    cl->setSpacing(0);
    view3d_ = new VtkView;
    view3d_->setObjectName("view3d");
    scene_ = new Scene3D(view3d_, this);
    buildToolbar();
    cl->addWidget(view3d_, 1);
    setCentralWidget(center);

    buildDocks();
    buildMenus();

    busy_ = new QProgressBar;
    busy_->setObjectName("busy");
    busy_->setMaximumWidth(180);
    busy_->setRange(0, 0);
    busy_->setTextVisible(false);
    busy_->hide();
    status_ = new QLabel(tr("Ready"));
    statusBar()->addWidget(status_, 1);
    statusBar()->addPermanentWidget(busy_);

    connect(controller_, &Controller::busyChanged, this, [this](bool b) {
        busy_->setVisible(b);
        busy_->setRange(0, 0);
        if (!b)
            status_->setText(tr("Up to date"));
    });
    connect(controller_, &Controller::progress, this, [this](double f) {
        busy_->setRange(0, 100);
        busy_->setValue(int(f * 100));
    });
    connect(controller_, &Controller::objectsChanged, this, &MainWindow::refreshObjectList);
    connect(controller_, &Controller::currentChanged, this, [this](int i) {
        const QSignalBlocker b(objects_);
        objects_->setCurrentRow(i);
        selected_ = -1;
        showCurrent();
    });
    connect(controller_, &Controller::objectUpdated, this, [this](int i) {
        refreshObjectList();
        if (i == controller_->current())
            showCurrent();
    });
    connect(controller_, &Controller::viewsUpdated, this, [this](int i) {
        if (i == controller_->current())
            showViews();
    });
    connect(controller_, &Controller::errorRaised, this, [this](int, const QString& msg) {
        auto* box = new QMessageBox(QMessageBox::Critical, tr("Cannot load object"), msg,
                                    QMessageBox::Ok, this);
        box->setObjectName("errorBox");
        box->setAttribute(Qt::WA_DeleteOnClose);
        box->open();
    });
    connect(controller_, &Controller::logMessage, this, &MainWindow::log);
    connect(view3d_, &VtkView::clicked, this, [this](QPoint p) {
        const CandidateId id = scene_->pick(p);
        if (id >= 0)
            selectCandidate(id);
    });
    connect(view3d_, &VtkView::resetRequested, scene_, &Scene3D::resetCamera);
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

    controller_->addObjects(objects);
    log(tr("GraspForge inspector: %1 objects").arg(objects.size()));
}

MainWindow::~MainWindow() {
    if (exportCancel_)
        exportCancel_->store(true);
    QThreadPool::globalInstance()->waitForDone();
    controller_->cancel();
}

void MainWindow::buildToolbar() {
    auto* tb = addToolBar(tr("View"));
    tb->setObjectName("viewToolbar");
    tb->addWidget(new QLabel(tr(" Mesh ")));
    meshStyle_ = new QComboBox;
    meshStyle_->setObjectName("meshStyle");
    meshStyle_->addItems({tr("Solid"), tr("Transparent"), tr("Wireframe")});
    connect(meshStyle_, &QComboBox::currentIndexChanged, this,
            [this](int i) { scene_->setMeshStyle(Scene3D::MeshStyle(i)); });
    // Transparent by default: the segments joining the contacts run through the object.
    meshStyle_->setCurrentIndex(int(Scene3D::MeshStyle::Transparent));
    tb->addWidget(meshStyle_);
    tb->addSeparator();
    showSamples_ = tb->addAction(tr("Samples"));
    showSamples_->setCheckable(true);
    showSamples_->setChecked(true);
    showSamples_->setToolTip(tr("Show the sampled surface points"));
    connect(showSamples_, &QAction::toggled, scene_, &Scene3D::setShowSamples);
    curvature_ = tb->addAction(tr("Curvature"));
    curvature_->setCheckable(true);
    curvature_->setToolTip(tr("Colour the samples by curvature"));
    connect(curvature_, &QAction::toggled, scene_, &Scene3D::setColorSamplesByCurvature);
    rejected_ = tb->addAction(tr("Rejected"));
    rejected_->setCheckable(true);
    rejected_->setToolTip(tr("Show rejected pairs (parallel jaw) or samples (vacuum, three "
                             "fingers) coloured by the filter that rejected them"));
    connect(rejected_, &QAction::toggled, scene_, &Scene3D::setShowRejected);
    cameras_ = tb->addAction(tr("Cameras"));
    cameras_->setCheckable(true);
    cameras_->setChecked(true);
    cameras_->setToolTip(tr("Show the sampled camera poses as frustums"));
    connect(cameras_, &QAction::toggled, scene_, &Scene3D::setShowCameras);
    tb->addSeparator();
    tb->addWidget(new QLabel(tr(" Colour by ")));
    metric_ = new QComboBox;
    metric_->setObjectName("colorMetric");
    metric_->addItem("width");
    for (const auto& m : metricRegistry())
        metric_->addItem(QString::fromStdString(m->info().name));
    metric_->setCurrentText("epsilon");
    metric_->setToolTip(tr("Metric colouring the candidates (colour bar) and the histogram"));
    connect(metric_, &QComboBox::currentTextChanged, this, [this] {
        if (!shownGripper_.empty())
            colorMetricOfGripper_[shownGripper_] = colorMetric();
        scene_->setColorMetric(colorMetric());
        shownSelection_ = nullptr;
        showCurrent();
    });
    scene_->setColorMetric(colorMetric());
    tb->addWidget(metric_);
    tb->addSeparator();
    auto* reset = tb->addAction(tr("Reset view"));
    reset->setShortcut(QKeySequence("Ctrl+R"));
    reset->setToolTip(tr("Frame the object (R in the view, Ctrl+R)"));
    connect(reset, &QAction::triggered, scene_, &Scene3D::resetCamera);
}

void MainWindow::buildDocks() {
    auto dock = [this](const QString& title, const QString& name, QWidget* w,
                       Qt::DockWidgetArea a) {
        auto* d = new QDockWidget(title, this);
        d->setObjectName(name);
        d->setWidget(w);
        addDockWidget(a, d);
        return d;
    };
    objects_ = new QListWidget;
    objects_->setObjectName("objectList");
    connect(objects_, &QListWidget::currentRowChanged, this, [this](int r) {
        if (r >= 0)
            controller_->setCurrent(r);
    });
    auto* dObjects = dock(tr("Objects"), "objectsDock", objects_, Qt::LeftDockWidgetArea);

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

    table_ = new CandidateTable;
    table_->setObjectName("candidatePanel");
    connect(table_, &CandidateTable::candidateSelected, this, &MainWindow::selectCandidate);
    auto* dTable = dock(tr("Candidates"), "candidatesDock", table_, Qt::RightDockWidgetArea);

    trials_ = new TrialPanel(scene_);
    trials_->setObjectName("trialPanel");
    auto* dTrials = dock(tr("Physics trials"), "trialsDock", trials_, Qt::RightDockWidgetArea);

    auto* depthPanel = new QWidget;
    auto* dl = new QVBoxLayout(depthPanel);
    dl->setContentsMargins(4, 4, 4, 4);
    auto* row = new QHBoxLayout;
    row->addWidget(new QLabel(tr("Camera")));
    camera_ = new QComboBox;
    camera_->setObjectName("cameraChoice");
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
    cloud_ = new QCheckBox(tr("Point cloud in 3D"));
    cloud_->setObjectName("depthCloud");
    connect(cloud_, &QCheckBox::toggled, this, [this](bool on) {
        scene_->setPointCloud(on ? depth_->view() : nullptr, cfg_, noisy_->isChecked());
    });
    row->addWidget(cloud_);
    dl->addLayout(row);
    depth_ = new DepthView;
    connect(depth_, &DepthView::candidateClicked, this, &MainWindow::selectCandidate);
    dl->addWidget(depth_, 1);
    auto* dDepth = dock(tr("Depth view"), "depthDock", depthPanel, Qt::BottomDockWidgetArea);

    log_ = new QPlainTextEdit;
    log_->setObjectName("log");
    log_->setReadOnly(true);
    log_->setMaximumBlockCount(5000);
    auto* dLog = dock(tr("Log"), "logDock", log_, Qt::BottomDockWidgetArea);

    setCorner(Qt::BottomLeftCorner, Qt::LeftDockWidgetArea);
    setCorner(Qt::BottomRightCorner, Qt::RightDockWidgetArea);
    resizeDocks({dObjects, dParams}, {150, 650}, Qt::Vertical);
    resizeDocks({dObjects, dFunnel}, {340, 430}, Qt::Horizontal);
    resizeDocks({dFunnel, dTable}, {380, 420}, Qt::Vertical);
    resizeDocks({dDepth}, {290}, Qt::Vertical);
    resizeDocks({dDepth, dLog}, {480, 250}, Qt::Horizontal);
    tabifyDockWidget(dFunnel, dTrials);
    dFunnel->raise();
    docks_ = {dObjects, dParams, dFunnel, dTable, dTrials, dDepth, dLog};
}

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    auto* open = file->addAction(tr("&Open meshes…"), this, [this] {
        const QStringList f = QFileDialog::getOpenFileNames(
            this, tr("Open meshes"), {},
            tr("Meshes (*.obj *.stl *.ply *.off *.gltf *.glb *.dae *.fbx *.3ds);;All files (*)"));
        if (!f.isEmpty())
            openPaths(f);
    });
    open->setShortcut(QKeySequence::Open);
    auto* folder = file->addAction(tr("Open &folder…"), this, [this] {
        const QString d = QFileDialog::getExistingDirectory(this, tr("Open a folder of meshes"));
        if (!d.isEmpty())
            openPaths({d});
    });
    folder->setShortcut(QKeySequence("Ctrl+Shift+O"));
    recentMenu_ = file->addMenu(tr("Open &recent"));
    updateRecentMenu();
    file->addAction(tr("Close object"), this,
                    [this] { controller_->removeObject(controller_->current()); })
        ->setShortcut(QKeySequence("Ctrl+W"));
    file->addSeparator();
    file->addAction(tr("&Load config…"), this,
                    [this] {
                        const QString f = QFileDialog::getOpenFileName(
                            this, tr("Load config"), {}, tr("Config (*.json);;All files (*)"));
                        if (!f.isEmpty())
                            loadConfig(f);
                    })
        ->setShortcut(QKeySequence("Ctrl+L"));
    file->addAction(tr("&Save config…"), this,
                    [this] {
                        const QString f = QFileDialog::getSaveFileName(
                            this, tr("Save config"), "graspforge.json", tr("Config (*.json)"));
                        if (!f.isEmpty())
                            saveConfig(f);
                    })
        ->setShortcut(QKeySequence::Save);
    file->addSeparator();
    file->addAction(tr("&Export dataset…"), this,
                    [this] {
                        const QString d =
                            QFileDialog::getExistingDirectory(this, tr("Export into folder"));
                        if (!d.isEmpty())
                            startExport(d);
                    })
        ->setShortcut(QKeySequence("Ctrl+E"));
    file->addAction(tr("Screenshot of the 3D view…"), this,
                    [this] {
                        const QString f = QFileDialog::getSaveFileName(
                            this, tr("Save screenshot"), "graspforge-3d.png", tr("PNG (*.png)"));
                        if (!f.isEmpty())
                            saveScreenshot(f, false);
                    })
        ->setShortcut(QKeySequence("Ctrl+Shift+S"));
    file->addAction(tr("Screenshot of the depth view…"), this,
                    [this] {
                        const QString f = QFileDialog::getSaveFileName(
                            this, tr("Save screenshot"), "graspforge-depth.png", tr("PNG (*.png)"));
                        if (!f.isEmpty())
                            saveScreenshot(f, true);
                    })
        ->setShortcut(QKeySequence("Ctrl+Shift+D"));
    file->addSeparator();
    file->addAction(tr("&Quit"), this, &QWidget::close)->setShortcut(QKeySequence::Quit);

    QMenu* compute = menuBar()->addMenu(tr("&Compute"));
    compute->addAction(tr("Recompute now"), this, [this] { controller_->recomputeNow(); })
        ->setShortcut(QKeySequence("F5"));
    compute->addAction(tr("Cancel computation"), this, [this] { controller_->cancel(); })
        ->setShortcut(QKeySequence("Esc"));
    QMenu* presets = compute->addMenu(tr("Gripper preset"));
    for (const QString& p : params_->presetNames())
        presets->addAction(p, this, [this, p] { params_->applyPreset(p); });

    QMenu* view = menuBar()->addMenu(tr("&View"));
    for (QDockWidget* d : docks_)
        view->addAction(d->toggleViewAction());
    view->addSeparator();
    for (QAction* a : {showSamples_, curvature_, rejected_, cameras_})
        view->addAction(a);

    QMenu* help = menuBar()->addMenu(tr("&Help"));
    help->addAction(tr("About GraspForge"), this, [this] {
        QMessageBox::about(
            this, tr("About GraspForge"),
            tr("GraspForge inspector: tune sampling, gripper and metric parameters "
               "live, then export the same dataset as <tt>graspforge --headless</tt>."));
    });
}

void MainWindow::refreshObjectList() {
    const QSignalBlocker b(objects_);
    objects_->clear();
    for (int i = 0; i < controller_->objectCount(); ++i) {
        const ObjectState& o = controller_->object(i);
        QString text = QString::fromStdString(o.source.name);
        auto* it = new QListWidgetItem(objects_);
        if (!o.error.isEmpty()) {
            text += tr(" — error");
            it->setForeground(QColor(200, 50, 40));
            it->setToolTip(o.error);
        } else if (o.selection) {
            text += tr(" — %1 candidates").arg(o.selection->candidates.size());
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
    return metric_->currentText().toStdString();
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
        const QSignalBlocker b(metric_);
        metric_->setCurrentText(QString::fromStdString(pick));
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
    if (o.selection.get() != shownSelection_ || !o.selection) {
        shownSelection_ = o.selection.get();
        QElapsedTimer t;
        t.start();
        if (o.selection)
            adaptColorMetric(o.selection->gripper);
        trials_->setCandidate(nullptr, nullptr, controller_->config());
        scene_->setObject(o.prepared, o.samples, o.selection, controller_->config());
        funnel_->setSelection(o.selection, colorMetric(), name);
        table_->setData(o.selection, o.visibleViews);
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
            status_->setText(
                tr("%1: %2 kept candidates (sample %3 ms, select %4 ms, metrics %5 ms)")
                    .arg(name)
                    .arg(o.selection->candidates.size())
                    .arg(o.timing.sample * 1000, 0, 'f', 0)
                    .arg(o.timing.select * 1000, 0, 'f', 0)
                    .arg(o.timing.evaluate * 1000, 0, 'f', 0));
        }
    }
    const void* posesKey = o.poses.empty() ? nullptr : &o.poses;
    (void)posesKey;
    {
        const QSignalBlocker b(camera_);
        const int keep = camera_->currentIndex();
        camera_->clear();
        for (const auto& p : o.poses)
            camera_->addItem(
                tr("view %1 (%2 m)")
                    .arg(p.index)
                    .arg((p.T_world_camera.translation() - p.target).norm(), 0, 'f', 2));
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
    {
        const int cur = controller_->current();
        const GraspCandidate* chosen = nullptr;
        if (cur >= 0 && controller_->object(cur).selection)
            for (const auto& c : controller_->object(cur).selection->candidates)
                if (c.id == id)
                    chosen = &c;
        if (cur >= 0 && chosen) {
            const ObjectState& o = controller_->object(cur);
            trials_->setCandidate(o.prepared, chosen, controller_->config(), o.collision,
                                  o.collisionHash);
        } else {
            trials_->setCandidate(nullptr, nullptr, controller_->config());
        }
    }
    scene_->setSelected(id);
    table_->selectCandidate(id);
    depth_->setSelected(id);
    const int cur = controller_->current();
    if (cur >= 0 && controller_->object(cur).selection)
        for (const auto& c : controller_->object(cur).selection->candidates)
            if (c.id == id) {
                QString m;
                for (const auto& [k, v] : c.metrics)
                    m += QStringLiteral(", %1 %2").arg(QString::fromStdString(k)).arg(v, 0, 'g', 3);
                // What the gripper says about its grasp (the jaw's width and mode, the cup's seal
                // measured against the scene, the three fingers' side).
                const ObjectState& o = controller_->object(cur);
                const Gripper* g = findGripper(o.selection->gripper);
                const RayScene* scene = o.prepared ? o.prepared->scene.get() : nullptr;
                std::string what = o.selection->gripper;
                try {
                    if (g)
                        what = g->summary(c, controller_->config(), scene);
                } catch (const Error& e) { // bad parameters: the selection said so already
                    what += std::string(" (") + e.what() + ")";
                }
                status_->setText(
                    tr("Candidate %1: %2%3").arg(id).arg(QString::fromStdString(what), m));
            }
}

void MainWindow::openPaths(const QStringList& paths) {
    std::vector<std::string> args;
    for (const QString& p : paths)
        args.push_back(p.toStdString());
    try {
        std::vector<ObjectSource> objs = collectInputs(args);
        if (objs.empty()) {
            QMessageBox::warning(this, tr("Open"),
                                 tr("No mesh files found in %1").arg(paths.join(", ")));
            return;
        }
        // Keep object names unique across what is already open.
        for (auto& o : objs) {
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
        controller_->addObjects(objs);
        controller_->setCurrent(first);
        for (const QString& p : paths)
            addRecent(p);
        log(tr("opened %1 object(s) from %2").arg(objs.size()).arg(paths.join(", ")));
    } catch (const Error& e) {
        auto* box = new QMessageBox(QMessageBox::Critical, tr("Cannot open"),
                                    QString::fromStdString(e.what()), QMessageBox::Ok, this);
        box->setObjectName("errorBox");
        box->setAttribute(Qt::WA_DeleteOnClose);
        box->open();
    }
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
    recentMenu_->clear();
    const QStringList r = QSettings().value("recent").toStringList();
    for (const QString& p : r)
        recentMenu_->addAction(p, this, [this, p] { openPaths({p}); });
    recentMenu_->setEnabled(!r.isEmpty());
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
    if (exportRunning_)
        return;
    exportRunning_ = true;
    exportCancel_ = std::make_shared<std::atomic<bool>>(false);
    const Config cfg = cfg_;
    const std::vector<ObjectSource> objects = controller_->sources();
    exportDialog_ =
        new QProgressDialog(tr("Exporting %1 objects to %2…").arg(objects.size()).arg(dir),
                            tr("Cancel"), 0, 1000, this);
    exportDialog_->setObjectName("exportProgress");
    exportDialog_->setWindowModality(Qt::WindowModal);
    exportDialog_->setMinimumDuration(0);
    exportDialog_->setAutoClose(false);
    exportDialog_->setAutoReset(false);
    exportDialog_->setValue(0);
    connect(exportDialog_, &QProgressDialog::canceled, this, &MainWindow::cancelExport);
    QPointer<QProgressDialog> dlg = exportDialog_;
    auto cancel = exportCancel_;
    ExportOptions opts;
    opts.output = dir.toStdString();
    opts.cancel = cancel.get();
    opts.onProgress = [this, dlg](double f) {
        QMetaObject::invokeMethod(
            this,
            [dlg, f] {
                if (dlg)
                    dlg->setValue(int(f * 1000));
            },
            Qt::QueuedConnection);
    };
    opts.onEvent = [this](const ExportEvent& ev) {
        if (ev.kind == ExportEvent::Started)
            return;
        const QString line =
            QStringLiteral("export [%1/%2] %3: %4")
                .arg(ev.done)
                .arg(ev.total)
                .arg(QString::fromStdString(ev.name), QString::fromStdString(ev.message));
        QMetaObject::invokeMethod(
            this, [this, line] { log(line); }, Qt::QueuedConnection);
    };
    auto* watcher = new QFutureWatcher<QString>(this);
    connect(watcher, &QFutureWatcher<QString>::finished, this, [this, watcher, dir] {
        const QString msg = watcher->result();
        watcher->deleteLater();
        exportRunning_ = false;
        if (exportDialog_) {
            exportDialog_->close();
            exportDialog_->deleteLater();
            exportDialog_ = nullptr;
        }
        const bool ok = !msg.startsWith("error");
        log(msg);
        status_->setText(msg);
        emit exportFinished(ok, msg);
    });
    watcher->setFuture(QtConcurrent::run([cfg, objects, opts, cancel]() -> QString {
        (void)cancel; // keeps the flag alive while the export runs
        try {
            const ExportSummary s = runExport(cfg, objects, opts);
            return QStringLiteral(
                       "%1: %2 objects, %3 done, %4 failed, %5 images, %6 grasps, %7 s → %8")
                .arg(s.cancelled ? "export cancelled" : "export finished")
                .arg(s.objects)
                .arg(s.done)
                .arg(s.failed)
                .arg(s.images)
                .arg(s.grasps)
                .arg(s.wallSeconds, 0, 'f', 1)
                .arg(QString::fromStdString(s.dataset.string()));
        } catch (const std::exception& e) {
            return QStringLiteral("error: export failed: %1").arg(QString::fromStdString(e.what()));
        }
    }));
}

void MainWindow::cancelExport() {
    if (exportCancel_)
        exportCancel_->store(true);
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
    cancelExport();
    controller_->cancel();
    QMainWindow::closeEvent(e);
}

} // namespace gf::ui
