// The gripper switch of the parameter panel changes the whole inspector view (issue 5): with
// gripper.type = vacuum every kept cup is drawn and the candidate selected in the table is drawn
// as a cup (lip of cup_radius, ring_samples ring hits, the fitted plane, the shaft) from the
// core's own cup analysis; with three_finger the selected triple is drawn as three fingers on
// its contacts plus a palm; the funnel lists each gripper's filters and the colour metric
// follows the gripper. A gripper registered at run time with two contacts is drawn from its
// physics hand (two fingertips, no jaws) with no width column. Window and 3D-view captures go to
// $GF_SCREENSHOT_DIR when set.
#include "core/grippers/ParallelJawGripper.h"
#include "core/grippers/ThreeFingerGripper.h"
#include "core/grippers/VacuumGripper.h"
#include "core/pipeline/ObjectSession.h"
#include "ui/CandidateTable.h"
#include "ui/Controller.h"
#include "ui/FunnelPanel.h"
#include "ui/GuiMain.h"
#include "ui/MainWindow.h"
#include "ui/ParameterPanel.h"
#include "ui/Scene3D.h"
#include "ui/VtkView.h"

#include <QAction>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QSpinBox>
#include <QStatusBar>
#include <QTableView>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QToolBar>
#include <QtTest>

#include "support/GuiTestUtil.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkMatrix4x4.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <cmath>

using namespace gf;
using namespace gf::ui;

namespace {

vtkPolyData* inputOf(vtkActor* a) {
    return vtkPolyDataMapper::SafeDownCast(a->GetMapper())->GetInput();
}

Vec3 pointOf(vtkPolyData* pd, vtkIdType i) {
    double x[3];
    pd->GetPoint(i, x);
    return Vec3(x[0], x[1], x[2]);
}

/// Pixels differing by more than `tol` in any channel inside `r`.
int changedPixels(const QImage& a, const QImage& b, const QRect& r, int tol = 24) {
    int n = 0;
    const QRect box = r.intersected(a.rect()).intersected(b.rect());
    for (int y = box.top(); y <= box.bottom(); ++y)
        for (int x = box.left(); x <= box.right(); ++x) {
            const QColor p = a.pixelColor(x, y), q = b.pixelColor(x, y);
            if (std::abs(p.red() - q.red()) > tol || std::abs(p.green() - q.green()) > tol ||
                std::abs(p.blue() - q.blue()) > tol)
                ++n;
        }
    return n;
}

/// A two-contact gripper the inspector has no view for: the parallel jaw's search under another
/// name, with no table columns, no body and a hand of two fingertip cubes closing along the axis.
class Tweezers : public ParallelJawGripper {
public:
    std::string name() const override { return "tweezers"; }
    GripperBody body(const GraspCandidate&, const Config&) const override { return {}; }
    PhysicsHand physicsHand(const GraspCandidate& c, const Config& cfg) const override {
        std::vector<Vec3> closing;
        for (const Vec3& n : c.normals)
            closing.push_back(-n.normalized());
        return fingertipHand(c, closing, cfg.physics.finger_size, friction(cfg));
    }
    std::string description() const override { return "Tweezers: two fingertips"; }
    std::vector<CandidateColumn> columns() const override { return {}; }
    std::string summary(const GraspCandidate& c, const Config&, const RayScene*) const override {
        return "tweezers across " + std::to_string(c.contacts.size()) + " contacts";
    }
};

} // namespace

class TestGripperViews : public QObject {
    Q_OBJECT
public:
    static void initMain() { gftest::initGuiTestMain(); }

private:
    std::unique_ptr<MainWindow> w_;
    QTemporaryDir tmp_;
    QString dir_;

    const SelectionResult& selection() const {
        return *w_->controller()->object(w_->controller()->current()).selection;
    }
    const PreparedObject& prepared() const {
        return *w_->controller()->object(w_->controller()->current()).prepared;
    }

    void capture(const QString& name) {
        QApplication::processEvents();
        const QImage win = gftest::windowPicture(*w_);
        QVERIFY(!win.isNull());
        QVERIFY(win.save(dir_ + "/" + name + "-window.png"));
        const QImage view = w_->view3d()->grabFramebuffer();
        QVERIFY(!view.isNull());
        QVERIFY(view.save(dir_ + "/" + name + "-3d.png"));
    }

