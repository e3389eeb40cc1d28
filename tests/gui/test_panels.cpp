// Each view of the inspector in the states people use: rejected pairs with the filter legend,
// the selected candidate with its gripper, camera frustums, a view's depth image and point
// cloud, the gripper switch, presets and reset (the pictures themselves are compared with
// baselines in test_render_baselines). Window captures go to $GF_SCREENSHOT_DIR when set (for a
// human look), otherwise into a temporary folder.
#include "core/options/Options.h"
#include "core/pipeline/ObjectSession.h"
#include "ui/CandidateTable.h"
#include "ui/Controller.h"
#include "ui/DepthView.h"
#include "ui/FunnelPanel.h"
#include "ui/GuiMain.h"
#include "ui/MainWindow.h"
#include "ui/ParameterPanel.h"
#include "ui/Scene3D.h"
#include "ui/VtkView.h"

#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QPushButton>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QToolBar>
#include <QtTest>

#include "support/GuiTestUtil.h"

using namespace gf;
using namespace gf::ui;

class TestPanels : public QObject {
    Q_OBJECT
public:
    static void initMain() { gftest::initGuiTestMain(); }

private:
    std::unique_ptr<MainWindow> w_;
    QTemporaryDir tmp_;
    QString dir_;

    void capture(const QString& name) {
        QApplication::processEvents();
        const QImage img = gftest::windowPicture(*w_);
        QVERIFY(!img.isNull());
        QVERIFY(img.save(dir_ + "/" + name + ".png"));
    }
    QAction* action(const QString& text) {
        for (QAction* a : w_->findChild<QToolBar*>("viewToolbar")->actions())
            if (a->text() == text)
                return a;
        return nullptr;
    }

private slots:
    void initTestCase() {
        dir_ = qEnvironmentVariableIsSet("GF_SCREENSHOT_DIR")
                   ? qEnvironmentVariable("GF_SCREENSHOT_DIR")
                   : tmp_.path();
        Config cfg;
        cfg.sampling.count = 400;
        cfg.render.views = 4;
        w_ = std::make_unique<MainWindow>(cfg, demoObjects());
        w_->show();
        QVERIFY(QTest::qWaitForWindowExposed(w_.get()));
        QTRY_VERIFY_WITH_TIMEOUT(w_->controller()->object(0).selection && !w_->controller()->busy(),
                                 30000);
        capture("01-start");
    }

    void rejectedWithLegend() {
        QAction* rej = action("Rejected");
        QVERIFY(rej);
        rej->setChecked(true);
        const auto sel = w_->controller()->object(0).selection;
        QVERIFY(!sel->rejected.empty());
        QCOMPARE(w_->scene()->shownRejected(),
                 int(std::min<std::size_t>(sel->rejected.size(), Scene3D::kMaxRejected)));
        QVERIFY(w_->scene()->legendVisible());
        capture("02-rejected");
        rej->setChecked(false);
        QCOMPARE(w_->scene()->shownRejected(), 0);
    }

    void selectedCandidateWithGripper() {
        w_->controller()->setCurrent(2); // the cylinder
        QTRY_VERIFY_WITH_TIMEOUT(w_->funnel()->keptShown() > 0 && !w_->controller()->busy(), 20000);
        const GraspCandidate& c0 = w_->controller()->object(2).selection->candidates.front();
        const CandidateId id = c0.id;
        qInfo("c0 p1 %g %g %g p2 %g %g %g axis %g %g %g approach %g %g %g", c0.contacts[0].x(),
              c0.contacts[0].y(), c0.contacts[0].z(), c0.contacts[1].x(), c0.contacts[1].y(),
              c0.contacts[1].z(), c0.axis.x(), c0.axis.y(), c0.axis.z(), c0.approach.x(),
              c0.approach.y(), c0.approach.z());
        w_->selectCandidate(id);
        QCOMPARE(w_->scene()->selected(), id);
        QCOMPARE(w_->table()->selectedCandidate(), id);
        QCOMPARE(w_->scene()->gripperParts(), 4);
        w_->findChild<QComboBox*>("meshStyle")->setCurrentIndex(0);
        w_->scene()->resetCamera();
        capture("03-gripper");
        w_->findChild<QComboBox*>("meshStyle")->setCurrentIndex(1);
        w_->selectCandidate(-1);
        QCOMPARE(w_->scene()->gripperParts(), 0);
    }

