// A reviewed dataset whose meshes were moved, in the inspector with real widgets and VTK under
// Xvfb: two meshes exported headless, the dataset copied, the meshes moved away. Opened, the
// inspector says which meshes are not found (banner over the object list, the list's entries)
// and keeps the labels reviewable; File > Locate meshes… (its folder picker replaced, the rest
// is the action's own code) with a folder holding a same-named mesh of other bytes reports it
// changed and does not use it; with the folder holding the moved meshes (one by its relative
// path, one by its file name) both get their 3D mesh without reopening; a new window opening
// the same dataset finds them through the remembered folder without asking.
#include "core/common/Sha256.h"
#include "core/mesh/Primitives.h"
#include "ui/CandidateTable.h"
#include "ui/Controller.h"
#include "ui/GuiMain.h"
#include "ui/MainActions.h"
#include "ui/MainWindow.h"
#include "ui/Scene3D.h"

#include <QAction>
#include <QFrame>
#include <QLabel>
#include <QListWidget>
#include <QMenu>
#include <QMenuBar>
#include <QPushButton>
#include <QSignalSpy>
#include <QTableView>
#include <QTemporaryDir>
#include <QtTest>

#include "support/CliRun.h"
#include "support/GuiTestUtil.h"

#include <vtkActor.h>
#include <vtkMapper.h>
#include <vtkPolyData.h>

#include <filesystem>

using namespace gf;
using namespace gf::ui;
using gf::primitives::box;
using gf::primitives::cylinder;
namespace fs = std::filesystem;

class TestReviewMeshes : public QObject {
    Q_OBJECT
public:
    static void initMain() { gftest::initGuiTestMain(); }

private:
    QTemporaryDir tmp_;
    fs::path t_, dataset_, store_, decoy_;
    std::unique_ptr<MainWindow> w_;
    int picked_ = 0;

    static const ObjectState& object(MainWindow& w, int i) { return w.controller()->object(i); }
    /// The 3D view draws object `i`'s own mesh (it is current and its triangles are the actor's).
    static bool meshDrawn(MainWindow& w, int i) {
        if (w.controller()->current() != i || !object(w, i).prepared)
            return false;
        vtkActor* a = w.scene()->meshActor();
        if (!a || !a->GetVisibility() || !a->GetMapper())
            return false;
        auto* pd = vtkPolyData::SafeDownCast(a->GetMapper()->GetInput());
        return pd &&
               pd->GetNumberOfPolys() == vtkIdType(object(w, i).prepared->mesh.mesh.faces.size());
    }
    static int indexOf(MainWindow& w, const std::string& name) {
        for (int i = 0; i < w.controller()->objectCount(); ++i)
            if (object(w, i).source.name == name)
                return i;
        return -1;
    }
    bool waitChecked(MainWindow& w, QSignalSpy& spy, int& missing, int& changed) {
        if (spy.isEmpty() && !spy.wait(30000))
            return false;
        const QList<QVariant> args = spy.takeFirst();
        missing = args[0].toInt();
        changed = args[1].toInt();
        return !w.meshCheckRunning();
    }
    void openWindow(std::unique_ptr<MainWindow>& w) {
        w = std::make_unique<MainWindow>(Config(), std::vector<ObjectSource>{});
        w->resize(1280, 800);
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
    }

private slots:
    void initTestCase() {
        QVERIFY(tmp_.isValid());
        t_ = tmp_.path().toStdString();
        // Two meshes where the export sees them; the dataset records those absolute paths.
        const fs::path orig = t_ / "orig";
        fs::create_directories(orig / "parts");
        fs::create_directories(orig / "tools");
        gftest::writeObj((orig / "parts/block.obj").string(), box(0.05, 0.04, 0.03));
        gftest::writeObj((orig / "tools/peg.obj").string(), cylinder(0.012, 0.06, 24));
        const QString cfg = gftest::writeConfig(tmp_.path());
        const fs::path exported = t_ / "export";
        const gftest::Run r = gftest::runProgram(
            GF_APP_PATH, {"--headless", "--config", cfg, "--quiet", "--output",
                          QString::fromStdString(exported.string()), "--input",
                          QString::fromStdString((orig / "parts/block.obj").string()),
                          QString::fromStdString((orig / "tools/peg.obj").string())});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        // The dataset moves to another folder; its meshes move elsewhere: block keeps its last
        // folder (found by relative path), peg lands directly in the folder (by file name).
        dataset_ = t_ / "review" / "dataset";
        fs::create_directories(dataset_.parent_path());
        fs::copy(exported, dataset_, fs::copy_options::recursive);
        store_ = t_ / "store";
        fs::create_directories(store_ / "parts");
        fs::rename(orig / "parts/block.obj", store_ / "parts/block.obj");
        fs::rename(orig / "tools/peg.obj", store_ / "peg.obj");
        // Same names, other bytes.
        decoy_ = t_ / "decoy";
        fs::create_directories(decoy_ / "parts");
        gftest::writeObj((decoy_ / "parts/block.obj").string(), box(0.05, 0.04, 0.03), 1.01);
        gftest::writeObj((decoy_ / "peg.obj").string(), cylinder(0.012, 0.06, 24), 1.01);

        openWindow(w_);
        w_->setFolderPicker([this] {
            ++picked_;
            return QString::fromStdString((picked_ == 1 ? decoy_ : store_).string());
        });
    }

