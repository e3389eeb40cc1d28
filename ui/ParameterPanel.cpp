#include "ui/ParameterPanel.h"

#include "core/common/Error.h"
#include "core/options/Options.h"
#include "ui/WheelGuard.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QScrollArea>
#include <QSpinBox>
#include <QToolBox>
#include <QVBoxLayout>

#include <climits>
#include <cmath>

// The presets are compiled into the static graspforge_ui library; a static library's resource
// initializer is dropped by the linker unless referenced, so register it explicitly (global
// namespace, as Q_INIT_RESOURCE requires).
static void initPresetResources() {
    Q_INIT_RESOURCE(resources);
}

namespace gf::ui {

namespace {

std::string topGroup(const std::string& key) {
    return key.substr(0, key.find('.'));
}

QString groupTitle(const std::string& key) {
    for (const auto& g : optionGroups())
        if (g.key == key)
            return QString::fromStdString(g.title);
    return QString::fromStdString(key);
}

QString tooltipOf(const OptionSpec& s) {
    QString t = QStringLiteral("<b>%1</b><br>%2")
                    .arg(QString::fromStdString(s.key),
                         QString::fromStdString(s.description).toHtmlEscaped());
    if (s.kind == OptionKind::Number || s.kind == OptionKind::Integer)
        t += QStringLiteral("<br>range [%1, %2] %3")
                 .arg(s.min)
                 .arg(s.max)
                 .arg(QString::fromStdString(s.unit));
    t += QStringLiteral("<br>default: %1").arg(QString::fromStdString(s.defaultValue.dump()));
    return t;
}

/// Decimals that show the default and the minimum step of a real option.
int decimalsFor(const OptionSpec& s) {
    double v = std::abs(s.defaultValue.get<double>());
    if (v == 0)
        v = std::max(std::abs(s.min), 1e-3);
    int d = 2;
    while (d < 8 && std::abs(v * std::pow(10.0, d) - std::round(v * std::pow(10.0, d))) > 1e-6)
        ++d;
    return std::max(d, v < 1 ? 3 : 2);
}

} // namespace

ParameterPanel::ParameterPanel(const Config& cfg, QWidget* parent) : QWidget(parent), cfg_(cfg) {
    initPresetResources();
    auto* outer = new QVBoxLayout(this);
    outer->setContentsMargins(4, 4, 4, 4);

    auto* top = new QHBoxLayout;
    top->addWidget(new QLabel(tr("Preset:")));
    presets_ = new QComboBox;
    presets_->setObjectName("presets");
    // Long preset names must not widen the panel (and the window): the list shows them whole.
    presets_->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
    presets_->setMinimumContentsLength(12);
    presets_->setToolTip(
        tr("Gripper presets (resources/presets/*.json) applied over the current config"));
    presets_->addItem(tr("(choose a gripper preset)"));
    for (const QString& f : QDir(":/presets").entryList({"*.json"}, QDir::Files, QDir::Name)) {
        QFile file(":/presets/" + f);
        if (!file.open(QIODevice::ReadOnly))
            continue;
        try {
            const auto j = nlohmann::json::parse(file.readAll().toStdString());
            // A preset is a config file whose "$name" titles it (the loader skips "$" keys).
            const QString name = QString::fromStdString(j.at("$name").get<std::string>());
            presetConfigs_[name] = j;
            presetOrder_ << name;
        } catch (const std::exception&) {
        }
    }
    // "Paper (default)" first.
    presetOrder_.sort();
    for (int i = 0; i < presetOrder_.size(); ++i)
        if (presetOrder_[i].startsWith("Paper"))
            presetOrder_.move(i, 0);
    presets_->addItems(presetOrder_);
    connect(presets_, &QComboBox::activated, this, [this](int i) {
        if (i > 0)
            applyPreset(presets_->itemText(i));
        presets_->setCurrentIndex(0);
    });
    top->addWidget(presets_, 1);
    auto* resetAll = new QPushButton(tr("Reset all"));
    resetAll->setObjectName("resetAll");
    resetAll->setToolTip(tr("Reset every parameter to its default"));
    connect(resetAll, &QPushButton::clicked, this, [this] { resetGroup(""); });
    top->addWidget(resetAll);
    outer->addLayout(top);

    pages_ = new QToolBox;
    outer->addWidget(pages_, 1);
    status_ = new QLabel;
    status_->setWordWrap(true);
    status_->setStyleSheet("color: #c0392b;");
    status_->hide();
    outer->addWidget(status_);

    // One page per top-level group, options in table order; a heading per nested group.
    std::vector<std::string> tops;
    for (const auto& s : optionTable()) {
        const std::string t = topGroup(s.key);
        if (std::find(tops.begin(), tops.end(), t) == tops.end())
            tops.push_back(t);
    }
    for (const std::string& t : tops) {
        auto* page = new QWidget;
        auto* form = new QFormLayout(page);
        form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
        form->setLabelAlignment(Qt::AlignRight);
        std::string lastGroup = t;
        for (const auto& s : optionTable()) {
            if (topGroup(s.key) != t)
                continue;
            // "gripper.<name>" sections belong to one gripper each.
            const std::string gripper = s.group.rfind("gripper.", 0) == 0
                                            ? s.group.substr(8, s.group.find('.', 8) - 8)
                                            : std::string();
            if (s.group != lastGroup && s.group != t) {
                auto* h = new QLabel("<b>" + groupTitle(s.group) + "</b>");
                h->setContentsMargins(0, 8, 0, 2);
                form->addRow(h);
                if (!gripper.empty())
                    gripperRows_[gripper].emplace_back(form, h);
            }
            lastGroup = s.group;
            QWidget* ed = makeEditor(s);
            const std::string leaf = s.key.substr(s.key.rfind('.') + 1);
            auto* label = new QLabel(QString::fromStdString(leaf));
            label->setToolTip(tooltipOf(s));
            form->addRow(label, ed);
            if (!gripper.empty())
                gripperRows_[gripper].emplace_back(form, ed);
        }
        auto* reset = new QPushButton(tr("Reset %1 to defaults").arg(groupTitle(t).toLower()));
        reset->setObjectName(QString::fromStdString("reset:" + t));
        connect(reset, &QPushButton::clicked, this, [this, t] { resetGroup(t); });
        form->addRow(reset);
        auto* scroll = new QScrollArea;
        scroll->setWidgetResizable(true);
        scroll->setFrameShape(QFrame::NoFrame);
        scroll->setWidget(page);
        pages_->addItem(scroll, groupTitle(t));
    }
    // The gripper page first opens: it is what people tune most.
    for (int i = 0; i < pages_->count(); ++i)
        if (pages_->itemText(i) == groupTitle("gripper"))
            pages_->setCurrentIndex(i);
    refresh();
}

QWidget* ParameterPanel::makeEditor(const OptionSpec& spec) {
    const QString name = QString::fromStdString("opt:" + spec.key);
    const QString tip = tooltipOf(spec);
    const OptionSpec* sp = &spec; // the table is static
    QWidget* w = nullptr;
    switch (spec.kind) {
    case OptionKind::Number: {
        auto* e = new QDoubleSpinBox;
        e->setDecimals(decimalsFor(spec));
        e->setRange(spec.min, spec.max);
        const double d = std::abs(spec.defaultValue.get<double>());
        e->setSingleStep(d > 0 ? std::pow(10.0, std::floor(std::log10(d)) - 1) * 5 : 0.001);
        if (spec.unit == "deg")
            e->setSingleStep(1.0);
        if (!spec.unit.empty())
            e->setSuffix(" " + QString::fromStdString(spec.unit));
        e->setKeyboardTracking(false);
        e->setAccelerated(true);
        connect(e, &QDoubleSpinBox::valueChanged, this,
                [this, sp](double v) { edited(*sp, nlohmann::json(v)); });
        w = e;
        break;
    }
    case OptionKind::Integer: {
        auto* e = new QSpinBox;
        e->setRange(int(std::max<double>(spec.min, INT_MIN)),
                    int(std::min<double>(spec.max, INT_MAX)));
        if (!spec.unit.empty())
            e->setSuffix(" " + QString::fromStdString(spec.unit));
        e->setKeyboardTracking(false);
        e->setAccelerated(true);
        connect(e, &QSpinBox::valueChanged, this,
                [this, sp](int v) { edited(*sp, nlohmann::json(v)); });
        w = e;
        break;
    }
    case OptionKind::Bool: {
        auto* e = new QCheckBox;
        connect(e, &QCheckBox::toggled, this,
                [this, sp](bool v) { edited(*sp, nlohmann::json(v)); });
        w = e;
        break;
    }
    case OptionKind::Enum: {
        auto* e = new QComboBox;
        for (const auto& c : spec.choices)
            e->addItem(QString::fromStdString(c));
        connect(e, &QComboBox::currentTextChanged, this,
                [this, sp](const QString& v) { edited(*sp, nlohmann::json(v.toStdString())); });
        w = e;
        break;
    }
    case OptionKind::List: {
        auto* e = new QListWidget;
        for (const auto& c : spec.choices) {
            auto* it = new QListWidgetItem(QString::fromStdString(c), e);
            it->setFlags(Qt::ItemIsUserCheckable | Qt::ItemIsEnabled);
            it->setCheckState(Qt::Unchecked);
        }
        e->setMaximumHeight(int(spec.choices.size()) * 20 + 8);
        connect(e, &QListWidget::itemChanged, this, [this, sp, e] {
            nlohmann::json v = nlohmann::json::array();
            for (int i = 0; i < e->count(); ++i)
                if (e->item(i)->checkState() == Qt::Checked)
                    v.push_back(e->item(i)->text().toStdString());
            edited(*sp, v);
        });
        w = e;
        break;
    }
    }
    w->setObjectName(name);
    w->setToolTip(tip);
    guardWheel(w);
    editors_[spec.key] = w;
    return w;
}

void ParameterPanel::refresh() {
    refreshing_ = true;
    for (const auto& s : optionTable()) {
        QWidget* w = editors_[s.key];
        const nlohmann::json v = s.get(cfg_);
        const QSignalBlocker block(w);
        switch (s.kind) {
        case OptionKind::Number:
            static_cast<QDoubleSpinBox*>(w)->setValue(v.get<double>());
            break;
        case OptionKind::Integer:
            static_cast<QSpinBox*>(w)->setValue(
                int(std::clamp<double>(v.get<double>(), INT_MIN, INT_MAX)));
            break;
        case OptionKind::Bool:
            static_cast<QCheckBox*>(w)->setChecked(v.get<bool>());
            break;
        case OptionKind::Enum:
            static_cast<QComboBox*>(w)->setCurrentText(
                QString::fromStdString(v.get<std::string>()));
            break;
        case OptionKind::List: {
            auto* l = static_cast<QListWidget*>(w);
            for (int i = 0; i < l->count(); ++i) {
                const std::string c = l->item(i)->text().toStdString();
                bool on = false;
                for (const auto& x : v)
                    on = on || x.get<std::string>() == c;
                l->item(i)->setCheckState(on ? Qt::Checked : Qt::Unchecked);
            }
            break;
        }
        }
    }
    refreshing_ = false;
    showGripperSection();
}

void ParameterPanel::showGripperSection() {
    shownGripper_ = cfg_.gripper.type;
    for (const auto& [gripper, rows] : gripperRows_)
        for (const auto& [form, w] : rows)
            form->setRowVisible(w, gripper == shownGripper_);
}

void ParameterPanel::setConfig(const Config& cfg) {
    cfg_ = cfg;
    refresh();
    status_->hide();
}

void ParameterPanel::edited(const OptionSpec& spec, const nlohmann::json& value) {
    if (refreshing_)
        return;
    try {
        validateOption(spec, value);
        Config next = cfg_;
        spec.set(next, value);
        checkConsistency(next, "parameter panel");
        cfg_ = next;
        status_->hide();
        if (cfg_.gripper.type != shownGripper_)
            showGripperSection();
        emit configEdited(cfg_);
    } catch (const Error& e) {
        // Keep the previous valid config; say why the value was not applied.
        status_->setText(QString::fromStdString(e.what()));
        status_->show();
        emit message(QString::fromStdString(e.what()));
    }
}

void ParameterPanel::resetGroup(const std::string& prefix) {
    const Config defaults;
    for (const auto& s : optionTable())
        if (prefix.empty() || s.key.rfind(prefix + ".", 0) == 0)
            s.set(cfg_, s.get(defaults));
    refresh();
    status_->hide();
    emit configEdited(cfg_);
}

QStringList ParameterPanel::presetNames() const {
    return presetOrder_;
}

bool ParameterPanel::applyPreset(const QString& name) {
    auto it = presetConfigs_.find(name);
    if (it == presetConfigs_.end())
        return false;
    try {
        cfg_ = configFromJson(it->second, cfg_, "preset " + name.toStdString());
    } catch (const Error& e) {
        emit message(QString::fromStdString(e.what()));
        return false;
    }
    refresh();
    emit configEdited(cfg_);
    emit message(tr("Applied preset %1").arg(name));
    return true;
}

} // namespace gf::ui
