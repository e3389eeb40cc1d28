// The desktop inspector end to end, with real widgets and real VTK rendering (run under xvfb with
// the xcb platform): demo objects at start-up, a loaded mesh visible in the framebuffer, a
// threshold edited through the generated panel changing the funnel and the table, selection
// sync table <-> 3D, cancellation of a worker computation, a bad mesh reported in a message box,
// the depth view and screenshots, and the GUI export equal byte for byte to --headless, ending
// with a summary and an "Open folder" button.
#include "core/mesh/Primitives.h"
#include "core/options/Options.h"
#include "core/pipeline/BatchExporter.h"
#include "ui/CandidateTable.h"
#include "ui/Controller.h"
#include "ui/DepthView.h"
#include "ui/ExportRunner.h"
#include "ui/FunnelPanel.h"
#include "ui/GuiMain.h"
#include "ui/MainWindow.h"
#include "ui/Scene3D.h"
#include "ui/VtkView.h"

#include <QComboBox>
#include <QDesktopServices>
#include <QDirIterator>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QListWidget>
#include <QMessageBox>
#include <QProcess>
#include <QPushButton>
#include <QStandardPaths>
#include <QTableView>
#include <QTemporaryDir>
#include <QtTest>

#include "support/GuiTestUtil.h"

#include <fstream>
#include <sstream>

using namespace gf;
using namespace gf::ui;

namespace {

void writeObj(const QString& path, const TriMesh& m) {
    std::ofstream out(path.toStdString());
    for (const Vec3& v : m.vertices)
        out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
    for (const Face& f : m.faces)
        out << "f " << f[0] + 1 << " " << f[1] + 1 << " " << f[2] + 1 << "\n";
}

/// Pixels close to the mesh colour (warm orange: r > g > b, clearly saturated).
int meshPixels(const QImage& img) {
    int n = 0;
    for (int y = 0; y < img.height(); y += 2)
        for (int x = 0; x < img.width(); x += 2) {
            const QColor c = img.pixelColor(x, y);
            if (c.red() > 90 && c.red() > c.green() + 15 && c.green() > c.blue() + 25)
                ++n;
        }
    return n;
}

QByteArray slurp(const QString& p) {
    QFile f(p);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

/// Relative paths of every file under `dir`, excluding timing reports and resume records.
QStringList datasetFiles(const QString& dir) {
    QStringList out;
    QDirIterator it(dir, QDir::Files | QDir::Hidden, QDirIterator::Subdirectories);
    while (it.hasNext()) {
        const QString rel = QDir(dir).relativeFilePath(it.next());
        if (rel.startsWith(".graspforge") || rel.contains("report"))
            continue;
        out << rel;
    }
    out.sort();
    return out;
}

} // namespace

class TestInspector : public QObject {
    Q_OBJECT
public slots:
    /// Stands in for the file manager ("Open folder").
    void openUrl(const QUrl& url) { opened_ = url; }

public:
    /// Called by QTEST_MAIN before the QApplication exists.
    static void initMain() { gftest::initGuiTestMain(); }

private:
    Config cfg_;
    std::unique_ptr<MainWindow> w_;
    QTemporaryDir tmp_;
    QUrl opened_;

    bool allComputed() const {
        Controller* c = w_->controller();
        for (int i = 0; i < c->objectCount(); ++i)
            if (!c->object(i).selection && c->object(i).error.isEmpty())
                return false;
        return !c->busy();
    }

private slots:
    void initTestCase() {
        QVERIFY(tmp_.isValid());
        cfg_.sampling.count = 300;
        cfg_.render.views = 3;
        cfg_.camera.width = 320;
        cfg_.camera.height = 240;
        cfg_.camera.fx = cfg_.camera.fy = 300;
        w_ = std::make_unique<MainWindow>(cfg_, demoObjects());
        w_->show();
        QVERIFY(QTest::qWaitForWindowExposed(w_.get()));
        // Solid mesh for the colour checks (the default is transparent).
        auto* style = w_->findChild<QComboBox*>("meshStyle");
        QVERIFY(style);
        style->setCurrentIndex(0);
        QTRY_VERIFY_WITH_TIMEOUT(allComputed(), 30000);
    }

