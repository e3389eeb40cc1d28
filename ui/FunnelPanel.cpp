#include "ui/FunnelPanel.h"

#include "ui/Scene3D.h"

#include <QHeaderView>
#include <QLabel>
#include <QPainter>
#include <QTableWidget>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

namespace gf::ui {

QString candidateCountText(const SelectionResult& sel) {
    long long pruned = 0;
    for (const GraspCandidate& c : sel.candidates)
        pruned += c.status == "pruned" ? 1 : 0;
    const QString all = QObject::tr("%1 candidates").arg(sel.candidates.size());
    return pruned == 0 ? all : QObject::tr("%1, %2 pruned").arg(all).arg(pruned);
}

Histogram::Histogram(QWidget* parent) : QWidget(parent) {
    setObjectName("histogram");
    setMinimumHeight(110);
}

void Histogram::setValues(std::vector<double> values, const QString& title) {
    values_.clear();
    for (double v : values)
        if (std::isfinite(v))
            values_.push_back(v);
    title_ = title;
    const int nb = 24;
    bins_.assign(nb, 0);
    if (!values_.empty()) {
        lo_ = *std::min_element(values_.begin(), values_.end());
        hi_ = *std::max_element(values_.begin(), values_.end());
        if (hi_ - lo_ < 1e-12) {
            lo_ -= 0.5;
            hi_ += 0.5;
        }
        for (double v : values_) {
            const int b = std::clamp(int((v - lo_) / (hi_ - lo_) * nb), 0, nb - 1);
            ++bins_[std::size_t(b)];
        }
    }
    update();
}

QString Histogram::caption() const {
    return values_.empty() ? tr("%1: no candidates").arg(title_)
                           : tr("%1 over %2 candidates").arg(title_).arg(values_.size());
}

void Histogram::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing, false);
    p.fillRect(rect(), palette().base());
    const QRect area = rect().adjusted(40, 18, -10, -22);
    p.setPen(palette().text().color());
    p.drawText(QRect(0, 0, width(), 16), Qt::AlignCenter, caption());
    if (values_.empty())
        return;
    const int maxCount = std::max(1, *std::max_element(bins_.begin(), bins_.end()));
    const double bw = double(area.width()) / double(bins_.size());
    for (std::size_t i = 0; i < bins_.size(); ++i) {
        const int h = int(std::lround(double(bins_[i]) / maxCount * area.height()));
        const QRectF bar(area.left() + i * bw + 1, area.bottom() - h, bw - 2, h);
        p.fillRect(bar, QColor(70, 130, 200));
    }
    p.setPen(palette().text().color());
    p.drawLine(area.bottomLeft(), area.bottomRight());
    p.drawLine(area.bottomLeft(), area.topLeft());
    p.drawText(QRect(0, area.top() - 6, 36, 14), Qt::AlignRight, QString::number(maxCount));
    p.drawText(QRect(0, area.bottom() - 8, 36, 14), Qt::AlignRight, "0");
    p.drawText(QRect(area.left() - 20, area.bottom() + 4, 80, 16), Qt::AlignLeft,
               QString::number(lo_, 'g', 3));
    p.drawText(QRect(area.right() - 70, area.bottom() + 4, 80, 16), Qt::AlignRight,
               QString::number(hi_, 'g', 3));
}

FunnelPanel::FunnelPanel(QWidget* parent) : QWidget(parent) {
    auto* l = new QVBoxLayout(this);
    l->setContentsMargins(4, 4, 4, 4);
    header_ = new QLabel(tr("No object"));
    header_->setObjectName("funnelKept");
    header_->setWordWrap(true);
    l->addWidget(header_);
    table_ = new QTableWidget(0, 4);
    table_->setObjectName("funnelTable");
    table_->setHorizontalHeaderLabels({tr("Filter"), tr("In"), tr("Out"), tr("Time (ms)")});
    table_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
    for (int c = 1; c < 4; ++c) // the numbers as wide as they are: the filter names get the rest
        table_->horizontalHeader()->setSectionResizeMode(c, QHeaderView::ResizeToContents);
    table_->verticalHeader()->hide();
    table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    table_->setSelectionMode(QAbstractItemView::NoSelection);
    table_->setMaximumHeight(170);
    l->addWidget(table_);
    histogram_ = new Histogram;
    l->addWidget(histogram_, 1);
}

QString FunnelPanel::headerText() const {
    return header_->text();
}

void FunnelPanel::setSelection(std::shared_ptr<const SelectionResult> sel,
                               const std::string& metric, const QString& objectName) {
    if (!sel) {
        kept_ = -1;
        header_->setText(tr("%1: not computed").arg(objectName));
        table_->setRowCount(0);
        histogram_->setValues({}, QString::fromStdString(metric));
        return;
    }
    kept_ = int(sel->candidates.size());
    header_->setText(
        tr("<b>%1</b> (%2): %3, %4 passed every filter%5, selection %6 ms")
            .arg(objectName, QString::fromStdString(sel->gripper), candidateCountText(*sel))
            .arg(sel->survivedBeforeCap)
            .arg(sel->earlyStopped ? tr(" (early stop)") : QString())
            .arg(sel->seconds * 1000, 0, 'f', 1));
    table_->setRowCount(int(sel->funnel.size()));
    for (int i = 0; i < int(sel->funnel.size()); ++i) {
        const FilterStats& f = sel->funnel[std::size_t(i)];
        auto* name = new QTableWidgetItem(QString::fromStdString(f.name));
        name->setToolTip(QString::fromStdString(f.description));
        table_->setItem(i, 0, name);
        auto num = [](double v, int prec = 0) {
            auto* it = new QTableWidgetItem(QString::number(v, 'f', prec));
            it->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
            return it;
        };
        table_->setItem(i, 1, num(double(f.in)));
        table_->setItem(i, 2, num(double(f.out)));
        table_->setItem(i, 3, num(f.seconds * 1000, 2));
    }
    table_->resizeRowsToContents();
    std::vector<double> v;
    for (const auto& c : sel->candidates)
        v.push_back(candidateValue(c, metric));
    histogram_->setValues(std::move(v), QString::fromStdString(metric.empty() ? "width" : metric));
}

} // namespace gf::ui
