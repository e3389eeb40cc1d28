// bench_gui: the inspector's interactive paths, measured (never a test). Run under Xvfb:
//   QT_QPA_PLATFORM=xcb xvfb-run -a -s "-screen 0 1600x1200x24" build/bench/bench_gui
//
// thresholdChangeToScreen: 1000 samples on a 25.6k-triangle torus, a selection threshold changed
// through the parameter panel, time until the new candidates are on screen.
//
// sortThousandRows: the review table (1000 candidates) sorted by each column both ways.
//
// reviewHundredObjects: a dataset of 100 objects x 1000 candidates (bench/ReviewBenchData.h)
// reviewed through the window: File > Open dataset, a rule over every object, undo, save.
//
// stallsWithFiveObjects: five real scans open (CGAL's data set, fitted to 0.1 m, default
// config), then object switches through the object list and gripper presets through the
// parameter panel. A 5 ms timer on the GUI thread records how late each of its ticks comes: the
// longest delay from the action until everything is computed and drawn is that action's
// GUI-thread stall (what the user feels as a frozen window).
#include "BenchUtil.h"
#include "ReviewBenchData.h"

#include "core/mesh/Primitives.h"
#include "ui/CandidateTable.h"
#include "ui/Controller.h"
#include "ui/FunnelPanel.h"
#include "ui/GuiMain.h"
#include "ui/MainWindow.h"
#include "ui/ParameterPanel.h"
#include "ui/ReviewSession.h"
#include "ui/Scene3D.h"
#include "ui/VtkView.h"

#include <QAction>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QListWidget>
#include <QTableView>
#include <QTemporaryDir>
#include <QTimer>
#include <QUndoStack>
#include <QVBoxLayout>
#include <QtTest>

#include <algorithm>
#include <fstream>
#include <random>

using namespace gf;
using namespace gf::ui;

namespace {

/// Largest lateness of a periodic GUI-thread timer since reset(): the longest time the event
/// loop could not run.
class StallMeter : public QObject {
public:
    explicit StallMeter(int periodMs = 5) : period_(periodMs) {
        timer_.setTimerType(Qt::PreciseTimer);
        timer_.setInterval(periodMs);
        connect(&timer_, &QTimer::timeout, this, [this] {
            const double now = clock_.nsecsElapsed() / 1e6;
            worst_ = std::max(worst_, now - last_ - period_);
            last_ = now;
        });
        clock_.start();
        timer_.start();
    }
    void reset() {
        last_ = clock_.nsecsElapsed() / 1e6;
        worst_ = 0;
    }
    /// Also counts the time since the last tick (a stall still going on).
    double worstMs() const {
        return std::max(worst_, clock_.nsecsElapsed() / 1e6 - last_ - period_);
    }

private:
    int period_;
    QTimer timer_;
    QElapsedTimer clock_;
    double last_ = 0, worst_ = 0;
};

bool settled(MainWindow& w) {
    Controller* c = w.controller();
    if (c->busy())
        return false;
    for (int i = 0; i < c->objectCount(); ++i)
        if (!c->object(i).selection && c->object(i).error.isEmpty())
            return false;
    const ObjectState& o = c->object(c->current());
    return o.views.size() == std::min(o.poses.size(), std::size_t(50));
}

/// Process events until `pred` holds (false after `timeoutMs`).
template <class Pred> bool waitUntil(Pred pred, int timeoutMs) {
    QElapsedTimer t;
    t.start();
    while (!pred()) {
        if (t.elapsed() > timeoutMs)
            return false;
        QTest::qWait(5);
    }
    return true;
}

} // namespace