    void saysWhichMeshesAreMissingAndKeepsTheLabels() {
        QAction* locate = w_->findChild<QAction*>("locateMeshes");
        QVERIFY(locate);
        QVERIFY(!locate->isEnabled()); // no dataset yet
        // In the File menu.
        QMenu* file = nullptr;
        for (QAction* a : w_->menuBar()->actions())
            if (a->menu() && a->text() == "&File")
                file = a->menu();
        QVERIFY(file && file->actions().contains(locate));

        QSignalSpy checked(w_.get(), &MainWindow::meshesChecked);
        QVERIFY(w_->openDataset(QString::fromStdString(dataset_.string())));
        QVERIFY(locate->isEnabled());
        int missing = -1, changed = -1;
        QVERIFY(waitChecked(*w_, checked, missing, changed));
        QCOMPARE(missing, 2);
        QCOMPARE(changed, 0);
        QCOMPARE(w_->meshLookups().size(), std::size_t(2));
        for (const MeshLookup& m : w_->meshLookups()) {
            QCOMPARE(m.status, MeshStatus::Missing);
            QVERIFY(!m.looked.empty()); // the recorded path was looked at
        }
        auto* banner = w_->findChild<QFrame*>("meshBanner");
        auto* text = w_->findChild<QLabel*>("meshBannerText");
        QVERIFY(banner && text);
        QVERIFY(banner->isVisible());
        QVERIFY2(text->text().contains("2 of 2 objects' meshes not found"),
                 qPrintable(text->text()));
        auto* list = w_->findChild<QListWidget*>("objectList");
        QCOMPARE(list->count(), 2);
        for (int i = 0; i < 2; ++i)
            QVERIFY2(list->item(i)->text().contains("mesh not found"),
                     qPrintable(list->item(i)->text()));
        // The current object: its labels in the table and its depth images, no mesh.
        const int cur = w_->controller()->current();
        QVERIFY(cur >= 0);
        QTRY_VERIFY_WITH_TIMEOUT(
            !object(*w_, cur).error.isEmpty() && !object(*w_, cur).views.empty(), 30000);
        QVERIFY(!object(*w_, cur).prepared);
        QVERIFY(object(*w_, cur).error.contains("not found"));
        QVERIFY(w_->table()->model()->rowCount() > 0);
        QCOMPARE(w_->table()->model()->rowCount(),
                 int(object(*w_, cur).selection->candidates.size()));
        QVERIFY(!meshDrawn(*w_, cur));
    }

