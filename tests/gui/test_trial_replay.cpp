// Physics trial replay in the inspector (issue 4): select a candidate in the table, run its
// trials from the "Physics trials" panel, and watch them: the outcomes listed are exactly those
// of the core (and of the metric, when simulated_success is enabled); play advances the frames
// (object and fingertips move, the gravity arrow shows), pause stops, the slider scrubs to any
// frame and the object's actor takes the recorded pose; clicking a direction jumps to it; a long
// run can be cancelled, also while its collision model is built, and each phase shows its
// progress; closing the window stops the workers; the candidate table gains the
// simulated_success column. Captures go to
// $GF_SCREENSHOT_DIR when set.
#include "core/physics/Physics.h"
#include "core/pipeline/ObjectSession.h"
#include "ui/CandidateTable.h"
#include "ui/Controller.h"
#include "ui/GuiMain.h"
#include "ui/MainWindow.h"
#include "ui/Scene3D.h"
#include "ui/TrialPanel.h"
#include "ui/VtkView.h"

#include <QComboBox>
#include <QDockWidget>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QSlider>
#include <QTableView>
#include <QTemporaryDir>
#include <QToolButton>
#include <QtTest>

#include "support/GuiTestUtil.h"

#include <vtkActor.h>
#include <vtkMatrix4x4.h>

#include <cmath>

using namespace gf;
using namespace gf::ui;

class TestTrialReplay : public QObject {
    Q_OBJECT
public:
    static void initMain() { gftest::initGuiTestMain(); }

private:
    std::unique_ptr<MainWindow> w_;
    QTemporaryDir tmp_;
    QString dir_;

    const ObjectState& current() const {
        return w_->controller()->object(w_->controller()->current());
    }
    TrialPanel* panel() const { return w_->trialPanel(); }

    template <class Pred> void waitForSelection(Pred pred) {
        QTRY_VERIFY_WITH_TIMEOUT(gftest::selectionShown(*w_, pred, false), 120000);
    }

    void clickRow(int row) { gftest::clickCandidateRow(*w_, gftest::candidateInRow(*w_, row)); }

    const GraspCandidate& selectedCandidate() const {
        for (const auto& c : current().selection->candidates)
            if (c.id == w_->scene()->selected())
                return c;
        qFatal("no selected candidate");
    }

    Isometry meshPose() const {
        vtkMatrix4x4* m = w_->scene()->meshActor()->GetUserMatrix();
        Isometry t = Isometry::Identity();
        if (!m)
            return t;
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j)
                t.linear()(i, j) = m->GetElement(i, j);
            t.translation()[i] = m->GetElement(i, 3);
        }
        return t;
    }

    void runAndWait() {
        QSignalSpy done(panel(), &TrialPanel::trialsFinished);
        auto* run = panel()->findChild<QPushButton*>("runTrials");
        QVERIFY(run && run->isEnabled());
        QTest::mouseClick(run, Qt::LeftButton);
        QTRY_VERIFY_WITH_TIMEOUT(done.count() == 1, 120000);
        QCOMPARE(done.at(0).at(0).toBool(), true);
    }

