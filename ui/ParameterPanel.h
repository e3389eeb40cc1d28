// The parameter panel, generated from the options table (core/options/Options.h): one page per
// top-level group, nested groups as headed sections, one editor per option (spin box with range,
// unit suffix and the description as tooltip; check box; combo box for enums; checkable list for
// lists), each named "opt:<dotted key>". Gripper presets and reset to default. Every edit is
// validated by the core and emitted as a whole new Config. A gripper's own section
// ("gripper.<name>.*") is shown only while gripper.type is that gripper. The mouse wheel changes
// a field only when it has focus; otherwise it scrolls the panel.
#pragma once

#include "core/options/Config.h"

#include <QWidget>

#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <utility>
#include <vector>

class QComboBox;
class QFormLayout;
class QToolBox;
class QLabel;

namespace gf {
struct OptionSpec;
}

namespace gf::ui {

class ParameterPanel : public QWidget {
    Q_OBJECT
public:
    explicit ParameterPanel(const Config& cfg, QWidget* parent = nullptr);

    const Config& config() const { return cfg_; }
    /// Show `cfg` in the editors (no configEdited signal).
    void setConfig(const Config& cfg);
    /// Preset names (from resources/presets/*.json), in menu order.
    QStringList presetNames() const;
    /// Apply a preset over the current config; false when unknown.
    bool applyPreset(const QString& name);
    /// The gripper whose section is shown (gripper.type).
    QString shownGripperSection() const { return QString::fromStdString(shownGripper_); }

signals:
    void configEdited(const gf::Config& cfg);
    void message(const QString& text);

private:
    QWidget* makeEditor(const OptionSpec& spec);
    void refresh();
    /// Show the section of gripper.type, hide the other grippers' sections.
    void showGripperSection();
    void edited(const OptionSpec& spec, const nlohmann::json& value);
    void resetGroup(const std::string& prefix);

    Config cfg_;
    QToolBox* pages_ = nullptr;
    QComboBox* presets_ = nullptr;
    QLabel* status_ = nullptr;
    std::map<std::string, QWidget*> editors_;
    /// Rows of each gripper's section (by gripper name): the form and a widget of each row.
    std::map<std::string, std::vector<std::pair<QFormLayout*, QWidget*>>> gripperRows_;
    std::string shownGripper_;
    std::map<QString, nlohmann::json> presetConfigs_;
    QStringList presetOrder_;
    bool refreshing_ = false;
};

} // namespace gf::ui