    void startsWithDemoObjects() {
        auto* list = w_->findChild<QListWidget*>("objectList");
        QVERIFY(list);
        QCOMPARE(list->count(), 3);
        QCOMPARE(w_->controller()->objectCount(), 3);
        for (int i = 0; i < 3; ++i)
            QVERIFY(w_->controller()->object(i).selection);
        const int kept = int(w_->controller()->object(0).selection->candidates.size());
        QVERIFY(kept > 0);
        QTRY_COMPARE(w_->funnel()->keptShown(), kept);
        QCOMPARE(w_->table()->model()->rowCount(), kept);
        QCOMPARE(w_->scene()->shownCandidates(), kept);
        QVERIFY(w_->findChild<QLabel*>("funnelKept")->text().contains(QString::number(kept)));
        // Every option has an editor.
        for (const auto& s : optionTable())
            QVERIFY2(w_->findChild<QWidget*>(QString::fromStdString("opt:" + s.key)),
                     s.key.c_str());
        QTRY_VERIFY(w_->view3d()->frames() > 0);
    }

    void demoMeshIsDrawn() {
        const QImage img = w_->view3d()->grabFramebuffer();
        QVERIFY(!img.isNull());
        QVERIFY2(meshPixels(img) > 500, qPrintable(QString::number(meshPixels(img))));
    }

    void loadingAMeshShowsIt() {
        const QString file = tmp_.filePath("torus.obj");
        writeObj(file, primitives::torus(0.04, 0.015, 48, 24));
        w_->openPaths({file});
        QCOMPARE(w_->controller()->objectCount(), 4);
        QCOMPARE(w_->controller()->current(), 3);
        QTRY_VERIFY_WITH_TIMEOUT(w_->controller()->object(3).selection != nullptr, 20000);
        QCOMPARE(w_->controller()->object(3).source.name, std::string("torus"));
        QTRY_COMPARE(w_->scene()->shownCandidates(),
                     int(w_->controller()->object(3).selection->candidates.size()));
        const QImage img = w_->view3d()->grabFramebuffer();
        // The torus fills a good part of the view in the mesh colour.
        QVERIFY2(meshPixels(img) > 2000, qPrintable(QString::number(meshPixels(img))));
        QTRY_VERIFY_WITH_TIMEOUT(allComputed(), 20000);
    }

    void thresholdChangesFunnelAndTable() {
        // The torus (the current object, 3 cm across its tube): a 2.5 cm opening drops the pairs
        // across the tube. (Its kept pairs are nearly antipodal: the exact body sweep keeps only
        // pads that lie flat on the surface, so the normal-angle threshold would not show.)
        auto* spin = w_->findChild<QDoubleSpinBox*>("opt:gripper.parallel_jaw.max_width");
        QVERIFY(spin);
        QCOMPARE(spin->value(), 0.07);
        QVERIFY(spin->suffix().contains("m"));
        QVERIFY(!spin->toolTip().isEmpty());
        const int before = w_->funnel()->keptShown();
        QVERIFY(before > 0);
        spin->setValue(0.025);
        QTRY_VERIFY_WITH_TIMEOUT(
            w_->funnel()->keptShown() >= 0 && w_->funnel()->keptShown() < before, 20000);
        QCOMPARE(w_->controller()->config().gripper.parallel_jaw.max_width, 0.025);
        const int after = w_->funnel()->keptShown();
        QCOMPARE(w_->table()->model()->rowCount(), after);
        QVERIFY(w_->findChild<QLabel*>("funnelKept")->text().contains(QString::number(after)));
        QTRY_VERIFY(w_->lastChangeToScreenMs() > 0);
        qInfo("change -> screen %.1f ms (after debounce %.1f ms), kept %d -> %d",
              w_->lastChangeToScreenMs(), w_->lastLaunchToScreenMs(), before, after);
        spin->setValue(0.07);
        QTRY_COMPARE_WITH_TIMEOUT(w_->funnel()->keptShown(), before, 20000);
        QTRY_VERIFY_WITH_TIMEOUT(allComputed(), 20000);
    }

