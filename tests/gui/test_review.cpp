// Reviewing an export in the inspector, end to end with real widgets and VTK under Xvfb: a small
// dataset exported headless is opened (no recomputation), three candidates are pruned by clicks
// (3D view and table, Delete), one rule through "Prune where..." (live count and 3D preview),
// undone and redone, saved with Ctrl+S; the files read back hold exactly those statuses, equal
// to `graspforge prune` with the same rule, and stay valid. The rubber band selects exactly the
// candidates whose contacts project into it; closing with unsaved changes asks.
#include "core/common/Sha256.h"
#include "core/dataset/Review.h"
#include "ui/CandidateTable.h"
#include "ui/Controller.h"
#include "ui/DepthView.h"
#include "ui/FunnelPanel.h"
#include "ui/GuiMain.h"
#include "ui/MainActions.h"
#include "ui/MainWindow.h"
#include "ui/PruneWhereDialog.h"
#include "ui/ReviewSession.h"
#include "ui/Scene3D.h"
#include "ui/VtkView.h"

#include <QAction>
#include <QDialogButtonBox>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMessageBox>
#include <QPushButton>
#include <QTableView>
#include <QTemporaryDir>
#include <QTimer>
#include <QUndoStack>
#include <QtTest>

#include "support/CliRun.h"
#include "support/DatasetReader.h"
#include "support/GuiTestUtil.h"
#include "support/JsonSchema.h"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <set>

using namespace gf;
using namespace gf::ui;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::string fmt(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

/// Statuses of every object's candidates, read by the test's own reader: id -> "kept"/"pruned".
std::map<std::string, std::vector<std::string>> statuses(const QString& root) {
    std::map<std::string, std::vector<std::string>> out;
    const json m = json::parse(gftest::slurpFile(root.toStdString() + "/dataset.json"));
    for (const auto& o : m["objects"]) {
        const gftest::Labels L = gftest::readLabelFile(root.toStdString() + "/" +
                                                       o["labels"]["path"].get<std::string>());
        for (const auto& c : L.candidates)
            out[o["id"]].push_back(c.status);
    }
    return out;
}

} // namespace

class TestReview : public QObject {
    Q_OBJECT
public:
    static void initMain() { gftest::initGuiTestMain(); }

private:
    QTemporaryDir tmp_;
    std::unique_ptr<MainWindow> w_;
    QString a_, b_;
    std::string rule_;

