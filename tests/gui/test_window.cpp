// The inspector's window as a new user meets it, with real widgets and real VTK rendering under
// Xvfb, driven by QTest events: it fits a 1280 x 800 screen and stays usable there; an idle
// view does not redraw; the mouse wheel over the parameter panel scrolls it and edits nothing;
// only the active gripper's section is shown; the candidate table's metric filter keeps its
// metric across a recompute and filters the 3D and depth views too; the rejection legend is
// readable; the colour bar's labels are not cut off and the bar never covers the gripper; F
// frames the selection; the command line's --config and paths are honoured (a missing one is
// reported by name, the others open); errors of the depth views reach the user; a mesh dropped
// on the 3D view opens; the dock layout comes back at the next start.
#include "core/mesh/Primitives.h"
#include "core/options/Options.h"
#include "ui/CandidateTable.h"
#include "ui/Controller.h"
#include "ui/DepthView.h"
#include "ui/GuiMain.h"
#include "ui/MainActions.h"
#include "ui/MainWindow.h"
#include "ui/ParameterPanel.h"
#include "ui/Scene3D.h"
#include "ui/VtkView.h"

#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QMimeData>
#include <QProcess>
#include <QScrollArea>
#include <QScrollBar>
#include <QSpinBox>
#include <QTableView>
#include <QTemporaryDir>
#include <QToolBox>
#include <QWindow>
#include <QtTest/qtestspontaneevent.h>
#include <QtTest>

#include "support/GuiTestUtil.h"

#include <vtkCamera.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <cmath>
#include <fstream>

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

/// A wheel turn over `w` as the window system delivers it (spontaneous, so that an ignored
/// event goes on to the parents as it does for real).
void wheel(QWidget* w, int steps) {
    const QPointF local(w->width() / 2.0, w->height() / 2.0);
    QWheelEvent e(local, w->mapToGlobal(local), QPoint(), QPoint(0, 120 * steps), Qt::NoButton,
                  Qt::NoModifier, Qt::NoScrollPhase, false);
    // As QTest does for mouse and key events: notify() directly (sendEvent would clear the
    // spontaneous flag).
    QSpontaneKeyEvent::setSpontaneous(&e);
    QApplication::instance()->notify(w, &e);
}

/// Relative luminance (WCAG 2) of a colour.
double luminance(QColor c) {
    auto lin = [](double v) {
        v /= 255.0;
        return v <= 0.03928 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
    };
    return 0.2126 * lin(c.red()) + 0.7152 * lin(c.green()) + 0.0722 * lin(c.blue());
}

QString describeLayout(QMainWindow* w) {
    QString s = QString("window min hint %1x%2\n")
                    .arg(w->minimumSizeHint().width())
                    .arg(w->minimumSizeHint().height());
    for (QDockWidget* d : w->findChildren<QDockWidget*>())
        s += QString("  %1: %2x%3, min hint %4x%5\n")
                 .arg(d->objectName())
                 .arg(d->width())
                 .arg(d->height())
                 .arg(d->minimumSizeHint().width())
                 .arg(d->minimumSizeHint().height());
    return s;
}

} // namespace

class TestWindow : public QObject {
    Q_OBJECT
public:
    static void initMain() { gftest::initGuiTestMain(); }

private:
    Config cfg_;
    std::unique_ptr<MainWindow> w_;
    QTemporaryDir tmp_;

    const ObjectState& current() const {
        return w_->controller()->object(w_->controller()->current());
    }
    QDockWidget* dock(const QString& name) const { return w_->findChild<QDockWidget*>(name); }
    void waitSettled() { QTRY_VERIFY_WITH_TIMEOUT(gftest::settled(*w_), 60000); }

    /// The framebuffer rectangle (device pixels) of the widget rectangle `r` of the 3D view.
    QRect toFramebuffer(const QRect& r, const QImage& img) const {
        const double dpr = img.devicePixelRatio();
        return QRect(int(r.left() * dpr), int(r.top() * dpr), int(r.width() * dpr),
                     int(r.height() * dpr));
    }

    /// Widget positions of the 8 corners of world bounds `b`.
    std::vector<QPoint> projectedCorners(const double b[6]) const {
        std::vector<QPoint> out;
        for (int i = 0; i < 8; ++i)
            out.push_back(w_->scene()->project(
                Vec3(b[(i & 1) ? 1 : 0], b[(i & 2) ? 3 : 2], b[(i & 4) ? 5 : 4])));
        return out;
    }

