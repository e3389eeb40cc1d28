#include "ui/PruneWhereDialog.h"

#include <QCheckBox>
#include <QDialogButtonBox>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QVBoxLayout>

namespace gf::ui {

PruneWhereDialog::PruneWhereDialog(std::vector<RuleField> fields, Counter count, bool datasetWide,
                                   QWidget* parent)
    : QDialog(parent), fields_(std::move(fields)), count_fn_(std::move(count)) {
    setObjectName("pruneWhereDialog");
    setWindowTitle(tr("Prune where"));
    auto* l = new QVBoxLayout(this);
    QStringList names;
    for (const auto& f : fields_)
        names << QString::fromStdString(f.name);
    auto* help = new QLabel(tr("Prune the kept candidates a rule matches, e.g. "
                               "<tt>epsilon &lt; 0.002</tt> or <tt>simulated_success &lt; 0.5 or "
                               "width &gt; 0.065</tt> (and, or, not, parentheses).<br>Fields: %1")
                                .arg(names.join(", ")));
    help->setWordWrap(true);
    l->addWidget(help);
    edit_ = new QLineEdit;
    edit_->setObjectName("pruneRule");
    edit_->setPlaceholderText("epsilon < 0.002");
    l->addWidget(edit_);
    count_ = new QLabel;
    count_->setObjectName("pruneCount");
    count_->setWordWrap(true);
    l->addWidget(count_);
    if (datasetWide) {
        all_ = new QCheckBox(tr("In every object of the dataset"));
        all_->setObjectName("pruneAllObjects");
        all_->setChecked(true);
        l->addWidget(all_);
        connect(all_, &QCheckBox::toggled, this, &PruneWhereDialog::update);
    }
    buttons_ = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
    buttons_->button(QDialogButtonBox::Ok)->setText(tr("Prune"));
    l->addWidget(buttons_);
    connect(buttons_, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons_, &QDialogButtonBox::rejected, this, &QDialog::reject);
    connect(edit_, &QLineEdit::textChanged, this, &PruneWhereDialog::update);
    update();
}

bool PruneWhereDialog::allObjects() const {
    return all_ && all_->isChecked();
}

void PruneWhereDialog::update() {
    valid_ = false;
    QPushButton* ok = buttons_->button(QDialogButtonBox::Ok);
    if (edit_->text().trimmed().isEmpty()) {
        count_->setText(tr("Type a rule."));
        ok->setEnabled(false);
        emit previewChanged({});
        return;
    }
    try {
        rule_ = ReviewRule::parse(edit_->text().toStdString(), fields_);
    } catch (const RuleError& e) {
        count_->setText(QString::fromStdString(e.what()));
        count_->setStyleSheet("color: #b03020;");
        ok->setEnabled(false);
        emit previewChanged({});
        return;
    }
    valid_ = true;
    long long total = 0;
    const std::vector<long long> ids = count_fn_(rule_, total);
    count_->setStyleSheet({});
    if (all_)
        count_->setText(tr("Would prune %1 kept candidates in this object, %2 in every object "
                           "(highlighted in the 3D view).")
                            .arg(ids.size())
                            .arg(total));
    else
        count_->setText(
            tr("Would prune %1 kept candidates (highlighted in the 3D view).").arg(ids.size()));
    ok->setEnabled(allObjects() ? total > 0 : !ids.empty());
    emit previewChanged(ids);
}

} // namespace gf::ui