    /// A capture with the camera centred on `focus` and zoomed by `zoom`; the view is reset
    /// afterwards.
    void captureAt(const QString& name, const Vec3& focus, double zoom,
                   const Vec3& viewFrom = Vec3::Zero()) {
        // A large 3D view for the picture: the docks hidden while it is taken.
        const auto docks = w_->findChildren<QDockWidget*>();
        std::vector<QDockWidget*> shown;
        for (QDockWidget* d : docks)
            if (d->isVisible()) {
                shown.push_back(d);
                d->hide();
            }
        QTRY_VERIFY(w_->view3d()->width() > 1200);
        vtkCamera* cam = w_->view3d()->renderer()->GetActiveCamera();
        double f[3], p[3];
        cam->GetFocalPoint(f);
        cam->GetPosition(p);
        cam->SetFocalPoint(focus.data());
        cam->SetPosition(p[0] + focus.x() - f[0], p[1] + focus.y() - f[1], p[2] + focus.z() - f[2]);
        if (viewFrom.norm() > 0) { // look at the focus from this direction, same distance
            const double dist = cam->GetDistance();
            const Vec3 eye = focus + viewFrom.normalized() * dist;
            cam->SetPosition(eye.data());
            cam->SetViewUp(0, 0, 1);
            cam->OrthogonalizeViewUp();
        }
        cam->Zoom(zoom);
        w_->view3d()->renderer()->ResetCameraClippingRange();
        w_->scene()->render();
        capture(name);
        for (QDockWidget* d : shown)
            d->show();
        QTRY_VERIFY(w_->view3d()->width() < 1200);
        w_->scene()->resetCamera();
    }

    QAction* action(const QString& text) {
        for (QAction* a : w_->findChild<QToolBar*>("viewToolbar")->actions())
            if (a->text() == text)
                return a;
        return nullptr;
    }

    /// Switch gripper.type in the parameter panel and wait for the current object's result.
    void switchGripper(const QString& type) {
        auto* combo = w_->findChild<QComboBox*>("opt:gripper.type");
        QVERIFY(combo);
        const int idx = combo->findText(type);
        QVERIFY2(idx >= 0, qPrintable(type));
        combo->setCurrentIndex(idx);
        waitForSelection([&] { return selection().gripper == type.toStdString(); });
    }

    /// Wait until the current object has a selection satisfying `pred`, the controller is idle
    /// and the scene shows it.
    template <class Pred> void waitForSelection(Pred pred) {
        QTRY_VERIFY_WITH_TIMEOUT(gftest::selectionShown(*w_, pred), 60000);
    }

    void clickRow(CandidateId id) { gftest::clickCandidateRow(*w_, id); }

    Vec3 cameraPosition() const {
        double p[3];
        w_->view3d()->renderer()->GetActiveCamera()->GetPosition(p);
        return Vec3(p[0], p[1], p[2]);
    }

    /// Framebuffer pixel of a world point.
    QPoint pixel(const Vec3& x, const QImage& img) const {
        const QPoint p = w_->scene()->project(x);
        const double dpr = img.devicePixelRatio();
        return QPoint(int(std::lround(p.x() * dpr)), int(std::lround(p.y() * dpr)));
    }

    void checkVisible(const std::string& role) {
        vtkActor* a = w_->scene()->gripperActor(role);
        QVERIFY2(a, role.c_str());
        QVERIFY2(a->GetVisibility(), role.c_str());
        QVERIFY2(w_->view3d()->renderer()->HasViewProp(a), role.c_str());
        QVERIFY2(inputOf(a)->GetNumberOfPoints() > 0, role.c_str());
    }

