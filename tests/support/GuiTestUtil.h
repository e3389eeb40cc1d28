// Shared steps of the GUI tests (tests/gui): wait for the controller to publish a result, click a
// candidate's row in the candidate table, keep QSettings out of the user's files, and compare a
// render with a baseline image. Header-only; include after QtTest.
#pragma once

#include "ui/CandidateTable.h"
#include "ui/Controller.h"
#include "ui/GuiMain.h"
#include "ui/MainWindow.h"
#include "ui/Scene3D.h"
#include "ui/VtkView.h"

#include <QApplication>
#include <QDir>
#include <QFileInfo>
#include <QImage>
#include <QPainter>
#include <QSettings>
#include <QTableView>
#include <QTemporaryDir>
#include <QtTest>

#include <algorithm>
#include <cstdlib>
#include <memory>

namespace gftest {

/// True when the current object has a selection, the controller is idle, `pred()` holds and the
/// table (and, with `scene`, the 3D view) shows every kept candidate.
template <class Pred> bool selectionShown(gf::ui::MainWindow& w, Pred pred, bool scene = true) {
    const gf::ui::ObjectState& o = w.controller()->object(w.controller()->current());
    if (!o.selection || !o.prepared || w.controller()->busy() || !pred())
        return false;
    const int n = int(o.selection->candidates.size());
    return w.table()->model()->rowCount() == n && (!scene || w.scene()->shownCandidates() == n);
}

/// Every object computed, the current object's depth views rendered, the controller idle.
inline bool settled(gf::ui::MainWindow& w) {
    gf::ui::Controller* c = w.controller();
    if (c->busy())
        return false;
    for (int i = 0; i < c->objectCount(); ++i)
        if (!c->object(i).selection && c->object(i).error.isEmpty())
            return false;
    if (c->current() < 0)
        return true;
    const gf::ui::ObjectState& o = c->object(c->current());
    return !o.selection || o.views.size() == std::min<std::size_t>(o.poses.size(), 50);
}

/// Click the table row of candidate `id` (scrolled into view) and wait until it is selected.
inline void clickCandidateRow(gf::ui::MainWindow& w, gf::CandidateId id) {
    QTableView* view = w.table()->view();
    QModelIndex idx;
    for (int r = 0; r < view->model()->rowCount(); ++r)
        if (view->model()->data(view->model()->index(r, 0)).toLongLong() == id)
            idx = view->model()->index(r, 0);
    QVERIFY2(idx.isValid(), qPrintable(QString("no row for candidate %1").arg(id)));
    view->scrollTo(idx);
    QApplication::processEvents(); // lay the scrolled rows out before taking their rect
    QTest::mouseClick(view->viewport(), Qt::LeftButton, {}, view->visualRect(idx).center());
    QTRY_COMPARE(w.scene()->selected(), id);
    QTRY_COMPARE(w.table()->selectedCandidate(), id);
}

/// The candidate id shown in table row `row`.
inline gf::CandidateId candidateInRow(gf::ui::MainWindow& w, int row) {
    QTableView* view = w.table()->view();
    return view->model()->data(view->model()->index(row, 0)).toLongLong();
}

/// The whole window as on screen. QWidget::grab() leaves the 3D view empty (VTK draws into a
/// native window of its own): its picture is painted in.
inline QImage windowPicture(gf::ui::MainWindow& w) {
    QImage img = w.grab().toImage();
    const QImage view = w.view3d()->grabFramebuffer();
    if (!view.isNull()) {
        QPainter p(&img);
        p.drawImage(QRect(w.view3d()->mapTo(&w, QPoint(0, 0)), w.view3d()->size()), view);
    }
    return img;
}

/// Point QSettings (recent files, the saved window layout) at a fresh folder for this test
/// process, so that no run reads what another one saved. Call before any QSettings is used.
inline QString useTemporarySettings() {
    static QTemporaryDir dir;
    QSettings::setDefaultFormat(QSettings::IniFormat);
    QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, dir.path());
    return dir.path();
}

/// What every GUI test's initMain() does before the QApplication exists: the OpenGL surface
/// format VTK needs (ui/GuiMain.h) and settings of its own (useTemporarySettings).
inline void initGuiTestMain() {
    gf::ui::setDefaultSurfaceFormat();
    useTemporarySettings();
}

// ---- Baseline images (as F3D's render tests: compare with a tolerance, write the image out
// when the baseline is missing or differs, so that a human can look) ----

struct ImageDiff {
    int differing = 0; ///< pixels whose largest channel difference exceeds the tolerance
    int total = 0;     ///< pixels compared
    int largest = 0;   ///< largest channel difference seen
    bool sizeMismatch = false;
    double share() const { return total ? double(differing) / double(total) : 1.0; }
};

