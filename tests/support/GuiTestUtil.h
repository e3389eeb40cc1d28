// Shared steps of the GUI tests (tests/gui): wait for the controller to publish a result, click a
// candidate's row in the candidate table. Header-only; include after QtTest.
#pragma once

#include "ui/CandidateTable.h"
#include "ui/Controller.h"
#include "ui/MainWindow.h"
#include "ui/Scene3D.h"

#include <QApplication>
#include <QTableView>
#include <QtTest>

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

} // namespace gftest