    /// The drawn cup against the selected candidate and the panel's parameters.
    void checkCup(const GraspCandidate& c) {
        const Config& cfg = w_->controller()->config();
        const CupPose* cup = w_->scene()->selectedCup();
        QVERIFY(cup);
        for (const char* role : {"cup_body", "cup_lip", "ring_rays", "ring_hits", "seal_plane"})
            checkVisible(role);
        QCOMPARE(w_->scene()->gripperParts(), 5);
        // A kept candidate's cup passes every filter: the drawing is the filters' verdict.
        QCOMPARE(cup->analysis.failedFilter, -1);
        QCOMPARE(cup->analysis.ringMisses, 0);
        QVERIFY((cup->contact - c.contacts[0]).norm() < 1e-12);
        // One drawn ring hit per ring ray, each at the analysed hit.
        vtkPolyData* hits = inputOf(w_->scene()->gripperActor("ring_hits"));
        QCOMPARE(int(hits->GetNumberOfPoints()), cfg.gripper.vacuum.ring_samples);
        QCOMPARE(int(cup->analysis.ringHits.size()), cfg.gripper.vacuum.ring_samples);
        for (vtkIdType i = 0; i < hits->GetNumberOfPoints(); ++i)
            QVERIFY((pointOf(hits, i) - cup->analysis.ringHits[std::size_t(i)]).norm() < 1e-12);
        QCOMPARE(int(inputOf(w_->scene()->gripperActor("ring_rays"))->GetNumberOfCells()),
                 cfg.gripper.vacuum.ring_samples);
        // The lip: a circle of cup_radius around the seated lip centre, perpendicular to the
        // cup axis (the contact normal).
        QCOMPARE(cup->lipRadius, cfg.gripper.vacuum.cup_radius);
        vtkPolyData* lip = inputOf(w_->scene()->gripperActor("cup_lip"));
        QVERIFY(lip->GetNumberOfPoints() >= 32);
        const Vec3 n = c.normals[0].normalized();
        for (vtkIdType i = 0; i < lip->GetNumberOfPoints(); ++i) {
            const Vec3 d = pointOf(lip, i) - cup->lipCenter;
            QVERIFY(std::abs(d.norm() - cfg.gripper.vacuum.cup_radius) < 1e-9);
            QVERIFY(std::abs(d.dot(n)) < 1e-9);
        }
        // On a flat face of the cube: the hits are on the lip circle and coplanar; the fitted
        // plane is the face and the seated lip sits at the contact.
        QVERIFY2(cup->analysis.maxDeviation < 1e-5,
                 qPrintable(QString::number(cup->analysis.maxDeviation)));
        QVERIFY(cup->analysis.planeNormal.dot(n) > 1 - 1e-6);
        QVERIFY((cup->lipCenter - c.contacts[0]).norm() < 1e-5);
        for (const Vec3& h : cup->analysis.ringHits)
            QVERIFY(std::abs((h - cup->lipCenter).norm() - cfg.gripper.vacuum.cup_radius) < 1e-5);
        // The seal plane disk lies in the fitted plane.
        vtkPolyData* plane = inputOf(w_->scene()->gripperActor("seal_plane"));
        for (vtkIdType i = 0; i < plane->GetNumberOfPoints(); ++i)
            QVERIFY(std::abs((pointOf(plane, i) - cup->analysis.planePoint)
                                 .dot(cup->analysis.planeNormal)) < 1e-9);
        // The shaft reaches approach_length along the axis.
        double b[6];
        inputOf(w_->scene()->gripperActor("cup_body"))->GetBounds(b);
        const Vec3 top = cup->lipCenter + cup->axis * cfg.gripper.vacuum.approach_length;
        for (int k = 0; k < 3; ++k)
            QVERIFY(top[k] >= b[2 * k] - 1e-9 && top[k] <= b[2 * k + 1] + 1e-9);
        qInfo("cup analysis on selection: %.3f ms", w_->scene()->lastCupMs());
        QVERIFY(w_->scene()->lastCupMs() >= 0 && w_->scene()->lastCupMs() < 20);
    }

