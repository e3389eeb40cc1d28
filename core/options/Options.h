// String-keyed access to the options declared in Options.def: validation, JSON load/save, the
// documented default config, and the JSON schema. The GUI builds its forms from optionTable().
#pragma once

#include "core/options/Config.h"
#include "core/options/Stage.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace gf {

enum class OptionKind { Number, Integer, Bool, Enum, List };

struct OptionSpec {
    std::string key; ///< dotted JSON key, e.g. "gripper.parallel_jaw.max_width"
    OptionKind kind;
    nlohmann::json defaultValue;
    double min = 0, max = 0; ///< Number / Integer only
    std::string unit;
    std::string description;
    std::vector<std::string> choices; ///< Enum / List only
    std::string group;                ///< dotted key of the enclosing group
    StageMask stages = 0;             ///< the pipeline stages that read it first (Options.def)
    std::function<nlohmann::json(const Config&)> get;
    std::function<void(Config&, const nlohmann::json&)> set; ///< value must be validated
};

struct OptionGroup {
    std::string key;   ///< e.g. "gripper.parallel_jaw"
    std::string title; ///< e.g. "Parallel-jaw gripper"
};

const std::vector<OptionSpec>& optionTable();
const std::vector<OptionGroup>& optionGroups();
/// nullptr when the key is not an option.
const OptionSpec* findOption(const std::string& key);
/// Accept one more value of the enum option `key`: the layer that owns the option's values adds
/// those it learns at run time (the gripper registry adds each registerGripper() name to
/// gripper.type). From then on validation, the schema, the documented config and the GUI forms
/// list it. Idempotent. Call it before configs are read on other threads (the table is not
/// locked for readers). Throws ConfigError for an unknown key or an option that is no enum.
void addOptionChoice(const std::string& key, const std::string& choice);

/// Validate one value for an option; throws ConfigError naming the key, what was expected and
/// (numbers) the range.
void validateOption(const OptionSpec& spec, const nlohmann::json& value);

/// Nested JSON of every option ({"gripper": {"parallel_jaw": {"max_width": 0.07, ...}}}).
nlohmann::json configToJson(const Config& cfg);
/// `cfg` with every derived default replaced by the value it stands for: camera.cx / camera.cy
/// -1 -> width / 2, height / 2; physics.friction -1 -> the gripper's friction coefficient. The
/// dataset records this config, and configHash() hashes it, so a dataset's config fed back as a
/// config file resumes the same run.
Config resolvedConfig(const Config& cfg);

/// Builds a config from layers applied in order over a base (a config file, a preset, single
/// key=value assignments) and reports every problem of every layer at once: syntax errors with
/// file:line:column; unknown keys, wrong values, keys set twice in one file (also as a dotted and
/// a nested key) and groups given twice with file:line; cross-field checks with the line of the
/// key that set them. Hostile input (deep nesting, 1e400, huge strings, invalid UTF-8) is an
/// error, never a crash; messages quote at most ~100 characters of a value or key.
class ConfigLoader {
public:
    explicit ConfigLoader(const Config& base = Config());
    ~ConfigLoader();
    ConfigLoader(const ConfigLoader&) = delete;
    ConfigLoader& operator=(const ConfigLoader&) = delete;

    /// Config text (JSON with comments); `source` names it in messages (a file name).
    void addText(const std::string& text, const std::string& source);
    /// A config file; an unreadable file is one problem.
    void addFile(const std::filesystem::path& file);
    /// A nested (or dotted) JSON config without positions.
    void addJson(const nlohmann::json& j, const std::string& source);
    /// One "key=value" assignment (the command line's --set): the value is JSON ("0.05", "true",
    /// "[\"epsilon\"]") or, for enum and list options, plain text ("kinect",
    /// "epsilon,com_distance"). `source` names it in messages (e.g. "--set camera.fx=600").
    void addAssignment(const std::string& keyValue, const std::string& source);

    /// Problems so far (each "where: what"), cross-field checks not yet included.
    const std::vector<std::string>& problems() const;
    /// The config after every layer and the cross-field checks; throws ConfigError listing every
    /// problem ("job.json: 3 errors:" and one "job.json:LINE: ..." per line) when there is any.
    Config finish() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Apply a (possibly partial) nested config over `base`. Dotted keys at any level are accepted
/// too ({"gripper.parallel_jaw.max_width": 0.05}). Unknown keys are errors naming the closest
/// valid key. Cross-field checks (min <= max) run at the end. `source` prefixes messages.
Config configFromJson(const nlohmann::json& j, const Config& base = Config(),
                      const std::string& source = "config");
/// Parse a config file (JSON; // and /* */ comments allowed). Errors give file:line.
Config loadConfigFile(const std::filesystem::path& file);
/// Parse config text; `source` names it in errors.
Config parseConfigText(const std::string& text, const std::string& source);
/// The full default config as commented JSON that loadConfigFile() reads back.
std::string documentedConfig(const Config& cfg = Config());
/// JSON Schema (draft 2020-12) of the config file.
nlohmann::json configSchema();
/// Markdown table of all keys (for README).
std::string configMarkdownTable();
/// Cross-field checks (ranges that depend on each other, settings that would make the output
/// meaningless); throws ConfigError listing every violation.
void checkConsistency(const Config& cfg, const std::string& source = "config");
/// Stable hash of a config subset (the dotted key prefixes given; all when empty) of the
/// resolved config, for caching and resume.
std::string configHash(const Config& cfg, const std::vector<std::string>& prefixes = {});
/// Hash of every option that feeds `stage`: the options tagged with it or with any stage
/// upstream of it (Stage.h), resolved. ObjectSession keys each cached stage with it. An option
/// without a valid stage tag counts as feeding every stage.
std::string configHash(const Config& cfg, Stage stage);
/// The options configHash(cfg, stage) covers, in declaration order.
const std::vector<const OptionSpec*>& stageOptions(Stage stage);

/// Levenshtein distance (for "did you mean").
std::size_t editDistance(const std::string& a, const std::string& b);

} // namespace gf