    void aSameNamedMeshWithOtherBytesIsChangedAndNotUsed() {
        QSignalSpy checked(w_.get(), &MainWindow::meshesChecked);
        // The banner's button is the menu action.
        auto* button = w_->findChild<QPushButton*>("meshBannerLocate");
        QVERIFY(button && button->isVisible());
        QTest::mouseClick(button, Qt::LeftButton);
        QCOMPARE(picked_, 1);
        QCOMPARE(w_->meshFolder(), QString::fromStdString(decoy_.string()));
        int missing = -1, changed = -1;
        QVERIFY(waitChecked(*w_, checked, missing, changed));
        QCOMPARE(missing, 0);
        QCOMPARE(changed, 2);
        const int block = indexOf(*w_, "block");
        QVERIFY(block >= 0);
        QCOMPARE(w_->meshLookups()[std::size_t(block)].status, MeshStatus::Changed);
        QCOMPARE(w_->meshLookups()[std::size_t(block)].path, decoy_ / "parts/block.obj");
        auto* text = w_->findChild<QLabel*>("meshBannerText");
        QVERIFY2(text->text().contains("2 changed since the export"), qPrintable(text->text()));
        QVERIFY(w_->findChild<QFrame*>("meshBanner")->isVisible());
        auto* list = w_->findChild<QListWidget*>("objectList");
        QVERIFY(list->item(block)->text().contains("mesh changed"));
        QTest::qWait(200); // nothing is loaded from a changed mesh
        for (int i = 0; i < 2; ++i)
            QVERIFY(!object(*w_, i).prepared);
    }

    void theFolderWithTheMovedMeshesGivesThemTheir3DView() {
        QSignalSpy checked(w_.get(), &MainWindow::meshesChecked);
        w_->actions()->locateMeshes->trigger();
        QCOMPARE(picked_, 2);
        int missing = -1, changed = -1;
        QVERIFY(waitChecked(*w_, checked, missing, changed));
        QCOMPARE(missing, 0);
        QCOMPARE(changed, 0);
        const int block = indexOf(*w_, "block"), peg = indexOf(*w_, "peg");
        QVERIFY(block >= 0 && peg >= 0);
        QCOMPARE(w_->meshLookups()[std::size_t(block)].path, store_ / "parts/block.obj");
        QCOMPARE(w_->meshLookups()[std::size_t(peg)].path, store_ / "peg.obj");
        QVERIFY(!w_->findChild<QFrame*>("meshBanner")->isVisible());
        // The current object is loaded again at once, and drawn with its mesh.
        const int cur = w_->controller()->current();
        QTRY_VERIFY_WITH_TIMEOUT(meshDrawn(*w_, cur), 30000);
        QVERIFY(object(*w_, cur).error.isEmpty());
        QCOMPARE(object(*w_, cur).prepared->sha256,
                 sha256File(w_->meshLookups()[std::size_t(cur)].path));
        // The other one when it is shown.
        const int other = cur == block ? peg : block;
        w_->findChild<QListWidget*>("objectList")->setCurrentRow(other);
        QTRY_VERIFY_WITH_TIMEOUT(meshDrawn(*w_, other), 30000);
        auto* list = w_->findChild<QListWidget*>("objectList");
        for (int i = 0; i < 2; ++i)
            QVERIFY2(!list->item(i)->text().contains("mesh"), qPrintable(list->item(i)->text()));
    }

    void reopeningFindsThemThroughTheRememberedFolder() {
        w_.reset();
        std::unique_ptr<MainWindow> w;
        openWindow(w);
        int asked = 0;
        w->setFolderPicker([&asked] {
            ++asked;
            return QString();
        });
        QSignalSpy checked(w.get(), &MainWindow::meshesChecked);
        w->openPaths({QString::fromStdString((dataset_ / "dataset.json").string())});
        QCOMPARE(w->meshFolder(), QString::fromStdString(store_.string()));
        int missing = -1, changed = -1;
        QVERIFY(waitChecked(*w, checked, missing, changed));
        QCOMPARE(missing, 0);
        QCOMPARE(changed, 0);
        QTRY_VERIFY_WITH_TIMEOUT(meshDrawn(*w, w->controller()->current()), 30000);
        QVERIFY(!w->findChild<QFrame*>("meshBanner")->isVisible());
        QCOMPARE(asked, 0);
    }
};

QTEST_MAIN(TestReviewMeshes)
#include "test_review_meshes.moc"