    /// The kept cup whose face looks most directly at the camera, nearest its face's centre.
    CandidateId frontCup() const {
        const auto& cands = selection().candidates;
        const Vec3 cam = cameraPosition();
        const Vec3 mid = 0.5 * (prepared().mesh.mesh.bboxMin() + prepared().mesh.mesh.bboxMax());
        double best = -2;
        for (const auto& c : cands)
            best = std::max(best, c.normals[0].dot((cam - c.contacts[0]).normalized()));
        CandidateId id = -1;
        double bestDist = 1e9;
        for (const auto& c : cands) {
            const Vec3 n = c.normals[0];
            if (n.dot((cam - c.contacts[0]).normalized()) < best - 0.1)
                continue;
            const Vec3 d = c.contacts[0] - mid;
            const double off = (d - n * n.dot(d)).norm();
            if (off < bestDist) {
                bestDist = off;
                id = c.id;
            }
        }
        return id;
    }

private slots:
    void initTestCase() {
        // A gripper registered at run time, before the window lists gripper.type's choices.
        registerGripper([] { return std::make_unique<Tweezers>(); });
        QVERIFY(tmp_.isValid());
        dir_ = qEnvironmentVariableIsSet("GF_SCREENSHOT_DIR")
                   ? qEnvironmentVariable("GF_SCREENSHOT_DIR")
                   : tmp_.path();
        Config cfg;
        cfg.sampling.count = 400;
        cfg.render.views = 2;
        w_ = std::make_unique<MainWindow>(cfg, demoObjects());
        w_->resize(1600, 1150);
        w_->show();
        QVERIFY(QTest::qWaitForWindowExposed(w_.get()));
        // Solid mesh: the pixel checks look at the gripper in front of an opaque object.
        w_->findChild<QComboBox*>("meshStyle")->setCurrentIndex(0);
        w_->controller()->setCurrent(1); // the cube: flat faces
        waitForSelection([&] { return selection().gripper == "parallel_jaw"; });
        QCOMPARE(w_->findChild<QComboBox*>("colorMetric")->currentText(), QString("epsilon"));
    }

    void vacuumSwitchChangesTheView() {
        switchGripper("vacuum");
        const SelectionResult& sel = selection();
        QVERIFY(sel.candidates.size() > 20);
        for (const auto& c : sel.candidates)
            QCOMPARE(c.contacts.size(), std::size_t(1));
        // Every kept cup is drawn (one pickable tick each); the funnel lists the cup's filters.
        QCOMPARE(w_->scene()->shownCandidates(), int(sel.candidates.size()));
        auto* funnel = w_->findChild<QTableWidget*>("funnelTable");
        QVERIFY(funnel);
        QTRY_COMPARE(funnel->rowCount(), 4);
        QCOMPARE(funnel->item(0, 0)->text(), QString("contact_ring"));
        QCOMPARE(funnel->item(3, 0)->text(), QString("approach_collision"));
        // The colour metric moved from epsilon (no cup metric) to one that applies to a cup.
        const QString metric = w_->findChild<QComboBox*>("colorMetric")->currentText();
        QVERIFY2(metric == "com_distance" || metric == "seal_quality" ||
                     metric == "wrench_resistance",
                 qPrintable(metric));
        // The table drops the jaw columns (width, mode) and lists the cup's metrics.
        const auto& cols = w_->table()->model()->columns();
        QVERIFY(std::find(cols.begin(), cols.end(), "width") == cols.end());
        QVERIFY(std::find(cols.begin(), cols.end(), "mode") == cols.end());
        QVERIFY(std::find(cols.begin(), cols.end(), "seal_quality") != cols.end());
        // Rejected samples (one per rejection) as points coloured by their filter.
        QAction* rej = action("Rejected");
        QVERIFY(rej);
        rej->setChecked(true);
        QVERIFY(!sel.rejected.empty());
        QCOMPARE(w_->scene()->shownRejected(),
                 int(std::min<std::size_t>(sel.rejected.size(), Scene3D::kMaxRejected)));
        QVERIFY(w_->scene()->legendVisible());
        capture("vacuum-rejected");
        rej->setChecked(false);
        QCOMPARE(w_->scene()->shownRejected(), 0);
    }

