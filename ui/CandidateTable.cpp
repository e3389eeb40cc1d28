#include "ui/CandidateTable.h"

#include "core/metrics/Metric.h"
#include "ui/Scene3D.h"
#include "ui/WheelGuard.h"

#include <QCheckBox>
#include <QColor>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFont>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QItemSelectionModel>
#include <QLabel>
#include <QTableView>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <limits>

namespace gf::ui {

void CandidateModel::setData(std::shared_ptr<const SelectionResult> sel,
                             std::vector<int> visibleViews) {
    beginResetModel();
    sel_ = std::move(sel);
    visible_ = std::move(visibleViews);
    // The gripper says which columns describe its grasps (the jaw's width and mode; none for a
    // cup or three fingers).
    columns_ = {"id"};
    gripper_ = sel_ ? findGripper(sel_->gripper) : nullptr;
    gripperColumns_ = gripper_ ? gripper_->columns() : std::vector<CandidateColumn>{};
    for (const CandidateColumn& c : gripperColumns_)
        columns_.push_back(c.name);
    if (sel_) {
        // Metric columns in registry (catalogue) order, those present on the candidates.
        for (const auto& m : metricRegistry()) {
            const std::string n = m->info().name;
            bool present = false;
            for (const auto& c : sel_->candidates)
                if (c.metrics.count(n)) {
                    present = true;
                    break;
                }
            if (present)
                columns_.push_back(n);
        }
    }
    columns_.push_back("views");
    endResetModel();
}

void CandidateModel::setVisibleViews(std::vector<int> visibleViews) {
    visible_ = std::move(visibleViews);
    const int col = int(columns_.size()) - 1;
    if (rowCount() > 0)
        emit dataChanged(index(0, col), index(rowCount() - 1, col));
}

int CandidateModel::rowCount(const QModelIndex& parent) const {
    return parent.isValid() || !sel_ ? 0 : int(sel_->candidates.size());
}

int CandidateModel::columnCount(const QModelIndex& parent) const {
    return parent.isValid() ? 0 : int(columns_.size());
}

double CandidateModel::value(int row, int column) const {
    const GraspCandidate& c = sel_->candidates[std::size_t(row)];
    const std::string& name = columns_[std::size_t(column)];
    if (name == "id")
        return c.id;
    if (name == "views")
        return std::size_t(row) < visible_.size() ? visible_[std::size_t(row)]
                                                  : std::numeric_limits<double>::quiet_NaN();
    if (gripperColumn(name))
        return gripper_->columnValue(c, name);
    return candidateValue(c, name);
}

const CandidateColumn* CandidateModel::gripperColumn(const std::string& name) const {
    for (const CandidateColumn& c : gripperColumns_)
        if (c.name == name)
            return &c;
    return nullptr;
}

bool CandidateModel::textColumn(const std::string& name) const {
    const CandidateColumn* c = gripperColumn(name);
    return c && c->text;
}

QVariant CandidateModel::data(const QModelIndex& index, int role) const {
    if (!sel_ || !index.isValid())
        return {};
    const int r = index.row(), col = index.column();
    const std::string& name = columns_[std::size_t(col)];
    const GraspCandidate& c = sel_->candidates[std::size_t(r)];
    if (role == Qt::DisplayRole) {
        if (textColumn(name))
            return QString::fromStdString(gripper_->columnText(c, name));
        const double v = value(r, col);
        if (!std::isfinite(v))
            return name == "views" ? QStringLiteral("…") : QStringLiteral("–");
        if (name == "id")
            return QString::number(qlonglong(c.id));
        if (name == "views")
            return int(v);
        return QString::number(v, 'g', 4);
    }
    if (role == Qt::UserRole) { // sort key
        if (textColumn(name))
            return QString::fromStdString(gripper_->columnText(c, name));
        const double v = value(r, col);
        return std::isfinite(v) ? QVariant(v) : QVariant(-std::numeric_limits<double>::infinity());
    }
    if (role == Qt::TextAlignmentRole && !textColumn(name))
        return int(Qt::AlignRight | Qt::AlignVCenter);
    // A pruned candidate keeps its row, struck out and greyed (docs/DATASET.md, "Review").
    if (role == Qt::FontRole && c.status == "pruned") {
        QFont f;
        f.setStrikeOut(true);
        return f;
    }
    if (role == Qt::ForegroundRole && c.status == "pruned")
        return QColor(150, 150, 150);
    return {};
}

QVariant CandidateModel::headerData(int section, Qt::Orientation o, int role) const {
    if (o != Qt::Horizontal || section < 0 || section >= int(columns_.size()))
        return {};
    const std::string& name = columns_[std::size_t(section)];
    const CandidateColumn* gc = gripperColumn(name);
    if (role == Qt::DisplayRole)
        return QString::fromStdString(gc ? gc->header : name);
    if (role == Qt::ToolTipRole) {
        if (gc)
            return QString::fromStdString(gc->tooltip);
        if (const Metric* m = findMetric(name))
            return QString::fromStdString(m->info().definition);
        if (name == "views")
            return QStringLiteral("Number of rendered views in which the grasp is visible");
    }
    return {};
}

int CandidateModel::rowOfId(CandidateId id) const {
    if (!sel_)
        return -1;
    for (std::size_t i = 0; i < sel_->candidates.size(); ++i)
        if (sel_->candidates[i].id == id)
            return int(i);
    return -1;
}

CandidateId CandidateModel::idOfRow(int row) const {
    return sel_ && row >= 0 && row < rowCount() ? sel_->candidates[std::size_t(row)].id : -1;
}

void RangeFilterProxy::setRange(int column, double lo, double hi, bool enabled) {
    column_ = column;
    lo_ = lo;
    hi_ = hi;
    enabled_ = enabled;
    invalidateFilter();
}

bool RangeFilterProxy::filterAcceptsRow(int row, const QModelIndex&) const {
    if (!enabled_ || column_ < 0)
        return true;
    auto* m = static_cast<CandidateModel*>(sourceModel());
    if (column_ >= m->columnCount())
        return true;
    const double v = m->value(row, column_);
    return std::isfinite(v) && v >= lo_ && v <= hi_;
}

CandidateTable::CandidateTable(QWidget* parent) : QWidget(parent) {
    auto* l = new QVBoxLayout(this);
    l->setContentsMargins(4, 4, 4, 4);
    // The filter on two rows (column, then range), so that the panel fits a narrow dock.
    auto* f = new QHBoxLayout;
    enabled_ = new QCheckBox(tr("Filter"));
    enabled_->setObjectName("filterEnabled");
    column_ = new QComboBox;
    column_->setObjectName("filterColumn");
    column_->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
    column_->setMinimumContentsLength(12);
    lo_ = new QDoubleSpinBox;
    hi_ = new QDoubleSpinBox;
    for (auto* s : {lo_, hi_}) {
        s->setDecimals(4);
        s->setRange(-1e6, 1e6);
        s->setSingleStep(0.05);
    }
    lo_->setObjectName("filterMin");
    hi_->setObjectName("filterMax");
    hi_->setValue(1.0);
    for (QWidget* w : std::initializer_list<QWidget*>{column_, lo_, hi_})
        guardWheel(w);
    f->addWidget(enabled_);
    f->addWidget(column_, 1);
    l->addLayout(f);
    auto* range = new QHBoxLayout;
    range->addWidget(new QLabel(tr("from")));
    range->addWidget(lo_, 1);
    range->addWidget(new QLabel(tr("to")));
    range->addWidget(hi_, 1);
    l->addLayout(range);
    count_ = new QLabel;
    count_->setObjectName("candidateCount");
    l->addWidget(count_);

    model_ = new CandidateModel(this);
    proxy_ = new RangeFilterProxy(this);
    proxy_->setSourceModel(model_);
    proxy_->setSortRole(Qt::UserRole);
    view_ = new QTableView;
    view_->setObjectName("candidateTable");
    view_->setModel(proxy_);
    view_->setSortingEnabled(true);
    view_->setSelectionBehavior(QAbstractItemView::SelectRows);
    // Several rows at once (Shift / Ctrl), for pruning or keeping them together.
    view_->setSelectionMode(QAbstractItemView::ExtendedSelection);
    view_->setAlternatingRowColors(true);
    view_->verticalHeader()->hide();
    view_->verticalHeader()->setDefaultSectionSize(20);
    view_->horizontalHeader()->setStretchLastSection(true);
    // Column widths from the first rows only: sizing by all 1000 rows took up to 140 ms of the
    // GUI thread on every new result.
    view_->horizontalHeader()->setResizeContentsPrecision(40);
    view_->verticalHeader()->setResizeContentsPrecision(40);
    view_->sortByColumn(0, Qt::AscendingOrder);
    l->addWidget(view_, 1);

    connect(view_->selectionModel(), &QItemSelectionModel::currentRowChanged, this,
            [this](const QModelIndex& cur) {
                if (syncing_ || !cur.isValid())
                    return;
                emit candidateSelected(model_->idOfRow(proxy_->mapToSource(cur).row()));
            });
    auto apply = [this] { applyFilter(); };
    connect(enabled_, &QCheckBox::toggled, this, apply);
    connect(column_, &QComboBox::currentIndexChanged, this, [this] {
        filterName_ = column_->currentData().toString();
        applyFilter();
    });
    connect(lo_, &QDoubleSpinBox::valueChanged, this, apply);
    connect(hi_, &QDoubleSpinBox::valueChanged, this, apply);
    updateFilterColumns();
}

void CandidateTable::updateFilterColumns() {
    // The user's column stays chosen even when this result does not have it (yet): it is listed
    // as waiting, and the filter applies again when a result brings the column back.
    const QSignalBlocker b(column_);
    column_->clear();
    bool present = false;
    for (const auto& c : model_->columns())
        if (c != "id" && !model_->textColumn(c)) {
            const QString name = QString::fromStdString(c);
            column_->addItem(name, name);
            present = present || name == filterName_;
        }
    if (!filterName_.isEmpty() && !present)
        column_->addItem(tr("%1 (not computed yet)").arg(filterName_), filterName_);
    if (filterName_.isEmpty() && column_->count() > 0)
        filterName_ = column_->itemData(0).toString();
    column_->setCurrentIndex(std::max(0, column_->findData(filterName_)));
}

void CandidateTable::applyFilter() {
    int col = -1;
    const std::string name = filterName_.toStdString();
    for (std::size_t i = 0; i < model_->columns().size(); ++i)
        if (model_->columns()[i] == name)
            col = int(i);
    proxy_->setRange(col, lo_->value(), hi_->value(), enabled_->isChecked());
    if (filterPending())
        count_->setText(tr("%1 of %2 candidates shown (the filter on %3 applies once it is "
                           "computed)")
                            .arg(proxy_->rowCount())
                            .arg(model_->rowCount())
                            .arg(filterName_));
    else
        count_->setText(
            tr("%1 of %2 candidates shown").arg(proxy_->rowCount()).arg(model_->rowCount()));
    emit shownChanged();
}

bool CandidateTable::filterPending() const {
    return enabled_->isChecked() && !filterName_.isEmpty() && !proxy_->filtering() &&
           model_->rowCount() > 0;
}

std::optional<std::vector<CandidateId>> CandidateTable::shownIds() const {
    if (!proxy_->filtering())
        return std::nullopt;
    std::vector<CandidateId> ids;
    ids.reserve(std::size_t(proxy_->rowCount()));
    for (int r = 0; r < proxy_->rowCount(); ++r)
        ids.push_back(model_->idOfRow(proxy_->mapToSource(proxy_->index(r, 0)).row()));
    return ids;
}

void CandidateTable::setFilter(const QString& name, double lo, double hi, bool enabled) {
    const QSignalBlocker b1(column_), b2(lo_), b3(hi_), b4(enabled_);
    filterName_ = name;
    updateFilterColumns();
    lo_->setValue(lo);
    hi_->setValue(hi);
    enabled_->setChecked(enabled);
    applyFilter();
}

void CandidateTable::setData(std::shared_ptr<const SelectionResult> sel,
                             std::vector<int> visibleViews) {
    syncing_ = true;
    model_->setData(std::move(sel), std::move(visibleViews));
    syncing_ = false;
    updateFilterColumns();
    applyFilter();
    view_->resizeColumnsToContents();
}

void CandidateTable::setVisibleViews(std::vector<int> visibleViews) {
    model_->setVisibleViews(std::move(visibleViews));
}

void CandidateTable::selectCandidate(CandidateId id) {
    syncing_ = true;
    const int row = model_->rowOfId(id);
    const QModelIndex p = row >= 0 ? proxy_->mapFromSource(model_->index(row, 0)) : QModelIndex();
    QItemSelectionModel* sm = view_->selectionModel();
    if (p.isValid() && sm->currentIndex().row() == p.row() && sm->isRowSelected(p.row(), {})) {
        // Already current (the table itself chose it): keep a multi-row selection.
    } else if (p.isValid()) {
        sm->setCurrentIndex(p, QItemSelectionModel::ClearAndSelect | QItemSelectionModel::Rows);
        view_->scrollTo(p);
    } else {
        view_->selectionModel()->clearSelection();
    }
    syncing_ = false;
}

CandidateId CandidateTable::selectedCandidate() const {
    const QModelIndex cur = view_->selectionModel()->currentIndex();
    if (!cur.isValid() || !view_->selectionModel()->isRowSelected(cur.row(), {}))
        return -1;
    return model_->idOfRow(proxy_->mapToSource(cur).row());
}

int CandidateTable::shownRows() const {
    return proxy_->rowCount();
}

void CandidateTable::selectCandidates(const std::vector<long long>& ids) {
    syncing_ = true;
    QItemSelection sel;
    QModelIndex first;
    for (long long id : ids) {
        const int row = model_->rowOfId(CandidateId(id));
        const QModelIndex p =
            row >= 0 ? proxy_->mapFromSource(model_->index(row, 0)) : QModelIndex();
        if (!p.isValid())
            continue;
        sel.select(p, p);
        if (!first.isValid())
            first = p;
    }
    view_->selectionModel()->clearSelection();
    if (first.isValid()) {
        view_->selectionModel()->setCurrentIndex(first, QItemSelectionModel::NoUpdate);
        view_->selectionModel()->select(sel,
                                        QItemSelectionModel::Select | QItemSelectionModel::Rows);
        view_->scrollTo(first);
    }
    syncing_ = false;
}

std::vector<long long> CandidateTable::selectedCandidates() const {
    std::vector<long long> ids;
    for (const QModelIndex& i : view_->selectionModel()->selectedRows())
        ids.push_back((long long)model_->idOfRow(proxy_->mapToSource(i).row()));
    std::sort(ids.begin(), ids.end());
    return ids;
}

CandidateId CandidateTable::neighbourCandidate(int delta) const {
    const int n = proxy_->rowCount();
    if (n == 0)
        return -1;
    const QModelIndex cur = view_->selectionModel()->currentIndex();
    const int row = cur.isValid() ? std::clamp(cur.row() + delta, 0, n - 1) : 0;
    return model_->idOfRow(proxy_->mapToSource(proxy_->index(row, 0)).row());
}

} // namespace gf::ui
