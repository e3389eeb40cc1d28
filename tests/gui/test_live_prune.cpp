// "Prune where..." in live tuning (meshes, not a dataset): the dialog counts and previews what
// its rule matches among the current object's live candidates, applying it prunes exactly those
// (one undo step), and the review's live states are what an export carries.
#include "core/pipeline/ObjectSession.h"
#include "ui/Controller.h"
#include "ui/GuiMain.h"
#include "ui/MainActions.h"
#include "ui/MainWindow.h"
#include "ui/PruneWhereDialog.h"
#include "ui/ReviewSession.h"
#include "ui/Scene3D.h"

#include <QAction>
#include <QDialogButtonBox>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QUndoStack>
#include <QtTest>

#include "support/GuiTestUtil.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

using namespace gf;
using namespace gf::ui;

class TestLivePrune : public QObject {
    Q_OBJECT
public:
    static void initMain() { gftest::initGuiTestMain(); }

private slots:
    void pruneWhereWorksOnLiveCandidates() {
        Config cfg;
        cfg.sampling.count = 300;
        cfg.render.views = 2;
        MainWindow w(cfg, demoObjects());
        w.resize(1280, 800);
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        w.activateWindow();
        Controller* c = w.controller();
        QTRY_VERIFY_WITH_TIMEOUT(
            c->current() >= 0 && c->object(c->current()).selection && !c->busy(), 60000);
        const ObjectState& o = c->object(c->current());
        const std::string key = o.source.datasetId();
        const auto& cands = o.selection->candidates;
        std::vector<double> eps;
        for (const auto& k : cands)
            if (k.metrics.count("epsilon") && std::isfinite(k.metrics.at("epsilon")))
                eps.push_back(k.metrics.at("epsilon"));
        std::sort(eps.begin(), eps.end());
        eps.erase(std::unique(eps.begin(), eps.end()), eps.end());
        QVERIFY(eps.size() > 2);
        const double t = eps[eps.size() / 2];
        char buf[32];
        const auto r = std::to_chars(buf, buf + sizeof buf, t);
        const std::string rule = "epsilon < " + std::string(buf, r.ptr);
        std::set<long long> expect;
        for (const auto& k : cands)
            if (k.metrics.count("epsilon") && k.metrics.at("epsilon") < t)
                expect.insert((long long)k.id);
        QVERIFY(!expect.empty() && expect.size() < cands.size());

        w.actions()->pruneWhere->trigger();
        PruneWhereDialog* dlg = nullptr;
        QTRY_VERIFY((dlg = w.findChild<PruneWhereDialog*>()) != nullptr);
        QTest::keyClicks(dlg->ruleEdit(), QString::fromStdString(rule));
        QTRY_VERIFY2(dlg->countLabel()->text().contains(QString::number(expect.size())),
                     qPrintable(dlg->countLabel()->text()));
        QTRY_COMPARE(w.scene()->highlightedCandidates(), int(expect.size()));
        QUndoStack* undo = w.review()->undoStack();
        const int steps = undo->count();
        dlg->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok)->click();
        QTRY_COMPARE(undo->count(), steps + 1);
        for (const auto& k : cands)
            QCOMPARE(w.review()->pruned(key, k.id), expect.count((long long)k.id) > 0);
        // What an export carries: the live states of exactly those candidates.
        const auto& live = w.review()->liveStates();
        QVERIFY(live.count(key));
        std::set<long long> pruned;
        for (const auto& [id, s] : live.at(key))
            if (s & kReviewPruned)
                pruned.insert(id);
        QVERIFY(pruned == expect);
        undo->undo();
        for (const auto& k : cands)
            QVERIFY(!w.review()->pruned(key, k.id));
    }
};

QTEST_MAIN(TestLivePrune)
#include "test_live_prune.moc"