    void selectedCupIsDrawn() {
        QCOMPARE(w_->scene()->gripperParts(), 0);
        w_->scene()->resetCamera();
        const CandidateId id = frontCup();
        QVERIFY(id >= 0);
        const QImage before = w_->view3d()->grabFramebuffer();
        clickRow(id);
        const GraspCandidate* c = nullptr;
        for (const auto& k : selection().candidates)
            if (k.id == id)
                c = &k;
        QVERIFY(c);
        checkCup(*c);
        const auto labels = w_->statusBar()->findChildren<QLabel*>();
        QVERIFY(std::any_of(labels.begin(), labels.end(),
                            [](QLabel* l) { return l->text().contains("ring rays hit"); }));
        // The framebuffer changes where the cup is drawn: on the shaft (in front of the
        // background or the object) and on the seal plane disk just outside the lip; not in the
        // background corner.
        const QImage after = w_->view3d()->grabFramebuffer();
        const CupPose* cup = w_->scene()->selectedCup();
        const Vec3 side = anyPerpendicular(cup->axis);
        for (const Vec3& x : {Vec3(cup->lipCenter + cup->axis * (2.0 * cup->lipRadius)),
                              Vec3(cup->lipCenter + side * (1.2 * cup->lipRadius))}) {
            const QPoint at = pixel(x, after);
            QVERIFY2(after.rect().contains(at),
                     qPrintable(QString("%1 %2").arg(at.x()).arg(at.y())));
            const int changed =
                changedPixels(before, after, QRect(at - QPoint(4, 4), QSize(9, 9)), 10);
            QVERIFY2(changed > 20,
                     qPrintable(QString("%1 at %2 %3").arg(changed).arg(at.x()).arg(at.y())));
        }
        QCOMPARE(changedPixels(before, after, QRect(0, 0, 12, 12)), 0);
        capture("vacuum-cup");
        captureAt("vacuum-cup-closeup", cup->lipCenter + cup->axis * cup->lipRadius, 2.5);
        w_->findChild<QComboBox*>("meshStyle")->setCurrentIndex(1); // the default: transparent
        captureAt("vacuum-cup-closeup-transparent", cup->lipCenter + cup->axis * cup->lipRadius,
                  2.5);
        w_->findChild<QComboBox*>("meshStyle")->setCurrentIndex(0);

        // ring_samples and cup_radius through the panel: the cup follows.
        const auto* old = &selection();
        auto* ring = w_->findChild<QSpinBox*>("opt:gripper.vacuum.ring_samples");
        QVERIFY(ring);
        ring->setValue(12);
        waitForSelection([&] {
            return &selection() != old &&
                   w_->controller()->config().gripper.vacuum.ring_samples == 12;
        });
        old = &selection();
        auto* radius = w_->findChild<QDoubleSpinBox*>("opt:gripper.vacuum.cup_radius");
        QVERIFY(radius);
        radius->setValue(0.007);
        waitForSelection([&] {
            return &selection() != old &&
                   w_->controller()->config().gripper.vacuum.cup_radius == 0.007;
        });
        QCOMPARE(w_->scene()->gripperParts(), 0); // a new selection clears the old one
        const CandidateId id2 = frontCup();
        QVERIFY(id2 >= 0);
        clickRow(id2);
        for (const auto& k : selection().candidates)
            if (k.id == id2)
                c = &k;
        checkCup(*c);
        QCOMPARE(int(inputOf(w_->scene()->gripperActor("ring_hits"))->GetNumberOfPoints()), 12);
        QCOMPARE(w_->scene()->selectedCup()->lipRadius, 0.007);
        capture("vacuum-cup-12-rays");
        // A click on a cup's tick in the 3D view selects that cup (table and scene agree).
        w_->selectCandidate(-1);
        const GraspCandidate* tick = nullptr;
        for (const auto& k : selection().candidates)
            if (k.id == id2)
                tick = &k;
        const QPoint p = w_->scene()->project(
            tick->contacts[0] + 0.5 * w_->controller()->config().gripper.vacuum.cup_radius *
                                    tick->normals[0].normalized());
        QVERIFY(w_->view3d()->rect().contains(p));
        QTest::mouseClick(w_->view3d(), Qt::LeftButton, {}, p);
        QTRY_VERIFY(w_->scene()->selected() >= 0);
        QTRY_COMPARE(w_->table()->selectedCandidate(), w_->scene()->selected());
        QVERIFY(w_->scene()->selectedCup());
        w_->selectCandidate(-1);
        QCOMPARE(w_->scene()->gripperParts(), 0);
        QVERIFY(!w_->scene()->selectedCup());
    }

