// The selection funnel of the current object (each filter: candidates in, out, time) and a
// histogram of the chosen metric over the kept candidates (QPainter; no Qt Charts).
#pragma once

#include "core/grasp/Candidate.h"

#include <QWidget>

#include <memory>
#include <string>
#include <vector>

class QLabel;
class QTableWidget;

namespace gf::ui {

/// "1000 candidates", or with some pruned by the review "1000 candidates, 12 pruned": the count
/// the funnel, the object list and the status bar show (every candidate, whatever its status).
QString candidateCountText(const SelectionResult& sel);

class Histogram : public QWidget {
    Q_OBJECT
public:
    explicit Histogram(QWidget* parent = nullptr);
    void setValues(std::vector<double> values, const QString& title);
    const std::vector<int>& bins() const { return bins_; }
    /// The line drawn above the bars.
    QString caption() const;
    QSize sizeHint() const override { return {320, 150}; }

protected:
    void paintEvent(QPaintEvent*) override;

private:
    std::vector<double> values_;
    std::vector<int> bins_;
    double lo_ = 0, hi_ = 1;
    QString title_;
};

class FunnelPanel : public QWidget {
    Q_OBJECT
public:
    explicit FunnelPanel(QWidget* parent = nullptr);
    void setSelection(std::shared_ptr<const SelectionResult> sel, const std::string& metric,
                      const QString& objectName);
    /// The candidate count currently displayed, pruned ones included (-1 when nothing is shown).
    int keptShown() const { return kept_; }
    QString headerText() const;
    const Histogram* histogram() const { return histogram_; }

private:
    QLabel* header_;
    QTableWidget* table_;
    Histogram* histogram_;
    int kept_ = -1;
};

} // namespace gf::ui
