// bench_gui: the inspector's interactive path, measured (issue 3 quality bar; never a test):
// 1000 samples on a 25.6k-triangle torus, a selection threshold changed through the parameter
// panel, time until the new candidates are on screen. Run under Xvfb:
//   QT_QPA_PLATFORM=xcb xvfb-run -a -s "-screen 0 1600x1200x24" build/bench/bench_gui
#include "core/mesh/Primitives.h"
#include "ui/Controller.h"
#include "ui/FunnelPanel.h"
#include "ui/GuiMain.h"
#include "ui/MainWindow.h"

#include <QDoubleSpinBox>
#include <QTemporaryDir>
#include <QtTest>

#include <algorithm>
#include <fstream>

using namespace gf;
using namespace gf::ui;

class TestLatency : public QObject {
    Q_OBJECT
public:
    static void initMain() { setDefaultSurfaceFormat(); }

private slots:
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
        auto median = [](std::vector<double> v) {
            std::sort(v.begin(), v.end());
            return v[v.size() / 2];
        };
        qInfo("median change->screen %.1f ms (selection %.1f, metrics %.1f, views %.1f)",
              median(total), median(select), median(metrics), median(views));
        QVERIFY(median(total) > 0);
    }
};

QTEST_MAIN(TestLatency)
#include "bench_gui.moc"