    void threeFingerSwitchAndFingers() {
        switchGripper("three_finger");
        const SelectionResult& sel = selection();
        QVERIFY(sel.candidates.size() > 10);
        QCOMPARE(w_->scene()->shownCandidates(), int(sel.candidates.size()));
        auto* funnel = w_->findChild<QTableWidget*>("funnelTable");
        QTRY_COMPARE(funnel->rowCount(), 5);
        QCOMPARE(funnel->item(0, 0)->text(), QString("triple_search"));
        QCOMPARE(funnel->item(4, 0)->text(), QString("force_closure"));
        // The hand coming from the camera's side, so the palm is in view.
        w_->scene()->resetCamera();
        const Vec3 cam = cameraPosition();
        CandidateId id = -1;
        double best = 2;
        for (const auto& c : sel.candidates) {
            const double a = c.approach.dot((cam - c.center).normalized());
            if (a < best) {
                best = a;
                id = c.id;
            }
        }
        QVERIFY(id >= 0);
        const QImage before = w_->view3d()->grabFramebuffer();
        clickRow(id);
        const GraspCandidate* c = nullptr;
        for (const auto& k : sel.candidates)
            if (k.id == id)
                c = &k;
        QVERIFY(c);
        QVERIFY(!w_->scene()->selectedCup());
        QCOMPARE(w_->scene()->gripperParts(), 5);
        for (const char* role : {"finger0", "finger1", "finger2", "palm", "wrist"})
            checkVisible(role);
        QVERIFY(!w_->scene()->gripperActor("finger3"));
        // Each finger is the body's finger box (Gripper::body(): the shape the selection sweeps
        // and the physics simulates): its pad on the contact, finger_length long along the
        // approach, its tip finger_reach past the contact.
        const Config& cfg = w_->controller()->config();
        const auto& tf = cfg.gripper.three_finger;
        const double L = tf.finger_length;
        const ThreeFingerHand hand = threeFingerHand(*c, cfg);
        QVERIFY(hand.valid);
        for (int k = 0; k < 3; ++k) {
            vtkActor* f = w_->scene()->gripperActor("finger" + std::to_string(k));
            vtkMatrix4x4* m = f->GetUserMatrix();
            QVERIFY(m);
            Eigen::Matrix4d T;
            for (int r = 0; r < 4; ++r)
                for (int col = 0; col < 4; ++col)
                    T(r, col) = m->GetElement(r, col);
            const Vec3 z = T.block<3, 1>(0, 2);
            QVERIFY((z - c->approach.normalized()).norm() < 1e-9);
            double b[6];
            inputOf(f)->GetBounds(b);
            const double len = b[5] - b[4], thick = b[1] - b[0], breadth = b[3] - b[2];
            // The drawing's points are single precision (vtkPoints): 1 um is far below a
            // millimetre.
            QVERIFY2(std::abs(len - L) < 1e-6, qPrintable(QString::number(len - L)));
            QVERIFY(std::abs(thick - tf.finger_thickness) < 1e-6);
            QVERIFY(std::abs(breadth - tf.finger_width) < 1e-6);
            // The contact in the finger's frame (x = closing direction): on the pad face
            // (x = +thickness / 2), finger_reach below the tip.
            const Vec3 local = T.block<3, 3>(0, 0).transpose() *
                               (c->contacts[std::size_t(k)] - Vec3(T.block<3, 1>(0, 3)));
            QVERIFY(std::abs(local.x() - thick / 2) < 1e-6);
            QVERIFY(std::abs(local.y()) < 1e-6);
            QVERIFY(std::abs(local.z() - (b[5] - tf.finger_reach)) < 1e-6);
            // The finger closes towards the centroid.
            QVERIFY(Vec3(T.block<3, 1>(0, 0)).dot(c->contacts[std::size_t(k)] - c->center) < 0);
        }
        // The palm disk's face lies finger_length - finger_reach behind the contacts.
        vtkActor* palmActor = w_->scene()->gripperActor("palm");
        double pb[6];
        palmActor->GetBounds(pb);
        const Vec3 palmMid(0.5 * (pb[0] + pb[1]), 0.5 * (pb[2] + pb[3]), 0.5 * (pb[4] + pb[5]));
        QVERIFY(std::abs((palmMid - c->center).dot(c->approach.normalized()) +
                         (L - tf.finger_reach + 0.5 * tf.finger_thickness)) < 1e-9);
        // The framebuffer changes at the palm.
        const QImage after = w_->view3d()->grabFramebuffer();
        const QPoint at = pixel(hand.palm, after);
        QVERIFY2(after.rect().contains(at), qPrintable(QString("%1 %2").arg(at.x()).arg(at.y())));
        const int changed = changedPixels(before, after, QRect(at - QPoint(10, 10), QSize(21, 21)));
        QVERIFY2(changed > 50, qPrintable(QString::number(changed)));
        const auto labels = w_->statusBar()->findChildren<QLabel*>();
        QVERIFY(std::any_of(labels.begin(), labels.end(),
                            [](QLabel* l) { return l->text().contains("three fingers"); }));
        capture("three-finger");
        captureAt("three-finger-whole-hand", hand.centroid - hand.approach * (0.5 * L), 0.8);
        w_->findChild<QComboBox*>("meshStyle")->setCurrentIndex(1);
        captureAt("three-finger-whole-hand-transparent", hand.centroid - hand.approach * (0.5 * L),
                  0.8);
        // From the side: the approach axis across the picture, the fingers from the palm to the
        // contacts.
        Vec3 side = hand.approach.cross(Vec3::UnitZ());
        if (side.norm() < 0.3)
            side = hand.approach.cross(Vec3::UnitX());
        captureAt("three-finger-side-transparent", hand.centroid - hand.approach * (0.5 * L), 0.8,
                  side + 0.3 * Vec3::UnitZ());
        w_->findChild<QComboBox*>("meshStyle")->setCurrentIndex(0);
        w_->selectCandidate(-1);
        QCOMPARE(w_->scene()->gripperParts(), 0);
    }