private slots:
    void initTestCase() {
        QVERIFY(tmp_.isValid());
        dir_ = qEnvironmentVariableIsSet("GF_SCREENSHOT_DIR")
                   ? qEnvironmentVariable("GF_SCREENSHOT_DIR")
                   : tmp_.path();
        Config cfg;
        cfg.sampling.count = 300;
        cfg.selection.max_candidates = 12;
        cfg.render.views = 1;
        cfg.metrics.enabled = {"force_closure", "epsilon", "simulated_success"};
        w_ = std::make_unique<MainWindow>(cfg, demoObjects());
        w_->resize(1600, 1150);
        w_->show();
        QVERIFY(QTest::qWaitForWindowExposed(w_.get()));
        w_->controller()->setCurrent(1); // the cube
        waitForSelection([&] {
            const auto& c = current().selection->candidates;
            return !c.empty() && c.front().metrics.count("simulated_success");
        });
        // The dock is tabbed with the funnel: bring it to the front.
        for (QDockWidget* d : w_->findChildren<QDockWidget*>())
            if (d->objectName() == "trialsDock")
                d->raise();
    }

    void tableHasTheColumn() {
        const auto& cols = w_->table()->model()->columns();
        QVERIFY(std::find(cols.begin(), cols.end(), "simulated_success") != cols.end());
        for (const auto& c : current().selection->candidates) {
            QCOMPARE(c.trials.size(), std::size_t(6));
            const double v = c.metrics.at("simulated_success");
            QVERIFY(v >= 0 && v <= 1);
        }
    }

    void runReplaysTheOutcomesOfTheCore() {
        auto* run = panel()->findChild<QPushButton*>("runTrials");
        QVERIFY(!run->isEnabled()); // nothing selected yet
        clickRow(0);
        const GraspCandidate c = selectedCandidate();
        // The evaluation's outcomes are listed at once.
        auto* list = panel()->findChild<QListWidget*>("trialDirections");
        QCOMPARE(list->count(), 6);
        {
            // The evaluation's model is reused: the run starts with the trials, and says so.
            QSignalSpy finished(panel(), &TrialPanel::trialsFinished);
            QTest::mouseClick(panel()->findChild<QPushButton*>("runTrials"), Qt::LeftButton);
            QVERIFY2(panel()->phaseText().startsWith("Trials: 0 of 6"),
                     qPrintable(panel()->phaseText()));
            QTRY_VERIFY_WITH_TIMEOUT(finished.count() == 1, 120000);
            QCOMPARE(finished.at(0).at(0).toBool(), true);
            QCOMPARE(panel()->phaseText(), QString("Done."));
        }
        // The evaluation's collision model is reused, not rebuilt.
        QVERIFY(current().collision);
        QCOMPARE(panel()->lastModelSeconds(), 0.0);
        QCOMPARE(int(panel()->runs().size()), 6);
        QCOMPARE(list->count(), 6);
        // Recorded trials decide exactly what the metric decided.
        for (std::size_t d = 0; d < 6; ++d) {
            const TrialOutcome& a = panel()->runs()[d].outcome;
            const TrialOutcome& b = c.trials[d];
            QCOMPARE(a.result, b.result);
            QCOMPARE(a.success, b.success);
            QCOMPARE(a.translation, b.translation);
            QVERIFY(list->item(int(d))->text().contains(QString::fromStdString(a.result)));
        }
        QVERIFY(panel()->frameCount() > 6 * 20);
        QCOMPARE(panel()->currentFrame(), 0);
        QVERIFY(w_->scene()->replaying());
        // The fingertips are drawn: two cubes, where the frame puts them.
        QCOMPARE(int(w_->scene()->trialFingers().size()), 2);
        QVERIFY(panel()->findChild<QLabel*>("trialTitle")->text().contains("simulated_success"));
    }

    void playPauseAndScrub() {
        auto* play = panel()->findChild<QToolButton*>("playTrials");
        auto* slider = panel()->findChild<QSlider*>("trialTime");
        QVERIFY(play->isEnabled());
        const QImage before = w_->view3d()->grabFramebuffer();
        QTest::mouseClick(play, Qt::LeftButton);
        QVERIFY(panel()->playing());
        QTRY_VERIFY_WITH_TIMEOUT(slider->value() > 30, 10000);
        QTest::mouseClick(play, Qt::LeftButton);
        QVERIFY(!panel()->playing());
        const int paused = slider->value();
        QTest::qWait(300);
        QCOMPARE(slider->value(), paused);

        // Scrub to the last frame of the third direction (gravity along +y): the object's actor
        // takes the recorded pose, the gravity arrow is on, the picture changed.
        int last = -1;
        for (int i = 0; i < panel()->frameCount(); ++i) {
            slider->setValue(i);
            if (panel()->currentDirection() == 2)
                last = i;
        }
        QVERIFY(last > 0);
        slider->setValue(last);
        QCOMPARE(panel()->currentDirection(), 2);
        const TrialFrame& f = panel()->frame(last);
        QVERIFY(f.gravityOn);
        QVERIFY(w_->scene()->gravityArrowVisible());
        const Isometry shown = meshPose();
        QVERIFY((shown.matrix() - f.object.matrix()).cwiseAbs().maxCoeff() < 1e-9);
        vtkMatrix4x4* fm = w_->scene()->trialFingers()[1]->GetUserMatrix();
        QVERIFY(std::abs(fm->GetElement(0, 3) - f.fingers[1].translation().x()) < 1e-12);
        QApplication::processEvents();
        const QImage after = w_->view3d()->grabFramebuffer();
        QVERIFY(before != after);
        after.save(dir_ + "/trial-replay-3d.png");
        gftest::windowPicture(*w_).save(dir_ + "/trial-replay-window.png");

        // Clicking a direction in the list jumps to its first frame.
        auto* list = panel()->findChild<QListWidget*>("trialDirections");
        list->setCurrentRow(4);
        QCOMPARE(panel()->currentDirection(), 4);
        QVERIFY(!panel()->frame(panel()->currentFrame()).gravityOn ||
                panel()->frame(panel()->currentFrame()).time < 0.5);
        QVERIFY(panel()->findChild<QLabel*>("trialTimeLabel")->text().contains("Direction 5"));
    }

    void selectingAnotherCandidateEndsTheReplay() {
        QVERIFY(w_->scene()->replaying());
        clickRow(1);
        QVERIFY(!w_->scene()->replaying());
        QVERIFY(w_->scene()->meshActor()->GetUserMatrix() == nullptr);
        QCOMPARE(panel()->frameCount(), 0);
        QVERIFY(w_->scene()->trialFingers().empty());
        QVERIFY(w_->scene()->gripperParts() > 0); // the jaws are back
    }

    void longTrialsCanBeCancelled() {
        // A 60 s hold with recording takes many seconds; cancel stops it. A firm grip, so that
        // the trials hold (a dropped object ends its trial at once, and every trial of a weak
        // grasp would be over before the click).
        Config cfg = w_->controller()->config();
        cfg.physics.hold_time = 60;
        cfg.physics.grip_force = 200;
        panel()->setCandidate(current().prepared, &selectedCandidate(), cfg);
        QSignalSpy done(panel(), &TrialPanel::trialsFinished);
        panel()->runTrials();
        QVERIFY(panel()->running());
        QTest::qWait(200);
        QTest::mouseClick(panel()->findChild<QPushButton*>("cancelTrials"), Qt::LeftButton);
        QTRY_VERIFY_WITH_TIMEOUT(done.count() == 1, 60000);
        QCOMPARE(done.at(0).at(0).toBool(), false);
        QVERIFY(!panel()->running());
        QVERIFY(panel()->findChild<QLabel*>("trialTitle")->text().contains("cancelled"));
    }

    void cancelWhileTheCollisionModelIsBuilt() {
        // Collision settings no model was built for: the run starts with the decomposition, and
        // the panel says so; Cancel stops it (the core polls the flag in both phases).
        Config cfg = w_->controller()->config();
        cfg.physics.collision = "hacd";
        panel()->setCandidate(current().prepared, &selectedCandidate(), cfg);
        QSignalSpy done(panel(), &TrialPanel::trialsFinished);
        panel()->runTrials();
        QVERIFY(panel()->running());
        QVERIFY2(panel()->phaseText().contains("collision model"),
                 qPrintable(panel()->phaseText()));
        auto* cancel = panel()->findChild<QPushButton*>("cancelTrials");
        QVERIFY(cancel->isEnabled());
        QTest::mouseClick(cancel, Qt::LeftButton);
        QCOMPARE(panel()->phaseText(), QString("Cancelling…"));
        QVERIFY(!cancel->isEnabled());
        QTRY_VERIFY_WITH_TIMEOUT(done.count() == 1, 120000);
        QCOMPARE(done.at(0).at(0).toBool(), false);
        QVERIFY(panel()->findChild<QLabel*>("trialTitle")->text().contains("cancelled"));
        QCOMPARE(panel()->phaseText(), QString("Cancelled."));
    }

    void quittingStopsTheWorkers() {
        // Long trials and a long recompute running; closing the window stops both, and
        // destroying it (what the end of main does) joins them.
        Config cfg = w_->controller()->config();
        cfg.physics.hold_time = 60;
        panel()->setCandidate(current().prepared, &selectedCandidate(), cfg);
        panel()->runTrials();
        QVERIFY(panel()->running());
        Config big = w_->controller()->config();
        big.sampling.count = 50000;
        w_->controller()->setConfig(big);
        QVERIFY(w_->controller()->busy());
        QTest::qWait(200);
        w_->close();
        QTRY_VERIFY_WITH_TIMEOUT(!panel()->running() && !w_->controller()->busy(), 60000);
        w_.reset();
    }

    void cleanupTestCase() { w_.reset(); }
};

QTEST_MAIN(TestTrialReplay)
#include "test_trial_replay.moc"
