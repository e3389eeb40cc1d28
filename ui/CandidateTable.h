// The candidate table: id, the gripper's own columns (Gripper::columns(), e.g. the parallel jaw's
// width and mode), each metric, visible-in-N-views;
// sortable by any column (QSortFilterProxyModel) and filtered by a metric range.
#pragma once

#include "core/grasp/Candidate.h"
#include "core/grippers/Gripper.h"

#include <QAbstractTableModel>
#include <QSortFilterProxyModel>
#include <QWidget>

#include <memory>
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
    QTableView* view() const { return view_; }
    CandidateModel* model() const { return model_; }
    RangeFilterProxy* proxy() const { return proxy_; }
    /// Filter rows to metric column `name` in [lo, hi].
    void setFilter(const QString& name, double lo, double hi, bool enabled);
    int shownRows() const;

signals:
    void candidateSelected(CandidateId id);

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
    bool syncing_ = false;
};

} // namespace gf::ui
