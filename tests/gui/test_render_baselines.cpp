// The 3D view and the depth view compared with baseline images (tests/data/baselines), as F3D's
// render tests do: a fixed-size view, the core's results for the demo shapes, each render
// compared pixel by pixel within a tolerance (gftest::matchesBaseline; on a mismatch or a
// missing baseline the image and a difference image are written out for a human to look at).
// Covered: candidates coloured by a metric with the colour bar and camera frustums; the selected
// parallel-jaw gripper; rejected pairs with their legend on a transparent mesh; curvature colours
// on a wireframe; the vacuum cup; the three-finger hand; a depth image with its grasps. The last
// case breaks a render on purpose (a part of the gripper missing, the mesh in another colour)
// and checks that the comparison fails: the tolerance lets no real regression through.
#include "core/pipeline/ObjectSession.h"
#include "ui/DepthView.h"
#include "ui/GuiMain.h"
#include "ui/Scene3D.h"
#include "ui/VtkView.h"

#include <QVBoxLayout>
#include <QtTest>

#include "support/GuiTestUtil.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>

using namespace gf;
using namespace gf::ui;

namespace {

struct Computed {
    std::shared_ptr<const PreparedObject> prepared;
    std::shared_ptr<const SampleSet> samples;
    std::shared_ptr<const SelectionResult> selection;
    std::vector<CameraPose> poses;
    std::shared_ptr<const ViewResult> view;
};

Computed compute(const std::string& shape, const Config& cfg) {
    ObjectSession s({shape, {}, shape});
    s.setKeepRejected(true);
    Computed c;
    c.prepared = s.prepared(cfg);
    c.samples = s.samples(cfg);
    c.selection = s.selection(cfg);
    c.poses = s.cameraPoses(cfg);
    c.view = s.view(cfg, 0);
    return c;
}

Config baseConfig() {
    Config cfg;
    cfg.sampling.count = 300;
    cfg.selection.max_candidates = 120;
    cfg.render.views = 3;
    cfg.camera.width = 320;
    cfg.camera.height = 240;
    cfg.camera.fx = cfg.camera.fy = 300;
    return cfg;
}

} // namespace

class TestRenderBaselines : public QObject {
    Q_OBJECT
public:
    static void initMain() { gftest::initGuiTestMain(); }

private:
    std::unique_ptr<QWidget> window_;
    VtkView* view_ = nullptr;
    std::unique_ptr<Scene3D> scene_;

    /// Show `c` in a fresh scene state with these options.
    void show(const Computed& c, const Config& cfg, const std::string& metric,
              Scene3D::MeshStyle style, bool samples, bool rejected, bool curvature, bool cameras) {
        scene_->setSelected(-1);
        scene_->setColorMetric(metric);
        scene_->setMeshStyle(style);
        scene_->setShowSamples(samples);
        scene_->setShowRejected(rejected);
        scene_->setColorSamplesByCurvature(curvature);
        scene_->setShowCameras(cameras);
        scene_->setObject(c.prepared, c.samples, c.selection, cfg);
        scene_->setCameras(c.poses, cfg);
        scene_->setActiveCamera(0);
        scene_->resetCamera();
    }

    void expectBaseline(const QImage& img, const QString& name) {
        QVERIFY(!img.isNull());
        QString why;
        QVERIFY2(gftest::matchesBaseline(img, name, &why), qPrintable(why));
    }

    /// The candidate whose gripper comes from the camera's side (drawn in front of the object).
    CandidateId facingCandidate(const Computed& c) const {
        double eye[3];
        view_->renderer()->GetActiveCamera()->GetPosition(eye);
        CandidateId best = -1;
        double bestDot = 2;
        for (const auto& k : c.selection->candidates) {
            const double d =
                k.approach.normalized().dot((Vec3(eye[0], eye[1], eye[2]) - k.center).normalized());
            if (d < bestDot) {
                bestDot = d;
                best = k.id;
            }
        }
        return best;
    }

    /// Select the facing candidate and frame it (F).
    void selectFacing(const Computed& c) {
        const CandidateId id = facingCandidate(c);
        QVERIFY(id >= 0);
        scene_->setSelected(id);
        scene_->frameSelected();
    }

    QImage render() {
        QApplication::processEvents();
        return view_->grabFramebuffer();
    }

private slots:
    void initTestCase() {
        window_ = std::make_unique<QWidget>();
        auto* l = new QVBoxLayout(window_.get());
        l->setContentsMargins(0, 0, 0, 0);
        view_ = new VtkView;
        view_->setFixedSize(480, 360);
        l->addWidget(view_);
        scene_ = std::make_unique<Scene3D>(view_);
        window_->show();
        QVERIFY(QTest::qWaitForWindowExposed(window_.get()));
    }

    void candidatesByMetricWithColourBar() {
        const Config cfg = baseConfig();
        const Computed cube = compute("cube", cfg);
        QVERIFY(cube.selection->candidates.size() > 50);
        show(cube, cfg, "epsilon", Scene3D::MeshStyle::Solid, true, false, false, true);
        QVERIFY(scene_->colorBarVisible());
        expectBaseline(render(), "cube-epsilon");
    }