    void camerasDepthAndPointCloud() {
        QCOMPARE(w_->scene()->frustums(), 4);
        w_->setCamera(2);
        QTRY_VERIFY_WITH_TIMEOUT(w_->depthView()->view() != nullptr, 20000);
        QCOMPARE(w_->depthView()->view()->pose.index, 2);
        // Some pixels have a return (object in view), some do not (background).
        const auto& d = w_->depthView()->view()->noisy.depth;
        QVERIFY(std::count_if(d.begin(), d.end(), [](float z) { return z > 0; }) > 100);
        QVERIFY(std::count(d.begin(), d.end(), 0.0f) > 100);
        auto* cloud = w_->findChild<QCheckBox*>("depthCloud");
        QVERIFY(cloud);
        cloud->setChecked(true);
        QVERIFY(w_->scene()->cloudPoints() > 100);
        w_->scene()->resetCamera();
        capture("04-depth-cloud");
        cloud->setChecked(false);
        QCOMPARE(w_->scene()->cloudPoints(), 0);
    }

    void gripperSwitchChangesTheFunnel() {
        // Switching gripper.type in the panel recomputes with that gripper: the funnel lists its
        // own filters and the candidates have its number of contacts. Nothing crashes on the way.
        auto* type = w_->findChild<QComboBox*>("opt:gripper.type");
        QVERIFY(type);
        auto* funnel = w_->findChild<QTableWidget*>("funnelTable");
        QVERIFY(funnel);
        const std::vector<std::pair<QString, std::pair<QString, std::size_t>>> cases = {
            {"vacuum", {"contact_ring", 1}},
            {"three_finger", {"triple_search", 3}},
            {"parallel_jaw", {"pair_search", 2}}};
        for (const auto& [name, expect] : cases) {
            const int idx = type->findText(name);
            QVERIFY2(idx >= 0, qPrintable(name));
            type->setCurrentIndex(idx);
            QTRY_VERIFY_WITH_TIMEOUT(w_->controller()->object(0).selection &&
                                         w_->controller()->object(0).selection->gripper ==
                                             name.toStdString() &&
                                         !w_->controller()->busy(),
                                     60000);
            QTRY_COMPARE_WITH_TIMEOUT(funnel->item(0, 0) ? funnel->item(0, 0)->text() : QString(),
                                      expect.first, 10000);
            const auto sel = w_->controller()->object(0).selection;
            QVERIFY(!sel->candidates.empty());
            for (const auto& c : sel->candidates)
                QCOMPARE(c.contacts.size(), expect.second);
            capture("06-gripper-" + name);
        }
    }

    void presetsAndReset() {
        ParameterPanel* panel = w_->parameters();
        const QStringList names = panel->presetNames();
        // Every preset file of resources/presets/ is offered, the paper's settings first.
        QCOMPARE(names.size(),
                 int(QDir(GF_SOURCE_DIR "/resources/presets").entryList({"*.json"}).size()));
        QCOMPARE(names.size(), 6);
        QVERIFY(names.first().startsWith("Paper"));
        QString franka;
        for (const QString& n : names)
            if (n.startsWith("Franka"))
                franka = n;
        QVERIFY(panel->applyPreset(franka));
        auto* width = w_->findChild<QDoubleSpinBox*>("opt:gripper.parallel_jaw.max_width");
        auto* depth = w_->findChild<QDoubleSpinBox*>("opt:gripper.parallel_jaw.jaw_depth");
        QCOMPARE(width->value(), 0.08);
        QCOMPARE(depth->value(), 0.04);
        QTRY_COMPARE(w_->controller()->config().gripper.parallel_jaw.max_width, 0.08);
        QVERIFY(!panel->applyPreset("no such preset"));
        // The paper's preset brings back its gravity-only trial at 20 N.
        QVERIFY(panel->applyPreset(names.first()));
        QTRY_COMPARE(w_->controller()->config().physics.grip_force, 20.0);
        QCOMPARE(w_->controller()->config().physics.shake_time, 0.0);
        // Reset all: every editor back to the default config.
        QTest::mouseClick(w_->findChild<QPushButton*>("resetAll"), Qt::LeftButton);
        QCOMPARE(width->value(), 0.07);
        QCOMPARE(configHash(w_->controller()->config()), configHash(Config()));
        QTRY_VERIFY_WITH_TIMEOUT(!w_->controller()->busy(), 30000);
    }

    void cleanupTestCase() { w_.reset(); }
};

QTEST_MAIN(TestPanels)
#include "test_panels.moc"