/// Per-pixel comparison of RGB: a pixel differs when any channel differs by more than `tol`.
/// `diff`, when given, gets an image that is black where the pixels agree and red where not.
inline ImageDiff compareImages(const QImage& a, const QImage& b, int tol, QImage* diff = nullptr) {
    ImageDiff d;
    if (a.size() != b.size()) {
        d.sizeMismatch = true;
        return d;
    }
    const QImage x = a.convertToFormat(QImage::Format_RGB32);
    const QImage y = b.convertToFormat(QImage::Format_RGB32);
    if (diff)
        *diff = QImage(x.size(), QImage::Format_RGB32);
    for (int r = 0; r < x.height(); ++r) {
        const auto* p = reinterpret_cast<const QRgb*>(x.constScanLine(r));
        const auto* q = reinterpret_cast<const QRgb*>(y.constScanLine(r));
        for (int c = 0; c < x.width(); ++c) {
            const int m =
                std::max({std::abs(qRed(p[c]) - qRed(q[c])), std::abs(qGreen(p[c]) - qGreen(q[c])),
                          std::abs(qBlue(p[c]) - qBlue(q[c]))});
            d.largest = std::max(d.largest, m);
            const bool bad = m > tol;
            d.differing += bad ? 1 : 0;
            if (diff)
                diff->setPixel(c, r, bad ? qRgb(255, 0, 0) : qRgb(m, m, m));
        }
    }
    d.total = x.width() * x.height();
    return d;
}

/// Tolerances of the render baselines. Mesa's llvmpipe under Xvfb draws the same pixels run
/// after run; the tolerance covers rounding (antialiased text and edges, another CPU's SIMD
/// width) while a missing part or a wrong colour changes more (test_render_baselines'
/// aBrokenRenderFails: one jaw finger missing changes 0.6 % of the pixels, the mesh 15 levels
/// less red and green or the candidates coloured by another metric far more).
constexpr int kPixelTolerance = 10;
constexpr double kMaxDifferingShare = 0.003;

/// Where images that do not match are written: $GF_TEST_OUTPUT_DIR, else ./baseline-output
/// (ctest runs the tests in build/tests).
inline QString baselineOutputDir() {
    const QString d = qEnvironmentVariableIsSet("GF_TEST_OUTPUT_DIR")
                          ? qEnvironmentVariable("GF_TEST_OUTPUT_DIR")
                          : QDir::currentPath() + "/baseline-output";
    QDir().mkpath(d);
    return d;
}

inline QString baselinePath(const QString& name) {
    return QStringLiteral(GF_TEST_DATA_DIR "/baselines/") + name + ".png";
}

/// Compare `img` with tests/data/baselines/<name>.png. On a mismatch or a missing baseline the
/// image (and a difference image) go to baselineOutputDir() and the reason to `why`.
/// GF_UPDATE_BASELINES=1 writes `img` as the new baseline instead (look at it before
/// committing).
inline bool matchesBaseline(const QImage& img, const QString& name, QString* why,
                            int tol = kPixelTolerance, double maxShare = kMaxDifferingShare) {
    const QString path = baselinePath(name);
    if (qEnvironmentVariableIntValue("GF_UPDATE_BASELINES") == 1) {
        QDir().mkpath(QFileInfo(path).path());
        if (!img.save(path, "PNG")) {
            *why = "cannot write " + path;
            return false;
        }
        return true;
    }
    const QString out = baselineOutputDir() + "/" + name;
    const QImage base(path);
    if (base.isNull()) {
        img.save(out + ".png", "PNG");
        *why = QStringLiteral("no baseline %1; the render is in %2.png (GF_UPDATE_BASELINES=1 "
                              "writes it as the baseline)")
                   .arg(path, out);
        return false;
    }
    QImage diff;
    const ImageDiff d = compareImages(img, base, tol, &diff);
    if (!d.sizeMismatch && d.share() <= maxShare)
        return true;
    img.save(out + ".png", "PNG");
    if (!diff.isNull())
        diff.save(out + "-diff.png", "PNG");
    *why = d.sizeMismatch
               ? QStringLiteral("%1: size %2x%3, baseline %4x%5; the render is in %6.png")
                     .arg(name)
                     .arg(img.width())
                     .arg(img.height())
                     .arg(base.width())
                     .arg(base.height())
                     .arg(out)
               : QStringLiteral("%1: %2 of %3 pixels (%4 %) differ by more than %5 (largest %6); "
                                "the render is in %7.png, the differences in %7-diff.png")
                     .arg(name)
                     .arg(d.differing)
                     .arg(d.total)
                     .arg(100.0 * d.share(), 0, 'f', 2)
                     .arg(tol)
                     .arg(d.largest)
                     .arg(out);
    return false;
}

} // namespace gftest