    void selectedParallelJaw() {
        const Config cfg = baseConfig();
        const Computed cube = compute("cube", cfg);
        show(cube, cfg, "epsilon", Scene3D::MeshStyle::Transparent, true, false, false, false);
        selectFacing(cube);
        QCOMPARE(scene_->gripperParts(), 4);
        expectBaseline(render(), "cube-parallel-jaw");
    }

    void rejectedPairsWithLegend() {
        const Config cfg = baseConfig();
        const Computed cyl = compute("cylinder", cfg);
        show(cyl, cfg, "width", Scene3D::MeshStyle::Transparent, false, true, false, false);
        QVERIFY(scene_->legendVisible());
        expectBaseline(render(), "cylinder-rejected");
    }

    void curvatureOnWireframe() {
        Config cfg = baseConfig();
        cfg.sampling.count = 800;
        const Computed cyl = compute("cylinder", cfg);
        show(cyl, cfg, "epsilon", Scene3D::MeshStyle::Wireframe, true, false, true, false);
        expectBaseline(render(), "cylinder-curvature-wireframe");
    }

    void vacuumCup() {
        Config cfg = baseConfig();
        cfg.gripper.type = "vacuum";
        const Computed cube = compute("cube", cfg);
        QVERIFY(!cube.selection->candidates.empty());
        show(cube, cfg, "seal_quality", Scene3D::MeshStyle::Solid, false, false, false, false);
        selectFacing(cube);
        QVERIFY(scene_->selectedCup());
        expectBaseline(render(), "cube-vacuum-cup");
    }

    void threeFingerHand() {
        Config cfg = baseConfig();
        cfg.gripper.type = "three_finger";
        const Computed cyl = compute("cylinder", cfg);
        QVERIFY(!cyl.selection->candidates.empty());
        show(cyl, cfg, "epsilon", Scene3D::MeshStyle::Transparent, false, false, false, false);
        selectFacing(cyl);
        QCOMPARE(scene_->gripperParts(), 5);
        expectBaseline(render(), "cylinder-three-finger");
    }

    void depthImageWithGrasps() {
        const Config cfg = baseConfig();
        const Computed cube = compute("cube", cfg);
        DepthView depth;
        depth.resize(480, 300);
        depth.setView(cube.view);
        QVERIFY(!cube.view->grasps.empty());
        depth.setSelected(cube.view->grasps.front().candidate);
        expectBaseline(depth.grab().toImage(), "cube-depth-view");
    }

    void aBrokenRenderFails() {
        // The scene of selectedParallelJaw with one finger missing, the scene of
        // candidatesByMetricWithColourBar with the mesh in a slightly other colour and coloured
        // by another metric: none may pass as its baseline.
        const Config cfg = baseConfig();
        const Computed cube = compute("cube", cfg);
        show(cube, cfg, "epsilon", Scene3D::MeshStyle::Transparent, true, false, false, false);
        selectFacing(cube);
        const QImage good = render();
        const QImage base(gftest::baselinePath("cube-parallel-jaw"));
        QVERIFY2(!base.isNull(), "run selectedParallelJaw first (its baseline is missing)");
        const auto ok = gftest::compareImages(good, base, gftest::kPixelTolerance);
        QVERIFY(ok.share() <= gftest::kMaxDifferingShare);

        scene_->gripperActor("finger1")->VisibilityOff();
        const auto noFinger = gftest::compareImages(render(), base, gftest::kPixelTolerance);
        qInfo("one finger missing: %.2f %% of the pixels differ", 100 * noFinger.share());
        QVERIFY(noFinger.share() > gftest::kMaxDifferingShare);
        scene_->gripperActor("finger1")->VisibilityOn();

        // The solid cube of candidatesByMetricWithColourBar with the mesh 6 % less red and green
        // (15 of 255 levels): a subtle wrong colour.
        const QImage cubeBase(gftest::baselinePath("cube-epsilon"));
        QVERIFY(!cubeBase.isNull());
        show(cube, cfg, "epsilon", Scene3D::MeshStyle::Solid, true, false, false, true);
        QVERIFY(gftest::compareImages(render(), cubeBase, gftest::kPixelTolerance).share() <=
                gftest::kMaxDifferingShare);
        scene_->meshActor()->GetProperty()->SetColor(0.80, 0.56, 0.30);
        const auto recoloured = gftest::compareImages(render(), cubeBase, gftest::kPixelTolerance);
        qInfo("mesh colour changed: %.2f %% of the pixels differ", 100 * recoloured.share());
        QVERIFY(recoloured.share() > gftest::kMaxDifferingShare);
        scene_->meshActor()->GetProperty()->SetColor(0.86, 0.62, 0.30);
        // Coloured by another metric.
        scene_->setColorMetric("robust_force_closure");
        const auto otherMetric = gftest::compareImages(render(), cubeBase, gftest::kPixelTolerance);
        qInfo("coloured by another metric: %.2f %% of the pixels differ",
              100 * otherMetric.share());
        QVERIFY(otherMetric.share() > gftest::kMaxDifferingShare);
    }

    void cleanupTestCase() {
        scene_.reset();
        window_.reset();
    }
};

QTEST_MAIN(TestRenderBaselines)
#include "test_render_baselines.moc"