class BenchGui : public QObject {
    Q_OBJECT
public:
    static void initMain() { setDefaultSurfaceFormat(); }

private slots:
    // Sorting the review's table: 1000 candidates (the scale of one object of a reviewed
    // dataset) with four metrics, sorted by each column both ways through the table the
    // inspector shows (its QSortFilterProxyModel over the candidate model).
    void sortThousandRows() {
        auto sel = std::make_shared<SelectionResult>();
        sel->gripper = "parallel_jaw";
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> u(0, 1);
        for (int i = 0; i < 1000; ++i) {
            GraspCandidate c;
            c.id = CandidateId(rng() % 1000000007ULL);
            c.width = 0.02 + 0.05 * u(rng);
            c.mode = i % 3 ? "squeeze" : "expand";
            for (const char* m : {"epsilon", "ferrari_canny", "simulated_success", "wrench"})
                c.metrics[m] = u(rng);
            sel->candidates.push_back(std::move(c));
        }
        CandidateTable table;
        table.resize(600, 800);
        table.show();
        QVERIFY(QTest::qWaitForWindowExposed(&table));
        table.setData(sel, std::vector<int>(1000, 2));
        const int columns = table.model()->columnCount();
        std::vector<double> ms;
        for (int rep = 0; rep < 5; ++rep)
            for (int c = 0; c < columns; ++c)
                for (Qt::SortOrder o : {Qt::AscendingOrder, Qt::DescendingOrder}) {
                    QElapsedTimer t;
                    t.start();
                    table.view()->sortByColumn(c, o);
                    table.view()->viewport()->repaint();
                    ms.push_back(t.nsecsElapsed() / 1e6);
                }
        std::sort(ms.begin(), ms.end());
        qInfo("sort 1000 rows (%d columns x 2 orders x 5, sort + repaint): median %.1f ms, "
              "max %.1f ms",
              columns, ms[ms.size() / 2], ms.back());
        QCOMPARE(table.model()->rowCount(), 1000);
    }

    // Review at scale (docs/PERFORMANCE.md, "Review at scale") through the main window, each
    // step as the GUI thread runs it: open (MainWindow::openDataset: manifest and every label
    // file skimmed, the object list, the first object's geometry; then, on workers, its mesh
    // and depth images until the table, the 3D view and the depth view show it), a rule over
    // every object (the core action plus the views' update), undo, and Ctrl+S.
    void reviewHundredObjects() {
        QTemporaryDir tmp;
        QVERIFY(tmp.isValid());
        const std::filesystem::path root = tmp.path().toStdString() + "/dataset";
        Config cfg;
        bench::makeReviewDataset(root, 100, "json", cfg);
        auto shown = [](MainWindow& w) {
            Controller* c = w.controller();
            if (c->current() < 0)
                return false;
            const ObjectState& o = c->object(c->current());
            return o.selection && o.prepared && !o.views.empty() &&
                   w.table()->model()->rowCount() == int(o.selection->candidates.size());
        };
        std::vector<double> tOpen, tShown, tRule, tUndo, tSave;
        long long candidates = 0;
        int pruned = 0;
        for (int rep = 0; rep < 5; ++rep) {
            MainWindow w(Config(), {});
            w.resize(1280, 800);
            w.show();
            QVERIFY(QTest::qWaitForWindowExposed(&w));
            QElapsedTimer t;
            t.start();
            QVERIFY(w.openDataset(QString::fromStdString(root.string())));
            tOpen.push_back(t.nsecsElapsed() / 1e6);
            QTRY_VERIFY_WITH_TIMEOUT(shown(w), 60000);
            tShown.push_back(t.nsecsElapsed() / 1e6);
            candidates = w.review()->dataset().counts().candidates;
            const ReviewRule rule =
                w.review()->dataset().parseRule("epsilon < 0.05 or width > 0.045");
            t.restart();
            pruned = w.review()->pruneWhere(rule, -1);
            QCoreApplication::processEvents(); // the views' update and repaint
            tRule.push_back(t.nsecsElapsed() / 1e6);
            QVERIFY(pruned > 0);
            t.restart();
            w.review()->undoStack()->undo();
            QCoreApplication::processEvents();
            tUndo.push_back(t.nsecsElapsed() / 1e6);
            w.review()->undoStack()->redo();
            t.restart();
            QVERIFY(w.saveReview());
            tSave.push_back(t.nsecsElapsed() / 1e6);
            // Back to the unreviewed statuses for the next repetition.
            w.review()->undoStack()->undo();
            QVERIFY(w.saveReview());
        }
        auto med = [](std::vector<double> v) { return bench::median(std::move(v)); };
        qInfo("review of %lld candidates in 100 objects, median of 5 (ms): open %.0f (shown %.0f) "
              "| rule over all %.1f (%d pruned) | undo %.1f | save after the rule %.0f",
              candidates, med(tOpen), med(tShown), med(tRule), pruned, med(tUndo), med(tSave));
    }

