// "Prune where…" (docs/DATASET.md, "Review"): a rule typed in a line, checked as it is typed
// (the parse error with its column, or how many kept candidates it would prune in this object
// and in all), with the matches of the current object sent out for the 3D view to highlight
// before anything changes. Apply makes it one undo step.
#pragma once

#include "core/dataset/ReviewRule.h"

#include <QDialog>

#include <functional>
#include <string>
#include <vector>

class QLabel;
class QLineEdit;
class QCheckBox;
class QDialogButtonBox;

namespace gf::ui {

class PruneWhereDialog : public QDialog {
    Q_OBJECT
public:
    /// `count(rule, allObjects)` returns the candidate ids of the current object the rule
    /// matches among the kept ones, and (through `total`) how many in every object.
    using Counter = std::function<std::vector<long long>(const ReviewRule&, long long& total)>;
    PruneWhereDialog(std::vector<RuleField> fields, Counter count, bool datasetWide,
                     QWidget* parent = nullptr);

    QLineEdit* ruleEdit() const { return edit_; }
    QLabel* countLabel() const { return count_; }
    /// Apply to every object of the dataset (else the current object only).
    bool allObjects() const;
    /// The rule as last parsed (valid only while accepted() would be enabled).
    const ReviewRule& rule() const { return rule_; }
    bool valid() const { return valid_; }

signals:
    /// The current object's candidates the typed rule would prune (empty when it does not parse).
    void previewChanged(std::vector<long long> ids);

private:
    void update();

    std::vector<RuleField> fields_;
    Counter count_fn_;
    QLineEdit* edit_;
    QLabel* count_;
    QCheckBox* all_ = nullptr;
    QDialogButtonBox* buttons_;
    ReviewRule rule_;
    bool valid_ = false;
};

} // namespace gf::ui