    CandidateId candidateNear(double minFraction) const {
        // A candidate in the middle of the epsilon range: neither end of the table.
        const auto& c = current().selection->candidates;
        return c[std::size_t(double(c.size()) * minFraction)].id;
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
        w_->resize(1280, 800);
        w_->show();
        QVERIFY(QTest::qWaitForWindowExposed(w_.get()));
        waitSettled();
    }

    void fitsA1280x800Screen() {
        const QSize hint = w_->minimumSizeHint();
        QVERIFY2(hint.width() <= 1280 && hint.height() <= 800,
                 qPrintable(describeLayout(w_.get())));
        QVERIFY(w_->minimumSize().width() <= 1280 && w_->minimumSize().height() <= 800);
        QTRY_COMPARE(w_->size(), QSize(1280, 800));
        QApplication::processEvents();
        // Usable there: a 3D view worth the name, the candidate rows, the parameter fields at
        // their full size, the depth image.
        const QString layout = describeLayout(w_.get());
        QVERIFY2(w_->view3d()->width() >= 520 && w_->view3d()->height() >= 330, qPrintable(layout));
        QTableView* table = w_->table()->view();
        QVERIFY2(table->viewport()->height() >= 6 * table->verticalHeader()->defaultSectionSize(),
                 qPrintable(layout));
        QVERIFY2(w_->parameters()->width() >= 260, qPrintable(layout));
        QVERIFY2(w_->depthView()->width() >= 240 && w_->depthView()->height() >= 140,
                 qPrintable(layout));
        for (QDockWidget* d : w_->findChildren<QDockWidget*>()) {
            QVERIFY2(!d->isFloating(), qPrintable(d->objectName()));
            QVERIFY2(w_->dockWidgetArea(d) != Qt::NoDockWidgetArea, qPrintable(d->objectName()));
            if (!d->isVisible() || d->visibleRegion().isEmpty())
                continue; // a tab behind another one
            const QRect r(d->mapTo(w_.get(), QPoint(0, 0)), d->size());
            QVERIFY2(w_->rect().contains(r), qPrintable(QString("%1 at %2,%3 %4x%5\n%6")
                                                            .arg(d->objectName())
                                                            .arg(r.x())
                                                            .arg(r.y())
                                                            .arg(r.width())
                                                            .arg(r.height())
                                                            .arg(layout)));
            // Nothing squeezed below the size it needs.
            QVERIFY2(d->widget()->width() >= d->widget()->minimumSizeHint().width(),
                     qPrintable(d->objectName() + "\n" + layout));
        }
        // The parameter fields of the shown page fit in the panel's width.
        auto* spin = w_->findChild<QDoubleSpinBox*>("opt:gripper.parallel_jaw.max_width");
        QVERIFY(spin && spin->isVisible());
        QVERIFY(spin->width() >= spin->minimumSizeHint().width());
        QVERIFY(spin->mapTo(w_->parameters(), QPoint(spin->width(), 0)).x() <=
                w_->parameters()->width());
        QVERIFY(gftest::windowPicture(*w_).save(tmp_.filePath("window-1280x800.png")));
    }

    void idleMeansNoRenders() {
        waitSettled();
        QTest::qWait(500); // the frames of the last results
        const int before = w_->view3d()->frames();
        QTest::qWait(2000);
        QCOMPARE(w_->view3d()->frames(), before);
        // The counter counts: a drag in the view renders, and then it is quiet again.
        VtkView* v = w_->view3d();
        const QPoint c = v->rect().center();
        QTest::mousePress(v, Qt::LeftButton, {}, c);
        for (int i = 1; i <= 5; ++i) {
            QTest::mouseMove(v, c + QPoint(12 * i, 4 * i));
            QTest::qWait(30);
        }
        QTest::mouseRelease(v, Qt::LeftButton, {}, c + QPoint(60, 20));
        QTRY_VERIFY(v->frames() > before);
        QTest::qWait(300);
        const int after = v->frames();
        QTest::qWait(2000);
        QCOMPARE(v->frames(), after);
    }