    void thresholdChangeToScreen() {
        QTemporaryDir tmp;
        const QString file = tmp.filePath("torus25k.obj");
        {
            const TriMesh m = primitives::torus(0.05, 0.02, 160, 80);
            QCOMPARE(m.faces.size(), std::size_t(25600));
            std::ofstream out(file.toStdString());
            for (const Vec3& v : m.vertices)
                out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
            for (const Face& f : m.faces)
                out << "f " << f[0] + 1 << " " << f[1] + 1 << " " << f[2] + 1 << "\n";
        }
        Config cfg;
        cfg.sampling.count = 1000;
        cfg.render.views = 3;
        std::vector<std::string> args{file.toStdString()};
        MainWindow w(cfg, collectInputs(args));
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        Controller* c = w.controller();
        QTRY_VERIFY_WITH_TIMEOUT(c->object(0).selection && !c->busy(), 60000);
        auto* spin = w.findChild<QDoubleSpinBox*>("opt:gripper.parallel_jaw.max_normal_angle");
        QVERIFY(spin);
        std::vector<double> total, worker, select, metrics, views;
        const double angles[] = {10, 12, 8, 14, 15};
        for (double a : angles) {
            const int before = w.funnel()->keptShown();
            const double last = w.lastChangeToScreenMs();
            QTest::qWait(150); // past the debounce interval: a single change starts at once
            spin->setValue(a);
            QTRY_VERIFY_WITH_TIMEOUT(w.lastChangeToScreenMs() != last, 30000);
            QTRY_VERIFY_WITH_TIMEOUT(!c->busy(), 60000);
            total.push_back(w.lastChangeToScreenMs());
            worker.push_back(w.lastLaunchToScreenMs());
            select.push_back(w.lastSelectMs());
            metrics.push_back(w.lastEvaluateMs());
            views.push_back(w.lastViewsMs());
            qInfo(
                "max_normal_angle %.0f deg: kept %d -> %d, change->screen %.1f ms (selection %.1f "
                "ms, metrics %.1f ms, views %.1f ms)",
                a, before, w.funnel()->keptShown(), total.back(), select.back(), metrics.back(),
                views.back());
        }
        using bench::median;
        qInfo("median change->screen %.1f ms (selection %.1f, metrics %.1f, views %.1f)",
              median(total), median(select), median(metrics), median(views));
        QVERIFY(median(total) > 0);
    }

    void paintCost() {
        // What one frame of the 3D view costs, by what it shows (a 900 x 700 view, the bunny).
        Config cfg;
        cfg.mesh.fit_size = 0.1;
        ObjectSession session(collectInputs({bench::cgalMesh("bunny00.off").string()}).front());
        session.setKeepRejected(true);
        auto prep = session.prepared(cfg);
        auto samples = session.samples(cfg);
        auto sel = session.selection(cfg);
        auto poses = session.cameraPoses(cfg);
        QWidget win;
        auto* l = new QVBoxLayout(&win);
        auto* view = new VtkView;
        view->setFixedSize(900, 700);
        l->addWidget(view);
        Scene3D scene(view);
        win.show();
        QVERIFY(QTest::qWaitForWindowExposed(&win));
        auto frame = [&](const char* what) {
            std::vector<double> t;
            for (int i = 0; i < 9; ++i) {
                QElapsedTimer e;
                e.start();
                (void)view->grabFramebuffer();
                t.push_back(e.nsecsElapsed() / 1e6);
            }
            qInfo("%-40s %.1f ms per frame", what, bench::median(t));
        };
        frame("empty");
        {
            for (int sub : {3, 5, 6}) {
                ObjectSession sp({"s", {}, "sphere"});
                auto pm = std::make_shared<PreparedObject>();
                pm->mesh.mesh = primitives::sphere(0.05, sub);
                scene.setObject(pm, nullptr, nullptr, cfg);
                frame(qPrintable(QString("sphere %1 triangles").arg(pm->mesh.mesh.faces.size())));
            }
        }
        scene.setShowSamples(false);
        scene.setShowCameras(false);
        scene.setMeshStyle(Scene3D::MeshStyle::Solid);
        scene.setObject(prep, nullptr, nullptr, cfg);
        frame("mesh, solid");
        scene.setMeshStyle(Scene3D::MeshStyle::Transparent);
        frame("mesh, transparent");
        scene.setShowSamples(true);
        scene.setObject(prep, samples, nullptr, cfg);
        frame("+ samples");
        scene.setObject(prep, samples, sel, cfg);
        frame("+ candidates and colour bar");
        scene.setShowCameras(true);
        scene.setCameras(poses, cfg);
        frame("+ camera frustums");
        scene.setMeshStyle(Scene3D::MeshStyle::Solid);
        frame("all, mesh solid");
    }