    bool currentLoaded() const {
        Controller* c = w_->controller();
        if (c->current() < 0)
            return false;
        const ObjectState& o = c->object(c->current());
        return o.selection && o.prepared && !o.views.empty() &&
               w_->table()->model()->rowCount() == int(o.selection->candidates.size()) &&
               w_->scene()->shownCandidates() == int(o.selection->candidates.size());
    }
    const ObjectState& current() const {
        return w_->controller()->object(w_->controller()->current());
    }

private slots:
    void initTestCase() {
        QVERIFY(tmp_.isValid());
        a_ = tmp_.path() + "/a";
        b_ = tmp_.path() + "/b";
        const QString cfg = gftest::writeConfig(tmp_.path(), {{"render", {{"views", 3}}}});
        const gftest::Run r = gftest::runProgram(
            GF_APP_PATH, {"--headless", "--config", cfg, "--output", a_, "--quiet"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        fs::copy(a_.toStdString(), b_.toStdString(), fs::copy_options::recursive);
        w_ = std::make_unique<MainWindow>(Config(), std::vector<ObjectSource>{});
        w_->resize(1280, 800);
        w_->show();
        QVERIFY(QTest::qWaitForWindowExposed(w_.get()));
        // Window shortcuts (Delete, K, N, Ctrl+Z...) need the active window.
        w_->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(w_.get()));
    }

    void opensTheDatasetWithoutRecomputing() {
        // As dropped or given on the command line: the folder (dataset.json works alike).
        w_->openPaths({a_});
        QCOMPARE(w_->datasetPath(), QString::fromStdString(fs::path(a_.toStdString()).string()));
        QCOMPARE(w_->controller()->objectCount(), 3);
        QTRY_VERIFY_WITH_TIMEOUT(currentLoaded(), 30000);
        for (int i = 0; i < 3; ++i)
            QVERIFY(w_->controller()->object(i).frozen);
        QVERIFY(current().error.isEmpty()); // the built-in mesh matched its SHA-256
        // What is shown is what the label file holds, ids and all.
        const ReviewObject& ro = w_->review()->dataset().objects()[0];
        QCOMPARE(current().selection->candidates.size(), ro.labels.candidates.size());
        for (std::size_t i = 0; i < ro.labels.candidates.size(); ++i)
            QCOMPARE(current().selection->candidates[i].id, ro.labels.candidates[i].id);
        auto* progress = w_->findChild<QLabel*>("reviewProgress");
        QVERIFY(progress);
        const int n = int(current().selection->candidates.size());
        QCOMPARE(progress->text(), QString("0 of %1 reviewed, 0 pruned").arg(n));
        // None pruned yet: the funnel counts the candidates and names no status.
        QTRY_VERIFY2(w_->funnel()->headerText().contains(QString(": %1 candidates, ").arg(n)),
                     qPrintable(w_->funnel()->headerText()));
        QVERIFY(!w_->funnel()->headerText().contains("pruned"));
    }

    void closeObjectKeepsTheDatasetsNumbering() {
        // The review addresses a dataset's objects by their place in the window; Ctrl+W on one
        // would shift every later object onto another's labels. It is refused, saying why.
        const int cur = w_->controller()->current();
        w_->actions()->closeObject->trigger();
        QCOMPARE(w_->controller()->objectCount(), 3);
        QCOMPARE(w_->controller()->current(), cur);
        for (int i = 0; i < 3; ++i)
            QCOMPARE(w_->controller()->object(i).source.datasetId(),
                     w_->review()->dataset().objects()[std::size_t(i)].id);
        auto* status = w_->findChild<QLabel*>("statusText");
        QVERIFY(status);
        QVERIFY2(status->text().contains("stay open together"), qPrintable(status->text()));
    }

    void prunesThreeByClicksARuleByTheDialogUndoRedoAndSaves() {
        const std::string key = current().source.datasetId();
        std::set<CandidateId> clicked;
        // One in the 3D view: click on a candidate's segment.
        const GraspCandidate& c0 = current().selection->candidates[0];
        const QPoint at = w_->scene()->project(0.5 * (c0.contacts[0] + c0.contacts[1]));
        QTest::mouseClick(w_->view3d(), Qt::LeftButton, {}, at);
        QTRY_VERIFY(w_->scene()->selected() >= 0);
        const CandidateId picked = w_->scene()->selected();
        QTRY_COMPARE(w_->table()->selectedCandidate(), picked);
        QTest::keyClick(w_->table()->view(), Qt::Key_Delete);
        QTRY_VERIFY(w_->review()->pruned(key, picked));
        clicked.insert(picked);
        // Two in the table.
        for (int row = 0; clicked.size() < 3; ++row) {
            const CandidateId id = gftest::candidateInRow(*w_, row);
            if (clicked.count(id))
                continue;
            gftest::clickCandidateRow(*w_, id);
            QTest::keyClick(w_->table()->view(), Qt::Key_Delete);
            QTRY_VERIFY(w_->review()->pruned(key, id));
            clicked.insert(id);
        }
        const int n = int(current().selection->candidates.size());
        auto* progress = w_->findChild<QLabel*>("reviewProgress");
        QTRY_COMPARE(progress->text(), QString("3 of %1 reviewed, 3 pruned").arg(n));
        // The funnel's header, its histogram and the object list count every candidate and say
        // how many are pruned (they called all of them kept).
        const QString count = QString("%1 candidates, 3 pruned").arg(n);
        QTRY_VERIFY2(w_->funnel()->headerText().contains(": " + count + ", "),
                     qPrintable(w_->funnel()->headerText()));
        QVERIFY(!w_->funnel()->headerText().contains("kept"));
        QVERIFY2(!w_->funnel()->histogram()->caption().contains("kept"),
                 qPrintable(w_->funnel()->histogram()->caption()));
        auto* list = w_->findChild<QListWidget*>("objectList");
        QVERIFY(list);
        const int cur = w_->controller()->current();
        QTRY_VERIFY2(list->item(cur)->text().endsWith(" " + count),
                     qPrintable(list->item(cur)->text()));
        // The table strikes them out; the 3D view draws them grey (and hides them on request).
        for (CandidateId id : clicked) {
            const int row = w_->table()->model()->rowOfId(id);
            QVERIFY(w_->table()
                        ->model()
                        ->data(w_->table()->model()->index(row, 0), Qt::FontRole)
                        .value<QFont>()
                        .strikeOut());
        }
        QTRY_COMPARE(w_->scene()->prunedShown(), 3);
        w_->actions()->hidePruned->setChecked(true);
        QTRY_COMPARE(w_->scene()->shownCandidates(), n - 3);
        w_->actions()->hidePruned->setChecked(false);
        QTRY_COMPARE(w_->scene()->shownCandidates(), n);

        // A rule through the dialog, at the median of this object's distinct epsilons.
        std::vector<double> eps;
        for (const auto& c : current().selection->candidates)
            if (c.metrics.count("epsilon") && std::isfinite(c.metrics.at("epsilon")))
                eps.push_back(c.metrics.at("epsilon"));
        std::sort(eps.begin(), eps.end());
        eps.erase(std::unique(eps.begin(), eps.end()), eps.end());
        QVERIFY(eps.size() > 2);
        rule_ = "epsilon < " + fmt(eps[eps.size() / 2]);
        w_->actions()->pruneWhere->trigger();
        PruneWhereDialog* dlg = nullptr;
        QTRY_VERIFY((dlg = w_->findChild<PruneWhereDialog*>()) != nullptr);
        QTest::keyClicks(dlg->ruleEdit(), "epsilom");
        QTRY_VERIFY(dlg->countLabel()->text().contains("did you mean epsilon?"));
        dlg->ruleEdit()->clear();
        QTest::keyClicks(dlg->ruleEdit(), QString::fromStdString(rule_));
        int expectHere = 0;
        for (const auto& c : current().selection->candidates)
            if (c.status != "pruned" && c.metrics.count("epsilon") &&
                c.metrics.at("epsilon") < eps[eps.size() / 2])
                ++expectHere;
        QVERIFY(expectHere > 0);
        QTRY_VERIFY2(dlg->countLabel()->text().contains(
                         QString("Would prune %1 kept candidates in this object").arg(expectHere)),
                     qPrintable(dlg->countLabel()->text()));
        QTRY_COMPARE(w_->scene()->highlightedCandidates(), expectHere); // previewed in 3D
        const QImage preview = gftest::windowPicture(*w_);
        QVERIFY(preview.save(tmp_.path() + "/review-preview.png"));
        preview.save(QDir::tempPath() + "/graspforge-review-preview.png");
        QUndoStack* undo = w_->review()->undoStack();
        const int steps = undo->count();
        dlg->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok)->click();
        QTRY_COMPARE(undo->count(), steps + 1); // the rule over every object: one step
        QTRY_COMPARE(w_->scene()->highlightedCandidates(), 0);
        const long long afterRule = w_->review()->dataset().counts().pruned;
        QVERIFY(afterRule > 3);
        // The readout shows all of its text at 1280 x 800 (it clipped to "51 prune").
        QCOMPARE(w_->size(), QSize(1280, 800));
        QTRY_VERIFY2(progress->text().endsWith(" pruned"), qPrintable(progress->text()));
        QTRY_VERIFY2(progress->width() >= progress->sizeHint().width(),
                     qPrintable(QString("%1: %2 px of %3")
                                    .arg(progress->text())
                                    .arg(progress->width())
                                    .arg(progress->sizeHint().width())));
        QVERIFY(progress->visibleRegion().boundingRect().width() >= progress->sizeHint().width());

        QTest::keyClick(w_.get(), Qt::Key_Z, Qt::ControlModifier);
        QTRY_COMPARE(w_->review()->dataset().counts().pruned, 3LL);
        QTest::keyClick(w_.get(), Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
        QTRY_COMPARE(w_->review()->dataset().counts().pruned, afterRule);
        QVERIFY(w_->review()->modified());
        const QImage shot = gftest::windowPicture(*w_);
        shot.save(QDir::tempPath() + "/graspforge-review.png");

        const auto before = statuses(a_);
        QTest::keyClick(w_.get(), Qt::Key_S, Qt::ControlModifier);
        QTRY_VERIFY(!w_->review()->modified());

        // Read back: exactly the clicked candidates and the rule's matches are pruned.
        const auto after = statuses(a_);
        const auto cli = [&] {
            const gftest::Run r = gftest::runProgram(
                GF_APP_PATH, {"prune", b_, "--where", QString::fromStdString(rule_)});
            return r.code;
        }();
        QCOMPARE(cli, 0);
        auto viaCli = statuses(b_);
        const ReviewDataset& ds = w_->review()->dataset();
        for (const auto& [id, st] : after) {
            QCOMPARE(st.size(), before.at(id).size());
            const int o = ds.findObject(id);
            for (std::size_t i = 0; i < st.size(); ++i) {
                const CandidateId cid = ds.objects()[std::size_t(o)].labels.candidates[i].id;
                const bool byClick = id == key && clicked.count(cid);
                // The CLI's rule plus the three clicks give the GUI's statuses.
                QCOMPARE(st[i],
                         std::string(byClick || viaCli.at(id)[i] == "pruned" ? "pruned" : "kept"));
                QCOMPARE(before.at(id)[i], std::string("kept"));
            }
        }
        const auto problems = gftest::verifyDataset(a_.toStdString());
        QVERIFY2(problems.empty(), problems.empty() ? "" : problems[0].c_str());
        // The clicks were decisions: reviewed; the rule's matches were not.
        const json m = json::parse(gftest::slurpFile(a_.toStdString() + "/dataset.json"));
        QCOMPARE(m["review"].size(), std::size_t(1));
        QCOMPARE(m["review"][0]["tool"], json("graspforge inspector"));
        QCOMPARE(m["review"][0]["rules"], json::array({rule_}));
        QCOMPARE(m["review"][0]["counts"]["reviewed"].get<long long>(), 3LL);
    }

    void rubberBandSelectsWhatProjectsIntoIt() {
        QTRY_VERIFY_WITH_TIMEOUT(currentLoaded(), 30000);
        // A rectangle around the first candidate's contacts as drawn, a few pixels wider.
        const GraspCandidate& c0 = current().selection->candidates[0];
        QRect r;
        for (const Vec3& p : c0.contacts)
            r = r.united(QRect(w_->scene()->project(p), QSize(1, 1)));
        r.adjust(-3, -3, 3, 3);
        std::vector<long long> expect;
        for (const auto& c : current().selection->candidates) {
            bool in = !c.contacts.empty();
            for (const Vec3& p : c.contacts)
                in = in && r.contains(w_->scene()->project(p));
            if (in)
                expect.push_back((long long)c.id);
        }
        std::sort(expect.begin(), expect.end());
        QVERIFY(!expect.empty() && expect.size() < current().selection->candidates.size());
        QTest::mousePress(w_->view3d(), Qt::LeftButton, Qt::ControlModifier, r.topLeft());
        QTest::mouseMove(w_->view3d(), r.center());
        QTest::mouseRelease(w_->view3d(), Qt::LeftButton, Qt::ControlModifier, r.bottomRight());
        QTRY_COMPARE(w_->table()->selectedCandidates(), expect);
    }

    // Pruned grasps in the depth view: drawn as crosses, hidden with the same toggle as in 3D;
    // a drag selects exactly the grasps with a visible contact pixel in the rectangle.
    void depthViewDrawsPrunedAndSelectsByRectangle() {
        QTRY_VERIFY_WITH_TIMEOUT(currentLoaded(), 30000);
        const std::string key = current().source.datasetId();
        // The view with the most grasps.
        int best = -1;
        std::size_t most = 0;
        for (const auto& [index, v] : current().views)
            if (v && v->grasps.size() > most) {
                most = v->grasps.size();
                best = index;
            }
        QVERIFY(best >= 0 && most > 4);
        w_->setCamera(best);
        DepthView* dv = w_->depthView();
        QTRY_VERIFY_WITH_TIMEOUT(dv->view() && dv->view()->pose.index == best, 20000);
        // Prune half of this view's grasps' candidates (one undoable step), so both kinds show.
        std::vector<CandidateId> half;
        for (std::size_t g = 0; g < dv->view()->grasps.size(); g += 2)
            half.push_back(dv->view()->grasps[g].candidate);
        w_->table()->selectCandidates(std::vector<long long>(half.begin(), half.end()));
        w_->table()->view()->setFocus();
        QTest::keyClick(w_->table()->view(), Qt::Key_Delete);
        int expectPruned = 0;
        for (const ViewGrasp& g : dv->view()->grasps)
            expectPruned += w_->review()->pruned(key, g.candidate) ? 1 : 0;
        QVERIFY(expectPruned > 0 && expectPruned < int(most));
        dv->repaint();
        QTRY_COMPARE(dv->drawnPruned(), expectPruned);
        QCOMPARE(dv->drawnGrasps(), int(most));
        const QImage shot = gftest::windowPicture(*w_);
        shot.save(QDir::tempPath() + "/graspforge-review-depth-pruned.png");
        w_->actions()->hidePruned->setChecked(true);
        dv->repaint();
        QTRY_COMPARE(dv->drawnGrasps(), int(most) - expectPruned);
        QCOMPARE(dv->drawnPruned(), 0);
        w_->actions()->hidePruned->setChecked(false);
        dv->repaint();
        QTRY_COMPARE(dv->drawnGrasps(), int(most));

        // A rectangle around the middle third of the drawn contacts.
        std::vector<QPointF> pts;
        for (const ViewGrasp& g : dv->view()->grasps)
            for (std::size_t k = 0; k < g.pixels.size(); ++k)
                if (k < g.visibility.size() && g.visibility[k].visible())
                    pts.push_back(dv->widgetPoint(g.pixels[k]));
        QVERIFY(pts.size() > 3);
        std::sort(pts.begin(), pts.end(),
                  [](const QPointF& a, const QPointF& b) { return a.x() < b.x(); });
        const double x0 = pts[pts.size() / 3].x() - 0.5, x1 = pts[2 * pts.size() / 3].x() + 0.5;
        const QRect r(QPoint(int(std::floor(x0)), 0), QPoint(int(std::ceil(x1)), dv->height() - 1));
        std::vector<long long> expect;
        for (const ViewGrasp& g : dv->view()->grasps)
            for (std::size_t k = 0; k < g.pixels.size(); ++k)
                if (k < g.visibility.size() && g.visibility[k].visible() &&
                    QRectF(QPointF(r.left(), r.top()), QPointF(r.right(), r.bottom()))
                        .contains(dv->widgetPoint(g.pixels[k]))) {
                    expect.push_back((long long)g.candidate);
                    break;
                }
        std::sort(expect.begin(), expect.end());
        expect.erase(std::unique(expect.begin(), expect.end()), expect.end());
        QVERIFY(!expect.empty() && expect.size() < most);
        QTest::mousePress(dv, Qt::LeftButton, {}, r.topLeft());
        QTest::mouseMove(dv, r.center());
        QTest::mouseMove(dv, r.bottomRight());
        const QImage band = gftest::windowPicture(*w_);
        band.save(QDir::tempPath() + "/graspforge-review-depth-band.png");
        QTest::mouseRelease(dv, Qt::LeftButton, {}, r.bottomRight());
        QTRY_COMPARE(w_->table()->selectedCandidates(), expect);
        // The selection is the table's: Delete prunes it.
        w_->table()->view()->setFocus();
        QTest::keyClick(w_->table()->view(), Qt::Key_Delete);
        for (long long id : expect)
            QTRY_VERIFY(w_->review()->pruned(key, CandidateId(id)));
    }

    void keyboardSteppingFollowsTheTableOrder() {
        w_->table()->view()->sortByColumn(0, Qt::AscendingOrder);
        gftest::clickCandidateRow(*w_, gftest::candidateInRow(*w_, 0));
        const CandidateId second = gftest::candidateInRow(*w_, 1);
        QTest::keyClick(w_->table()->view(), Qt::Key_N);
        QTRY_COMPARE(w_->scene()->selected(), second);
        QTest::keyClick(w_->table()->view(), Qt::Key_P);
        QTRY_COMPARE(w_->scene()->selected(), gftest::candidateInRow(*w_, 0));
        QTest::keyClick(w_->table()->view(), Qt::Key_M);
        QTRY_VERIFY(w_->review()->modified());
    }

    void closingWithUnsavedChangesAsks() {
        bool asked = false;
        QTimer::singleShot(200, [&] {
            auto* box = w_->findChild<QMessageBox*>("unsavedReviewBox");
            asked = box != nullptr;
            if (box)
                box->button(QMessageBox::Cancel)->click();
        });
        QVERIFY(!w_->close()); // cancelled: still open
        QVERIFY(asked);
        QVERIFY(w_->isVisible());
        QTimer::singleShot(200, [&] {
            if (auto* box = w_->findChild<QMessageBox*>("unsavedReviewBox"))
                box->button(QMessageBox::Discard)->click();
        });
        QVERIFY(w_->close());
    }
};

QTEST_MAIN(TestReview)
#include "test_review.moc"