    void wheelScrollsThePanelNotTheFields() {
        // The physics page holds enough fields to scroll at this size.
        auto* toolbox = w_->parameters()->findChild<QToolBox*>();
        QVERIFY(toolbox);
        for (int i = 0; i < toolbox->count(); ++i)
            if (toolbox->itemText(i) == "Physics")
                toolbox->setCurrentIndex(i);
        auto* spin = w_->findChild<QDoubleSpinBox*>("opt:physics.grip_force");
        QVERIFY(spin);
        QTRY_VERIFY(spin->isVisible());
        QScrollArea* area = nullptr;
        for (QWidget* p = spin->parentWidget(); p && !area; p = p->parentWidget())
            area = qobject_cast<QScrollArea*>(p);
        QVERIFY(area);
        QScrollBar* bar = area->verticalScrollBar();
        QVERIFY2(bar->maximum() > 0, "the page does not scroll at this size");
        bar->setValue(0);
        spin->clearFocus();
        w_->view3d()->setFocus();
        const double value = spin->value();
        const long long generation = w_->controller()->generation();
        QLineEdit* edit = spin->findChild<QLineEdit*>();
        QVERIFY(edit);
        wheel(edit, -1); // over the field, which has no focus
        QApplication::processEvents();
        QCOMPARE(spin->value(), value);
        QCOMPARE(w_->controller()->generation(), generation);
        QCOMPARE(w_->controller()->config().physics.grip_force, value);
        QVERIFY2(bar->value() > 0, "the panel did not scroll");
        QVERIFY(!spin->hasFocus()); // the wheel does not take the focus either
        // A combo box too.
        auto* combo = w_->findChild<QComboBox*>("opt:physics.collision");
        QVERIFY(combo);
        const int index = combo->currentIndex();
        wheel(combo, 1);
        QCOMPARE(combo->currentIndex(), index);
        QCOMPARE(w_->controller()->generation(), generation);
        // In the focused field the wheel edits (and recomputes).
        bar->setValue(0);
        w_->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(w_.get()));
        spin->setFocus();
        QTRY_VERIFY(spin->hasFocus());
        wheel(edit, 1);
        QTRY_VERIFY(spin->value() > value);
        QTRY_VERIFY(w_->controller()->generation() > generation);
        spin->setValue(value);
        w_->view3d()->setFocus();
        for (int i = 0; i < toolbox->count(); ++i)
            if (toolbox->itemText(i) == "Gripper")
                toolbox->setCurrentIndex(i);
        waitSettled();
    }

    void onlyTheActiveGrippersSection() {
        auto* type = w_->findChild<QComboBox*>("opt:gripper.type");
        QVERIFY(type);
        const std::vector<std::pair<QString, QString>> probe = {
            {"parallel_jaw", "opt:gripper.parallel_jaw.max_width"},
            {"vacuum", "opt:gripper.vacuum.cup_radius"},
            {"three_finger", "opt:gripper.three_finger.finger_length"}};
        auto shown = [&](const QString& name) {
            QWidget* w = w_->findChild<QWidget*>(name);
            return w && !w->isHidden();
        };
        auto heading = [&](const QString& text) {
            for (QLabel* l : w_->parameters()->findChildren<QLabel*>())
                if (l->text().contains(text))
                    return !l->isHidden();
            return false;
        };
        for (const QString& g :
             {QString("vacuum"), QString("three_finger"), QString("parallel_jaw")}) {
            type->setCurrentIndex(type->findText(g));
            QCOMPARE(w_->parameters()->shownGripperSection(), g);
            for (const auto& [gripper, field] : probe)
                QVERIFY2(shown(field) == (gripper == g), qPrintable(g + ": " + field));
            QCOMPARE(heading("Vacuum gripper"), g == "vacuum");
            QCOMPARE(heading("Parallel-jaw gripper"), g == "parallel_jaw");
            QCOMPARE(heading("Three-finger gripper"), g == "three_finger");
        }
        // A config loaded from a file shows its gripper's section.
        Config vac = w_->controller()->config();
        vac.gripper.type = "vacuum";
        w_->parameters()->setConfig(vac);
        QVERIFY(shown("opt:gripper.vacuum.cup_radius"));
        QVERIFY(!shown("opt:gripper.parallel_jaw.max_width"));
        w_->parameters()->setConfig(w_->controller()->config());
        QVERIFY(shown("opt:gripper.parallel_jaw.max_width"));
        waitSettled();
    }

    void filterKeepsItsMetricAndFiltersEveryView() {
        waitSettled();
        const auto sel = current().selection;
        QVERIFY(sel && sel->candidates.size() > 20);
        std::vector<double> eps;
        for (const auto& c : sel->candidates)
            eps.push_back(c.metrics.at("epsilon"));
        std::sort(eps.begin(), eps.end());
        const double lo = eps[eps.size() / 2], hi = eps.back();
        auto* enabled = w_->table()->findChild<QCheckBox*>("filterEnabled");
        auto* column = w_->table()->findChild<QComboBox*>("filterColumn");
        auto* from = w_->table()->findChild<QDoubleSpinBox*>("filterMin");
        auto* to = w_->table()->findChild<QDoubleSpinBox*>("filterMax");
        QVERIFY(enabled && column && from && to);
        column->setCurrentIndex(column->findText("epsilon"));
        from->setValue(lo);
        to->setValue(hi + 1);
        QTest::mouseClick(enabled, Qt::LeftButton, {}, QPoint(4, enabled->height() / 2));
        QVERIFY(enabled->isChecked());
        const int total = int(sel->candidates.size());
        const int expect = int(std::count_if(eps.begin(), eps.end(), [&](double e) {
            return e >= from->value() && e <= to->value();
        }));
        QVERIFY(expect > 0 && expect < total);
        QCOMPARE(w_->table()->shownRows(), expect);
        QCOMPARE(w_->scene()->shownCandidates(), expect);
        // The depth view draws exactly the visible grasps of shown candidates.
        auto checkDepth = [&] {
            const auto ids = w_->table()->shownIds();
            QVERIFY(ids.has_value());
            QTRY_VERIFY(w_->depthView()->view() != nullptr);
            w_->depthView()->repaint();
            int inFilter = 0;
            for (const ViewGrasp& g : w_->depthView()->view()->grasps)
                inFilter += std::count(ids->begin(), ids->end(), g.candidate) > 0 ? 1 : 0;
            QCOMPARE(w_->depthView()->drawnGrasps(), inFilter);
            QVERIFY(inFilter < int(w_->depthView()->view()->grasps.size()));
        };
        checkDepth();

        // A recompute: the filtered candidates arrive first, without metrics, then the
        // evaluated ones. The filter never changes its metric, waits meanwhile (all rows, not
        // "0 of N"), and applies again once epsilon is back.
        struct Seen {
            bool hasEpsilon;
            QString column;
            bool pending;
            int shown, rows, scene;
        };
        std::vector<Seen> seen;
        auto conn = connect(w_->controller(), &Controller::objectUpdated, this, [&](int i) {
            if (i != w_->controller()->current() || !current().selection)
                return;
            const auto& c = current().selection->candidates;
            seen.push_back({!c.empty() && c.front().metrics.count("epsilon") > 0,
                            w_->table()->filterColumn(), w_->table()->filterPending(),
                            w_->table()->shownRows(), w_->table()->model()->rowCount(),
                            w_->scene()->shownCandidates()});
        });
        auto* angle = w_->findChild<QDoubleSpinBox*>("opt:gripper.parallel_jaw.max_normal_angle");
        angle->setValue(14.0);
        QTRY_VERIFY_WITH_TIMEOUT(current().selection != sel && gftest::settled(*w_), 60000);
        disconnect(conn);
        QVERIFY(std::any_of(seen.begin(), seen.end(), [](const Seen& s) { return !s.hasEpsilon; }));
        for (const Seen& s : seen) {
            QCOMPARE(s.column, QString("epsilon"));
            QCOMPARE(s.scene, s.shown);
            if (!s.hasEpsilon) {
                QVERIFY(s.pending);
                QCOMPARE(s.shown, s.rows);
            } else {
                QVERIFY(!s.pending);
            }
        }
        QCOMPARE(column->currentText(), QString("epsilon"));
        QCOMPARE(w_->table()->filterColumn(), QString("epsilon"));
        QVERIFY(!w_->table()->filterPending());
        const int now = w_->table()->shownRows();
        QVERIFY(now > 0 && now < w_->table()->model()->rowCount());
        QCOMPARE(w_->scene()->shownCandidates(), now);
        checkDepth();
        // Off: everything again.
        QTest::mouseClick(enabled, Qt::LeftButton, {}, QPoint(4, enabled->height() / 2));
        QCOMPARE(w_->scene()->shownCandidates(), w_->table()->model()->rowCount());
        QVERIFY(!w_->table()->shownIds());
        angle->setValue(15.0);
        waitSettled();
    }

    void legendIsReadableAndTheColourBarFits() {
        waitSettled();
        QAction* rejected = w_->actions()->rejected;
        rejected->setChecked(true);
        w_->scene()->render();
        QTRY_VERIFY(w_->scene()->legendVisible());
        QApplication::processEvents();
        const QImage img = w_->view3d()->grabFramebuffer();
        // One line per filter of the funnel.
        const auto entries = w_->scene()->legendEntries();
        QCOMPARE(int(entries.size()), int(current().selection->funnel.size()));
        QVERIFY(w_->scene()->overlayFontSize() >= 12);
        const QRect box = toFramebuffer(w_->scene()->legendRect(), img);
        QVERIFY2(img.rect().contains(box), qPrintable(QString("%1 %2 %3 %4")
                                                          .arg(box.x())
                                                          .arg(box.y())
                                                          .arg(box.width())
                                                          .arg(box.height())));
        // Per line: light text on the dark box, tall enough to read.
        const int lineH = (box.height() - 16) / int(entries.size());
        for (int k = 0; k < int(entries.size()); ++k) {
            const int y0 = box.top() + 8 + k * lineH, y1 = y0 + lineH;
            int top = y1, bottom = y0, textPixels = 0;
            double bg = 0;
            int bgN = 0;
            for (int y = y0; y < y1; ++y)
                for (int x = box.left() + box.width() / 6; x < box.right() - 4; ++x) {
                    const QColor c = img.pixelColor(x, y);
                    const double l = luminance(c);
                    if (l > 0.6) {
                        ++textPixels;
                        top = std::min(top, y);
                        bottom = std::max(bottom, y);
                    } else if (l < 0.2) {
                        bg += l;
                        ++bgN;
                    }
                }
            QVERIFY2(textPixels > 40,
                     qPrintable(QString("line %1: %2 text pixels").arg(k).arg(textPixels)));
            QVERIFY2(bottom - top + 1 >= 9,
                     qPrintable(QString("line %1: text %2 px tall").arg(k).arg(bottom - top + 1)));
            QVERIFY(bgN > 0);
            const double contrast = (0.6 + 0.05) / (bg / bgN + 0.05); // text at least 0.6
            QVERIFY2(contrast >= 7.0,
                     qPrintable(QString("line %1: contrast %2").arg(k).arg(contrast)));
        }
        rejected->setChecked(false);
        QVERIFY(!w_->scene()->legendVisible());

        // The colour bar has its strip at the right edge, beside (not over) the scene, and its
        // labels and title lie inside it.
        QVERIFY(w_->scene()->colorBarVisible());
        const QRect strip = w_->scene()->colorBarRect(), scene = w_->scene()->sceneRect();
        QVERIFY(!strip.isEmpty());
        QVERIFY(!strip.intersects(scene));
        QCOMPARE(strip.right(), w_->view3d()->width() - 1);
        const QImage now = w_->view3d()->grabFramebuffer();
        const QRect fs = toFramebuffer(strip, now);
        int left = fs.right(), right = fs.left(), top = fs.bottom(), bottom = fs.top(), text = 0;
        for (int y = fs.top(); y <= fs.bottom(); ++y)
            for (int x = fs.left(); x <= fs.right(); ++x)
                if (luminance(now.pixelColor(x, y)) > 0.75) {
                    const QColor c = now.pixelColor(x, y);
                    if (std::abs(c.red() - c.green()) > 30 || std::abs(c.green() - c.blue()) > 30)
                        continue; // the bar's own colours
                    ++text;
                    left = std::min(left, x);
                    right = std::max(right, x);
                    top = std::min(top, y);
                    bottom = std::max(bottom, y);
                }
        QVERIFY2(text > 200, qPrintable(QString::number(text)));
        QVERIFY2(left >= fs.left() + 3 && right <= fs.right() - 3 && top >= fs.top() + 3 &&
                     bottom <= fs.bottom() - 3,
                 qPrintable(QString("text %1..%2 x %3..%4 in strip %5..%6 x %7..%8")
                                .arg(left)
                                .arg(right)
                                .arg(top)
                                .arg(bottom)
                                .arg(fs.left())
                                .arg(fs.right())
                                .arg(fs.top())
                                .arg(fs.bottom())));
    }

    void frameSelectedFramesTheSelection() {
        waitSettled();
        const CandidateId id = candidateNear(0.3);
        gftest::clickCandidateRow(*w_, id);
        QVERIFY(w_->scene()->gripperParts() > 0);
        // Move away: far and off to the side.
        vtkCamera* cam = w_->view3d()->renderer()->GetActiveCamera();
        cam->Dolly(0.15);
        cam->Azimuth(25);
        double fp[3];
        cam->GetFocalPoint(fp);
        cam->SetFocalPoint(fp[0] + 0.3, fp[1], fp[2]);
        w_->view3d()->renderer()->ResetCameraClippingRange();
        double before[3];
        cam->GetDirectionOfProjection(before);
        w_->activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(w_.get()));
        w_->view3d()->setFocus();
        QTest::keyClick(w_->view3d(), Qt::Key_F);
        double after[3];
        cam->GetDirectionOfProjection(after);
        QVERIFY(Vec3(before[0], before[1], before[2]).dot(Vec3(after[0], after[1], after[2])) >
                0.999); // the view keeps its direction
        double b[6];
        QVERIFY(w_->scene()->gripperBounds(b));
        const QRect scene = w_->scene()->sceneRect();
        QRect box;
        for (const QPoint& p : projectedCorners(b)) {
            QVERIFY2(scene.contains(p), qPrintable(QString("%1 %2").arg(p.x()).arg(p.y())));
            box = box.isNull() ? QRect(p, QSize(1, 1)) : box.united(QRect(p, QSize(1, 1)));
        }
        // Framed: the gripper fills a good part of the scene (the colour bar covers none of it:
        // it is outside the scene rectangle).
        QVERIFY2(std::max(box.width(), box.height()) >=
                     0.35 * std::min(scene.width(), scene.height()),
                 qPrintable(QString("%1 x %2").arg(box.width()).arg(box.height())));
        QVERIFY(!box.intersects(w_->scene()->colorBarRect()));
        w_->scene()->resetCamera();
    }

    void depthViewErrorsReachTheUser() {
        waitSettled();
        QSignalSpy errors(w_->controller(), &Controller::errorRaised);
        Config bad = w_->controller()->config();
        bad.render.noise = "no-such-model"; // fails in the depth views only
        const auto sel = current().selection;
        w_->controller()->setConfig(bad);
        QTRY_VERIFY_WITH_TIMEOUT(errors.count() > 0, 30000);
        QVERIFY2(errors.first().at(1).toString().contains("render.noise"),
                 qPrintable(errors.first().at(1).toString()));
        QTRY_VERIFY(!w_->controller()->busy());
        // The box is up, the candidates stay.
        QMessageBox* box = nullptr;
        QTRY_VERIFY((box = w_->findChild<QMessageBox*>("errorBox")) && box->isVisible());
        QVERIFY(box->text().contains("depth views"));
        box->close();
        QVERIFY(current().selection);
        w_->controller()->setConfig(cfg_);
        waitSettled();
    }

    void startupHonoursConfigAndReportsMissingPaths() {
        const QString good1 = tmp_.filePath("box.obj"), good2 = tmp_.filePath("torus.obj");
        writeObj(good1, primitives::box(0.06, 0.04, 0.03));
        writeObj(good2, primitives::torus(0.04, 0.015, 32, 16));
        const QString missing = tmp_.filePath("no-such-mesh.obj");
        const QString config = tmp_.filePath("vacuum.json");
        {
            std::ofstream(config.toStdString())
                << "{\"gripper\": {\"type\": \"vacuum\"}, \"sampling\": {\"count\": 200}}\n";
        }
        GuiArguments args;
        args.config = config.toStdString();
        args.paths = {good1.toStdString(), missing.toStdString(), good2.toStdString()};
        const GuiStartup start = prepareStartup(args);
        QCOMPARE(start.cfg.gripper.type, std::string("vacuum"));
        QCOMPARE(start.cfg.sampling.count, 200);
        QCOMPARE(int(start.objects.size()), 2);
        QCOMPARE(start.errors.size(), 1);
        QVERIFY2(start.errors.first().contains(missing), qPrintable(start.errors.first()));
        QVERIFY(!start.errors.first().contains("--input"));
        // A bad config is said, with its file; the paths still open.
        GuiArguments badArgs;
        badArgs.config = tmp_.filePath("no-such-config.json").toStdString();
        badArgs.paths = {good1.toStdString()};
        const GuiStartup bad = prepareStartup(badArgs);
        QCOMPARE(bad.errors.size(), 1);
        QVERIFY(bad.errors.first().contains("no-such-config.json"));
        QCOMPARE(int(bad.objects.size()), 1);

        // The window opens as vacuum.
        MainWindow w(start.cfg, start.objects);
        w.resize(1280, 800);
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        QCOMPARE(w.findChild<QComboBox*>("opt:gripper.type")->currentText(), QString("vacuum"));
        QCOMPARE(w.parameters()->shownGripperSection(), QString("vacuum"));
        QTRY_VERIFY_WITH_TIMEOUT(w.controller()->object(0).selection && !w.controller()->busy(),
                                 60000);
        QCOMPARE(w.controller()->object(0).selection->gripper, std::string("vacuum"));
        w.reportStartupErrors(start.errors);
        auto* box = w.findChild<QMessageBox*>("errorBox");
        QTRY_VERIFY(box && box->isVisible());
        QVERIFY(box->text().contains("no-such-mesh.obj"));
        box->close();
        w.close();

        // The same from the command line, in the real program: the missing path is named on
        // stderr, without a word about --input, and the inspector runs (it opened the others).
        QProcess p;
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("QT_QPA_PLATFORM", "xcb");
        env.insert("XDG_CONFIG_HOME", tmp_.filePath("config-home"));
        p.setProcessEnvironment(env);
        p.start(GF_APP_PATH, {"--config", config, good1, missing, good2});
        QVERIFY(p.waitForStarted(10000));
        QByteArray err;
        QTRY_VERIFY_WITH_TIMEOUT((err += p.readAllStandardError()).contains("no-such-mesh.obj"),
                                 30000);
        QVERIFY2(!err.contains("--input"), err.constData());
        QVERIFY2(p.state() == QProcess::Running, err.constData());
        p.kill();
        p.waitForFinished(10000);
    }

    void droppingAMeshOnThe3DViewOpensIt() {
        // The 3D view is a native window of its own: drops on it must reach the inspector.
        const QString file = tmp_.filePath("dropped.obj");
        writeObj(file, primitives::box(0.05, 0.05, 0.02));
        const int before = w_->controller()->objectCount();
        QWindow* target = w_->view3d()->nativeWindow();
        QVERIFY(target);
        QMimeData mime;
        mime.setUrls({QUrl::fromLocalFile(file)});
        const QPointF at(target->width() / 2.0, target->height() / 2.0);
        QDragEnterEvent enter(at.toPoint(), Qt::CopyAction, &mime, Qt::LeftButton, {});
        QApplication::sendEvent(target, &enter);
        QVERIFY(enter.isAccepted());
        QDropEvent drop(at, Qt::CopyAction, &mime, Qt::LeftButton, {});
        QApplication::sendEvent(target, &drop);
        QCOMPARE(w_->controller()->objectCount(), before + 1);
        QCOMPARE(w_->controller()->object(before).source.name, std::string("dropped"));
        waitSettled();
        w_->controller()->removeObject(before);
        waitSettled();
    }

    void dockLayoutIsRestoredNextRun() {
        // Rearranged as a user would: the log beside the candidates, the objects list closed.
        QDockWidget* logDock = dock("logDock");
        QDockWidget* objects = dock("objectsDock");
        QVERIFY(logDock && objects);
        w_->addDockWidget(Qt::RightDockWidgetArea, logDock);
        objects->close();
        QApplication::processEvents();
        QCOMPARE(w_->dockWidgetArea(logDock), Qt::RightDockWidgetArea);
        QVERIFY(!objects->isVisible());
        w_->close();
        w_.reset();

        w_ = std::make_unique<MainWindow>(cfg_, demoObjects());
        w_->show();
        QVERIFY(QTest::qWaitForWindowExposed(w_.get()));
        QCOMPARE(w_->size(), QSize(1280, 800));
        QCOMPARE(w_->dockWidgetArea(dock("logDock")), Qt::RightDockWidgetArea);
        QVERIFY(!dock("objectsDock")->isVisible());
        // Reset window layout: the docks as built.
        w_->actions()->resetLayout->trigger();
        QApplication::processEvents();
        QCOMPARE(w_->dockWidgetArea(dock("logDock")), Qt::BottomDockWidgetArea);
        QVERIFY(dock("objectsDock")->isVisible());
        waitSettled();
    }

    void cleanupTestCase() { w_.reset(); }
};

QTEST_MAIN(TestWindow)
#include "test_window.moc"