    void stallsWithFiveObjects() {
        std::vector<std::string> files;
        for (const char* name : {"bunny00.off", "ChineseDragon-10kv.off", "elephant.off",
                                 "femur.off", "fandisk.off"}) {
            const auto p = bench::cgalMesh(name);
            if (p.empty())
                QFAIL(qPrintable(QString("cannot extract %1 from libcgal-dev's data").arg(name)));
            files.push_back(p.string());
        }
        Config cfg;
        cfg.mesh.fit_size = 0.1;
        MainWindow w(cfg, collectInputs(files));
        w.resize(1600, 1100);
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        QTRY_VERIFY_WITH_TIMEOUT(settled(w), 180000);
        QTest::qWait(300);
        auto* list = w.findChild<QListWidget*>("objectList");
        QVERIFY(list && list->count() == 5);
        {
            std::vector<double> t, t3;
            for (int i = 0; i < 9; ++i) {
                QElapsedTimer e;
                e.start();
                list->repaint();
                t.push_back(e.nsecsElapsed() / 1e6);
                e.restart();
                (void)w.view3d()->grabFramebuffer();
                t3.push_back(e.nsecsElapsed() / 1e6);
            }
            qInfo("repaint of the object list: %.1f ms; a frame of the 3D view %.1f ms",
                  bench::median(t), bench::median(t3));
        }
        StallMeter meter;
        auto measure = [&](const char* what, auto action) {
            QTest::qWait(200);
            meter.reset();
            action();
            if (!waitUntil([&] { return settled(w); }, 180000))
                qFatal("%s: not settled after 180 s", what);
            QTest::qWait(100); // the frame after the last result
            const double ms = meter.worstMs();
            qInfo("%s: GUI-thread stall %.1f ms", what, ms);
            return ms;
        };
        std::vector<double> switches, presets;
        for (int round = 0; round < 2; ++round)
            for (int i : {1, 2, 3, 4, 0})
                switches.push_back(measure(qPrintable(QString("switch to object %1").arg(i)),
                                           [&] { list->setCurrentRow(i); }));
        const QStringList names = w.parameters()->presetNames();
        QStringList order;
        for (const char* p : {"Franka", "Robotiq 2F", "Vacuum cup, 20", "Robotiq 3-F", "Paper"})
            for (const QString& n : names)
                if (n.startsWith(p))
                    order << n;
        QCOMPARE(order.size(), 5);
        for (const QString& p : order)
            presets.push_back(
                measure(qPrintable("preset " + p), [&] { w.parameters()->applyPreset(p); }));
        qInfo("median GUI-thread stall: object switch %.1f ms (max %.1f), preset change %.1f ms "
              "(max %.1f)",
              bench::median(switches), *std::max_element(switches.begin(), switches.end()),
              bench::median(presets), *std::max_element(presets.begin(), presets.end()));
    }
};

namespace {

/// Times every event the GUI thread delivers (outermost notify calls only) and remembers the
/// slowest: what a stall was spent on.
class TimedApplication : public QApplication {
public:
    using QApplication::QApplication;
    bool notify(QObject* receiver, QEvent* e) override {
        if (depth_++ > 0) {
            const bool r = QApplication::notify(receiver, e);
            --depth_;
            return r;
        }
        QElapsedTimer t;
        t.start();
        const QString what = QStringLiteral("%1 (%2) event %3")
                                 .arg(receiver->metaObject()->className(), receiver->objectName())
                                 .arg(int(e->type()));
        const bool r = QApplication::notify(receiver, e);
        --depth_;
        const double ms = t.nsecsElapsed() / 1e6;
        if (ms > 50)
            qInfo("  slow event: %.1f ms in %s", ms, qPrintable(what));
        return r;
    }

private:
    int depth_ = 0;
};

} // namespace

int main(int argc, char** argv) {
    BenchGui::initMain();
    TimedApplication app(argc, argv);
    BenchGui bench;
    return QTest::qExec(&bench, argc, argv);
}

#include "bench_gui.moc"