    void backToParallelJaw() {
        switchGripper("parallel_jaw");
        // The colour metric used with the parallel jaw before comes back.
        QCOMPARE(w_->findChild<QComboBox*>("colorMetric")->currentText(), QString("epsilon"));
        const auto& cols = w_->table()->model()->columns();
        QVERIFY(std::find(cols.begin(), cols.end(), "width") != cols.end());
        const CandidateId id = selection().candidates.front().id;
        clickRow(id);
        QCOMPARE(w_->scene()->gripperParts(), 4);
        QVERIFY(!w_->scene()->selectedCup());
        for (const char* role : {"finger0", "finger1", "palm", "wrist"})
            checkVisible(role);
    }

    void newTwoContactGripperIsDrawnFromItsHand() {
        // Two contacts like the parallel jaw, but no jaws, palm or width column: the view, the
        // table and the status line come from what the gripper says.
        switchGripper("tweezers");
        QVERIFY(!selection().candidates.empty());
        const auto& cols = w_->table()->model()->columns();
        QVERIFY(std::find(cols.begin(), cols.end(), "width") == cols.end());
        QVERIFY(std::find(cols.begin(), cols.end(), "mode") == cols.end());
        QVERIFY(std::find(cols.begin(), cols.end(), "epsilon") != cols.end());
        const GraspCandidate c = selection().candidates.front();
        clickRow(c.id);
        QCOMPARE(w_->scene()->gripperRoles(), (std::vector<std::string>{"finger0", "finger1"}));
        QVERIFY(!w_->scene()->gripperActor("palm"));
        // Each fingertip cube sits where the physics hand starts it.
        const PhysicsHand hand =
            findGripper("tweezers")->physicsHand(c, w_->controller()->config());
        QCOMPARE(int(hand.fingers.size()), 2);
        for (int i = 0; i < 2; ++i) {
            checkVisible("finger" + std::to_string(i));
            // The actor's world bounds (its user matrix places the cube): centred on the start.
            const double* b = w_->scene()->gripperActor("finger" + std::to_string(i))->GetBounds();
            const Vec3 mid(0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]));
            QVERIFY((mid - hand.fingers[std::size_t(i)].start.translation()).norm() < 1e-9);
        }
        const auto labels = w_->statusBar()->findChildren<QLabel*>();
        QVERIFY(std::any_of(labels.begin(), labels.end(), [](QLabel* l) {
            return l->text().contains("tweezers across 2 contacts");
        }));
        switchGripper("parallel_jaw");
    }

    void cleanupTestCase() { w_.reset(); }
};

QTEST_MAIN(TestGripperViews)
#include "test_gripper_views.moc"
