// The candidate table: id, the gripper's own columns (Gripper::columns(), e.g. the parallel jaw's
// width and mode), each metric, visible-in-N-views; sortable by any column
// (QSortFilterProxyModel) and filtered by a metric range. The filter is
// the user's choice of column and range: it keeps its column across recomputes, also while a
// result arrives without that column (the filtered candidates come before their metrics); it
// then waits and shows every row until the values are there. The shown candidates are offered
// to the 3D view and the depth view (shownIds, shownChanged).
#pragma once

#include "core/grasp/Candidate.h"
#include "core/grippers/Gripper.h"

#include <QAbstractTableModel>
#include <QSortFilterProxyModel>
#include <QWidget>

#include <memory>
#include <optional>
#include <string>
#include <vector>

class QTableView;
class QComboBox;
class QDoubleSpinBox;
class QCheckBox;
class QLabel;

namespace gf::ui {

class CandidateModel : public QAbstractTableModel {
    Q_OBJECT
public:
    using QAbstractTableModel::QAbstractTableModel;
    void setData(std::shared_ptr<const SelectionResult> sel, std::vector<int> visibleViews);
    void setVisibleViews(std::vector<int> visibleViews);
    int rowCount(const QModelIndex& = {}) const override;
    int columnCount(const QModelIndex& = {}) const override;
    QVariant data(const QModelIndex& index, int role) const override;
    QVariant headerData(int section, Qt::Orientation o, int role) const override;
    /// Column names: "id", the gripper's columns (e.g. "width", "mode"), metrics..., "views".
    const std::vector<std::string>& columns() const { return columns_; }
    int rowOfId(CandidateId id) const;
    CandidateId idOfRow(int row) const;
    double value(int row, int column) const;
    /// Whether column `name` is shown as text (a gripper's text column, e.g. the jaw's mode).
    bool textColumn(const std::string& name) const;

private:
    std::shared_ptr<const SelectionResult> sel_;
    std::vector<int> visible_;
    std::vector<std::string> columns_;
    const Gripper* gripper_ = nullptr; ///< the selection's gripper (null when unregistered)
    std::vector<CandidateColumn> gripperColumns_;
    const CandidateColumn* gripperColumn(const std::string& name) const;
};

class RangeFilterProxy : public QSortFilterProxyModel {
    Q_OBJECT
public:
    using QSortFilterProxyModel::QSortFilterProxyModel;
    void setRange(int column, double lo, double hi, bool enabled);
    bool filtering() const { return enabled_ && column_ >= 0; }

protected:
    bool filterAcceptsRow(int row, const QModelIndex& parent) const override;

private:
    int column_ = -1;
    double lo_ = 0, hi_ = 0;
    bool enabled_ = false;
};

class CandidateTable : public QWidget {
    Q_OBJECT
public:
    explicit CandidateTable(QWidget* parent = nullptr);
    void setData(std::shared_ptr<const SelectionResult> sel, std::vector<int> visibleViews);
    void setVisibleViews(std::vector<int> visibleViews);
    /// Select the row of candidate `id` (no candidateSelected signal); -1 clears.
    void selectCandidate(CandidateId id);
    CandidateId selectedCandidate() const;
    /// Select the rows of these candidates (those shown), the first one current; no
    /// candidateSelected signal.
    void selectCandidates(const std::vector<long long>& ids);
    /// Ids of every selected row (several with Shift / Ctrl), sorted.
    std::vector<long long> selectedCandidates() const;
    /// The id `delta` rows after the current one in the shown (sorted, filtered) order, clamped
    /// to the first and last row; the first row when none is current; -1 when none is shown.
    CandidateId neighbourCandidate(int delta) const;
    QTableView* view() const { return view_; }
    CandidateModel* model() const { return model_; }
    RangeFilterProxy* proxy() const { return proxy_; }
    /// Filter rows to metric column `name` in [lo, hi].
    void setFilter(const QString& name, double lo, double hi, bool enabled);
    int shownRows() const;
    /// The column the filter is on (also while the current result lacks it).
    QString filterColumn() const { return filterName_; }
    /// True while the filter is on and its column is not in the current result.
    bool filterPending() const;
    /// Ids of the rows the filter lets through; nullopt when every row is shown.
    std::optional<std::vector<CandidateId>> shownIds() const;

signals:
    void candidateSelected(CandidateId id);
    /// The set of shown candidates changed (filter edited, or new data).
    void shownChanged();

private:
    void updateFilterColumns();
    void applyFilter();

    CandidateModel* model_;
    RangeFilterProxy* proxy_;
    QTableView* view_;
    QComboBox* column_;
    QDoubleSpinBox *lo_, *hi_;
    QCheckBox* enabled_;
    QLabel* count_;
    QString filterName_; ///< the user's filter column
    bool syncing_ = false;
};

} // namespace gf::ui