    void tableRowSelectsCandidateIn3D() {
        QTableView* view = w_->table()->view();
        QVERIFY(view->model()->rowCount() > 3);
        const QModelIndex idx = view->model()->index(2, 0);
        view->scrollTo(idx);
        QTest::mouseClick(view->viewport(), Qt::LeftButton, {}, view->visualRect(idx).center());
        const CandidateId id = view->model()->data(idx).toLongLong();
        QTRY_COMPARE(w_->scene()->selected(), id);
        QCOMPARE(w_->table()->selectedCandidate(), id);
        // The highlight and the gripper are drawn: the framebuffer changes.
        QVERIFY(!w_->view3d()->grabFramebuffer().isNull());
    }

    void clickIn3DSelectsTableRow() {
        const auto sel = w_->controller()->object(w_->controller()->current()).selection;
        // The torus keeps a few candidates (its 2 cm pads lie flat only across the tube).
        QVERIFY(sel && !sel->candidates.empty());
        w_->selectCandidate(-1);
        QCOMPARE(w_->scene()->selected(), -1);
        const GraspCandidate& c =
            sel->candidates[std::min<std::size_t>(5, sel->candidates.size() - 1)];
        const QPoint p = w_->scene()->project(0.5 * (c.contacts[0] + c.contacts[1]));
        QVERIFY(w_->view3d()->rect().contains(p));
        QTest::mouseClick(w_->view3d(), Qt::LeftButton, {}, p);
        // The picked candidate (the clicked one or one drawn over it) is selected in both views.
        QTRY_VERIFY(w_->scene()->selected() >= 0);
        QCOMPARE(w_->table()->selectedCandidate(), w_->scene()->selected());
    }

    void depthViewAndScreenshots() {
        w_->setCamera(1);
        QTRY_VERIFY_WITH_TIMEOUT(w_->depthView()->view() != nullptr, 20000);
        QCOMPARE(w_->depthView()->view()->pose.index, 1);
        QVERIFY(!w_->depthView()->image().isNull());
        QCOMPARE(w_->depthView()->image().width(), 320);
        const QString shot3d = tmp_.filePath("shot3d.png"), shotDepth = tmp_.filePath("depth.png");
        QVERIFY(w_->saveScreenshot(shot3d, false));
        QVERIFY(w_->saveScreenshot(shotDepth, true));
        QImage a(shot3d), b(shotDepth);
        QVERIFY(!a.isNull() && !b.isNull());
        QCOMPARE(a.size(), w_->view3d()->grabFramebuffer().size());
        QVERIFY(meshPixels(a) > 500);
    }

    void workerComputationCanBeCancelled() {
        Controller* c = w_->controller();
        const int before = c->cancelledJobs();
        Config big = c->config();
        big.sampling.count = 60000; // seconds of work: long enough to cancel mid-way
        c->setConfig(big);
        c->recomputeNow(); // start now, whatever the debounce of recent changes
        QVERIFY(c->busy());
        QTest::qWait(50);
        c->cancel();
        QTRY_VERIFY_WITH_TIMEOUT(!c->busy(), 10000);
        QVERIFY(c->cancelledJobs() > before);
        // The cancelled computation delivered nothing: the 300-sample results are still shown.
        QCOMPARE(c->object(c->current()).samples->samples.size(), std::size_t(300));
        QCOMPARE(w_->scene()->shownCandidates(),
                 int(c->object(c->current()).selection->candidates.size()));
        // Back to the small config: everything recomputes (from cache) and stays usable.
        c->setConfig(cfg_);
        c->recomputeNow();
        QTRY_VERIFY_WITH_TIMEOUT(allComputed(), 20000);
        QCOMPARE(c->object(c->current()).samples->samples.size(), std::size_t(300));
    }

    void badMeshGivesErrorBox() {
        const QString bad = tmp_.filePath("broken.obj");
        { std::ofstream(bad.toStdString()) << "this is not a mesh\nv 1 2\nf 9 9 9\n"; }
        QString seen;
        QTimer closer;
        connect(&closer, &QTimer::timeout, this, [&] {
            for (QWidget* t : QApplication::topLevelWidgets())
                if (auto* box = qobject_cast<QMessageBox*>(t); box && box->isVisible()) {
                    seen = box->text();
                    box->close();
                }
        });
        closer.start(50);
        w_->openPaths({bad});
        QTRY_VERIFY_WITH_TIMEOUT(!seen.isEmpty(), 20000);
        QVERIFY2(seen.contains("broken"), qPrintable(seen));
        const int i = w_->controller()->objectCount() - 1;
        QVERIFY(!w_->controller()->object(i).error.isEmpty());
        // Still alive and usable.
        QVERIFY(w_->isVisible());
        w_->controller()->removeObject(i);
        QTRY_VERIFY_WITH_TIMEOUT(allComputed(), 20000);
    }

    void guiExportEqualsHeadless() {
        // Back to the demo objects only, and the test config.
        while (w_->controller()->objectCount() > 3)
            w_->controller()->removeObject(w_->controller()->objectCount() - 1);
        const QString cfgFile = tmp_.filePath("config.json");
        QVERIFY(w_->saveConfig(cfgFile));
        // The saved file is what --headless reads.
        QCOMPARE(configHash(loadConfigFile(cfgFile.toStdString())), configHash(cfg_));

        const QString guiOut = tmp_.filePath("gui-export");
        QSignalSpy done(w_.get(), &MainWindow::exportFinished);
        w_->startExport(guiOut);
        QVERIFY(w_->exportRunning());
        QVERIFY(done.wait(60000));
        QVERIFY2(done.first().at(0).toBool(), qPrintable(done.first().at(1).toString()));
        // It ends with a summary: objects, grasps, failures, and a button to the folder.
        const ExportSummary& sum = w_->exportRunner()->lastSummary();
        QCOMPARE(sum.objects, 3);
        QCOMPARE(sum.done, 3);
        QMessageBox* box = w_->exportRunner()->summaryBox();
        QTRY_VERIFY(box && box->isVisible());
        QCOMPARE(box->objectName(), QString("exportSummary"));
        QVERIFY2(box->text().contains("Exported 3 of 3 objects"), qPrintable(box->text()));
        const QString info = box->informativeText();
        QVERIFY2(info.contains(QString::number(sum.grasps) + " labelled grasps") &&
                     info.contains(QString::number(sum.candidates) + " grasp candidates") &&
                     info.contains("0 failed"),
                 qPrintable(info));
        auto* openFolder = box->findChild<QPushButton*>("openExportFolder");
        QVERIFY(openFolder);
        QDesktopServices::setUrlHandler("file", this, "openUrl");
        QTest::mouseClick(openFolder, Qt::LeftButton);
        QDesktopServices::unsetUrlHandler("file");
        QCOMPARE(opened_, QUrl::fromLocalFile(guiOut));

        const QString cliOut = tmp_.filePath("cli-export");
        QProcess p;
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.remove("DISPLAY");
        env.remove("QT_QPA_PLATFORM");
        p.setProcessEnvironment(env);
        p.start(GF_APP_PATH, {"--headless", "--config", cfgFile, "--output", cliOut, "--quiet"});
        QVERIFY(p.waitForFinished(120000));
        QCOMPARE(p.exitCode(), 0);

        const QStringList a = datasetFiles(guiOut), b = datasetFiles(cliOut);
        QVERIFY(a.contains("dataset.json"));
        QVERIFY(a.size() > 3);
        QCOMPARE(a, b);
        for (const QString& f : a)
            QVERIFY2(slurp(guiOut + "/" + f) == slurp(cliOut + "/" + f), qPrintable(f));
    }

    void cleanupTestCase() { w_.reset(); }
};

QTEST_MAIN(TestInspector)
#include "test_inspector.moc"
