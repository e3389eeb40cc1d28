#include "core/options/Options.h"

#include "core/common/Error.h"
#include "core/common/Sha256.h"
#include "internal/JsonText.h"
#include "internal/OptionsInternal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <type_traits>

namespace gf {

using nlohmann::json;

namespace detail {
std::vector<std::string> splitList(const char* commaSeparated) {
    std::vector<std::string> out;
    std::string cur;
    for (const char* p = commaSeparated; *p; ++p) {
        if (*p == ',') {
            if (!cur.empty())
                out.push_back(cur);
            cur.clear();
        } else if (*p != ' ') {
            cur += *p;
        }
    }
    if (!cur.empty())
        out.push_back(cur);
    return out;
}
} // namespace detail

using detail::fmtNumber;
using detail::joinChoices;

namespace {

/// "export_.png" -> "export.png": member paths may carry a trailing underscore per component.
std::string keyFromPath(const char* path) {
    std::string out;
    for (const char* p = path; *p; ++p) {
        if (*p == '_' && (p[1] == '.' || p[1] == '\0'))
            continue;
        if (*p != ' ')
            out += *p;
    }
    return out;
}

template <class T> constexpr OptionKind numberKind() {
    return std::is_integral_v<T> ? OptionKind::Integer : OptionKind::Number;
}

/// "select|evaluate" -> the stage bits; 0 when empty or when a name is not a stage (the option
/// then counts as feeding every stage, and tests/core/options/test_stage_tags.cpp fails).
StageMask stageMaskOf(const char* names) {
    StageMask m = 0;
    std::string cur;
    for (const char* p = names;; ++p) {
        if (*p == '|' || *p == '\0') {
            Stage s{};
            if (!parseStage(cur, s))
                return 0;
            m |= stageBit(s);
            cur.clear();
            if (!*p)
                break;
        } else if (*p != ' ') {
            cur += *p;
        }
    }
    return m;
}

struct Tables {
    std::vector<OptionSpec> options;
    std::vector<OptionGroup> groups;
};

// Mutable only through addOptionChoice (run-time choices of enum options such as gripper.type).
Tables& tables() {
    static Tables t = [] {
        Tables t;
        std::vector<std::string> stack;
        auto group = [&stack] { return stack.empty() ? std::string() : stack.back(); };
#define GF_GROUP_BEGIN(path, member, title)                                                        \
    t.groups.push_back({keyFromPath(#path), title});                                               \
    stack.push_back(keyFromPath(#path));
#define GF_GROUP_END(member) stack.pop_back();
#define GF_NUM(path, member, stage, type, def, lo, hi, unit, desc)                                 \
    t.options.push_back(OptionSpec{keyFromPath(#path),                                             \
                                   numberKind<type>(),                                             \
                                   json(static_cast<type>(def)),                                   \
                                   double(lo),                                                     \
                                   double(hi),                                                     \
                                   unit,                                                           \
                                   desc,                                                           \
                                   {},                                                             \
                                   group(),                                                        \
                                   stageMaskOf(#stage),                                            \
                                   [](const Config& c) { return json(c.path); },                   \
                                   [](Config& c, const json& v) { c.path = v.get<type>(); }});
#define GF_BOOL(path, member, stage, def, desc)                                                    \
    t.options.push_back(OptionSpec{keyFromPath(#path),                                             \
                                   OptionKind::Bool,                                               \
                                   json(bool(def)),                                                \
                                   0,                                                              \
                                   0,                                                              \
                                   "",                                                             \
                                   desc,                                                           \
                                   {},                                                             \
                                   group(),                                                        \
                                   stageMaskOf(#stage),                                            \
                                   [](const Config& c) { return json(c.path); },                   \
                                   [](Config& c, const json& v) { c.path = v.get<bool>(); }});
#define GF_ENUM(path, member, stage, def, choices, desc)                                           \
    t.options.push_back(                                                                           \
        OptionSpec{keyFromPath(#path), OptionKind::Enum, json(std::string(def)), 0, 0, "", desc,   \
                   splitChoices(choices), group(), stageMaskOf(#stage),                            \
                   [](const Config& c) { return json(c.path); },                                   \
                   [](Config& c, const json& v) { c.path = v.get<std::string>(); }});
#define GF_LIST(path, member, stage, def, choices, desc)                                           \
    t.options.push_back(                                                                           \
        OptionSpec{keyFromPath(#path), OptionKind::List, json(detail::splitList(def)), 0, 0, "",   \
                   desc, splitChoices(choices), group(), stageMaskOf(#stage),                      \
                   [](const Config& c) { return json(c.path); },                                   \
                   [](Config& c, const json& v) { c.path = v.get<std::vector<std::string>>(); }});
        auto splitChoices = [](const char* s) {
            std::vector<std::string> out;
            std::string cur;
            for (const char* p = s;; ++p) {
                if (*p == '|' || *p == '\0') {
                    out.push_back(cur);
                    cur.clear();
                    if (!*p)
                        break;
                } else {
                    cur += *p;
                }
            }
            return out;
        };
#include "core/options/Options.def"
#undef GF_GROUP_BEGIN
#undef GF_GROUP_END
#undef GF_NUM
#undef GF_BOOL
#undef GF_ENUM
#undef GF_LIST
        return t;
    }();
    return t;
}

} // namespace

namespace detail {

const OptionGroup* findGroup(const std::string& key) {
    for (const auto& g : tables().groups)
        if (g.key == key)
            return &g;
    return nullptr;
}

const std::vector<std::string>& allKeys() {
    static const std::vector<std::string> keys = [] {
        std::vector<std::string> k;
        for (const auto& o : tables().options)
            k.push_back(o.key);
        for (const auto& g : tables().groups)
            k.push_back(g.key);
        return k;
    }();
    return keys;
}

std::string closest(const std::string& key, const std::vector<std::string>& candidates) {
    std::size_t longest = 0;
    for (const auto& c : candidates)
        longest = std::max(longest, c.size());
    if (key.size() > 2 * longest + 8)
        return {}; // nothing is close to it; the distances alone would cost seconds
    std::string best;
    std::size_t bestD = std::numeric_limits<std::size_t>::max();
    // Compare against full keys and against the last component, so that a misspelled leaf in the
    // right group and a right leaf in the wrong group both find their match.
    const auto leaf = [](const std::string& k) {
        const auto p = k.rfind('.');
        return p == std::string::npos ? k : k.substr(p + 1);
    };
    for (const auto& c : candidates) {
        const std::size_t d = std::min(editDistance(key, c), editDistance(leaf(key), leaf(c)) + 2);
        if (d < bestD) {
            bestD = d;
            best = c;
        }
    }
    // A suggestion that shares little with the key ("a" -> "camera.fx") misleads more than none.
    return bestD <= std::max<std::size_t>(2, key.size() / 3) ? best : std::string();
}

namespace {
void describeInto(const json& v, int depth, std::string& out) {
    if (out.size() > 100)
        return;
    if (v.is_string()) {
        out += jsontext::quote(v.get_ref<const std::string&>(), 60);
    } else if (v.is_array() || v.is_object()) {
        const bool obj = v.is_object();
        out += obj ? '{' : '[';
        if (depth >= 3 && !v.empty()) {
            out += "...";
        } else {
            bool first = true;
            for (auto it = v.begin(); it != v.end(); ++it) {
                if (out.size() > 100) {
                    out += ", ...";
                    break;
                }
                if (!first)
                    out += ", ";
                first = false;
                if (obj)
                    out += jsontext::quote(it.key(), 40) + ": ";
                describeInto(*it, depth + 1, out);
            }
        }
        out += obj ? '}' : ']';
    } else if (v.is_number_float() && !std::isfinite(v.get<double>())) {
        out += v.get<double>() > 0 ? "1e400" : "-1e400"; // what a too-large number parsed to
    } else {
        out += v.dump(); // numbers, booleans, null: short and always valid
    }
}
} // namespace

std::string describeJson(const json& v) {
    std::string out;
    describeInto(v, 0, out);
    return out;
}

std::string joinChoices(const std::vector<std::string>& c) {
    std::string out;
    for (std::size_t i = 0; i < c.size(); ++i)
        out += (i ? ", " : "") + c[i];
    return out;
}

std::string fmtNumber(double v) {
    std::ostringstream ss;
    ss << std::setprecision(12) << v;
    return ss.str();
}

std::string checkValue(const OptionSpec& spec, const json& v, const std::string& shown) {
    const std::string q = "\"" + spec.key + "\"";
    const auto didYouMean = [&](const std::string& s) {
        const std::string c = closest(s, spec.choices);
        return c.empty() ? std::string() : " (did you mean \"" + c + "\"?)";
    };
    switch (spec.kind) {
    case OptionKind::Number:
    case OptionKind::Integer: {
        const char* what = spec.kind == OptionKind::Integer ? "an integer" : "a number";
        if (!v.is_number())
            return q + " must be " + what + ", got " + shown;
        const double d = v.get<double>();
        if (spec.kind == OptionKind::Integer && v.is_number_float() && std::isfinite(d) &&
            d != std::floor(d))
            return q + " must be an integer, got " + shown;
        if (!std::isfinite(d) || d < spec.min || d > spec.max)
            return q + " = " + shown + " is out of range [" + fmtNumber(spec.min) + ", " +
                   fmtNumber(spec.max) + "]" + (spec.unit.empty() ? "" : " " + spec.unit);
        return {};
    }
    case OptionKind::Bool:
        return v.is_boolean() ? std::string() : q + " must be true or false, got " + shown;
    case OptionKind::Enum: {
        if (!v.is_string())
            return q + " must be one of " + joinChoices(spec.choices) + ", got " + shown;
        const auto& s = v.get_ref<const std::string&>();
        if (std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end())
            return q + " must be one of " + joinChoices(spec.choices) + ", got " +
                   jsontext::quote(s) + didYouMean(s);
        return {};
    }
    case OptionKind::List: {
        if (!v.is_array())
            return q + " must be a list of " + joinChoices(spec.choices) + ", got " + shown;
        std::vector<std::string> seen;
        for (const auto& e : v) {
            if (!e.is_string())
                return q + " entries must be strings, got " + describeJson(e);
            const auto& s = e.get_ref<const std::string&>();
            if (std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end())
                return q + ": unknown entry " + jsontext::quote(s) + didYouMean(s) +
                       "; valid: " + joinChoices(spec.choices);
            if (std::find(seen.begin(), seen.end(), s) != seen.end())
                return q + ": entry \"" + s + "\" is listed twice";
            seen.push_back(s);
        }
        return {};
    }
    }
    return {};
}

} // namespace detail

namespace {

void emitDocumented(std::ostringstream& out, const Config& cfg, const std::string& prefix,
                    int depth) {
    const std::string ind(std::size_t(2 * depth), ' ');
    struct Entry {
        bool group;
        std::string key;
    };
    std::vector<Entry> entries;
    for (const auto& g : optionGroups()) {
        if (g.key.rfind(prefix.empty() ? "" : prefix + ".", 0) != 0 || g.key == prefix)
            continue;
        const std::string rest = prefix.empty() ? g.key : g.key.substr(prefix.size() + 1);
        if (rest.find('.') == std::string::npos)
            entries.push_back({true, g.key});
    }
    std::vector<Entry> ordered;
    // Keep declaration order: options of this group, with subgroups where they first appear.
    for (const auto& o : optionTable()) {
        if (o.group == prefix) {
            ordered.push_back({false, o.key});
        } else {
            for (const auto& e : entries) {
                if (o.group.rfind(e.key, 0) == 0 &&
                    (o.group.size() == e.key.size() || o.group[e.key.size()] == '.')) {
                    const bool already =
                        std::any_of(ordered.begin(), ordered.end(),
                                    [&](const Entry& x) { return x.group && x.key == e.key; });
                    if (!already)
                        ordered.push_back(e);
                }
            }
        }
    }
    for (std::size_t i = 0; i < ordered.size(); ++i) {
        const Entry& e = ordered[i];
        const std::string name =
            prefix.empty() ? e.key : e.key.substr(prefix.size() + 1); // leaf within this level
        const char* comma = i + 1 < ordered.size() ? "," : "";
        if (e.group) {
            for (const auto& g : optionGroups())
                if (g.key == e.key)
                    out << ind << "// " << g.title << "\n";
            out << ind << "\"" << name << "\": {\n";
            emitDocumented(out, cfg, e.key, depth + 1);
            out << ind << "}" << comma << "\n";
        } else {
            const OptionSpec& s = *findOption(e.key);
            out << ind << "// " << s.description;
            if (s.kind == OptionKind::Number || s.kind == OptionKind::Integer)
                out << " [" << fmtNumber(s.min) << " .. " << fmtNumber(s.max) << "]";
            if (!s.unit.empty())
                out << " (" << s.unit << ")";
            if (!s.choices.empty())
                out << " {" << joinChoices(s.choices) << "}";
            out << "\n" << ind << "\"" << name << "\": " << s.get(cfg).dump() << comma << "\n";
        }
    }
}

json schemaFor(const OptionSpec& s) {
    json p;
    p["description"] = s.description;
    p["default"] = s.defaultValue;
    switch (s.kind) {
    case OptionKind::Number:
        p["type"] = "number";
        p["minimum"] = s.min;
        p["maximum"] = s.max;
        break;
    case OptionKind::Integer:
        p["type"] = "integer";
        p["minimum"] = s.min;
        p["maximum"] = s.max;
        break;
    case OptionKind::Bool:
        p["type"] = "boolean";
        break;
    case OptionKind::Enum:
        p["type"] = "string";
        p["enum"] = s.choices;
        break;
    case OptionKind::List:
        p["type"] = "array";
        p["uniqueItems"] = true;
        p["items"] = {{"type", "string"}, {"enum", s.choices}};
        break;
    }
    if (!s.unit.empty())
        p["x-unit"] = s.unit;
    return p;
}

} // namespace

void addOptionChoice(const std::string& key, const std::string& choice) {
    static std::mutex mutex;
    const std::lock_guard<std::mutex> lock(mutex);
    for (OptionSpec& o : tables().options) {
        if (o.key != key)
            continue;
        if (o.kind != OptionKind::Enum)
            throw ConfigError("addOptionChoice: " + key + " is not an enum option");
        if (std::find(o.choices.begin(), o.choices.end(), choice) == o.choices.end())
            o.choices.push_back(choice);
        return;
    }
    throw ConfigError("addOptionChoice: no option named " + key);
}

const std::vector<OptionSpec>& optionTable() {
    return tables().options;
}
const std::vector<OptionGroup>& optionGroups() {
    return tables().groups;
}

const OptionSpec* findOption(const std::string& key) {
    static const std::map<std::string, const OptionSpec*> index = [] {
        std::map<std::string, const OptionSpec*> m;
        for (const auto& o : optionTable())
            m[o.key] = &o;
        return m;
    }();
    const auto it = index.find(key);
    return it == index.end() ? nullptr : it->second;
}

void validateOption(const OptionSpec& spec, const json& value) {
    const std::string problem = detail::checkValue(spec, value, detail::describeJson(value));
    if (!problem.empty())
        throw ConfigError("config: " + problem);
}

json configToJson(const Config& cfg) {
    json j = json::object();
    for (const auto& o : optionTable()) {
        json* node = &j;
        std::size_t start = 0;
        for (;;) {
            const std::size_t dot = o.key.find('.', start);
            if (dot == std::string::npos) {
                (*node)[o.key.substr(start)] = o.get(cfg);
                break;
            }
            node = &(*node)[o.key.substr(start, dot - start)];
            start = dot + 1;
        }
    }
    return j;
}

Config resolvedConfig(const Config& cfg) {
    Config r = cfg;
    // Pixel (i, j) covers [i, i+1) x [j, j+1): the centre of a W-pixel row is at W/2
    // (CameraIntrinsics::fromConfig).
    if (r.camera.cx < 0)
        r.camera.cx = 0.5 * r.camera.width;
    if (r.camera.cy < 0)
        r.camera.cy = 0.5 * r.camera.height;
    // The trials' fingertip friction (trialFriction in core/physics/GraspTrial.cpp; a test keeps
    // the two in step): the gripper's own coefficient, 0.5 for a cup's lip.
    if (r.physics.friction < 0)
        r.physics.friction = r.gripper.type == "three_finger"   ? r.gripper.three_finger.friction
                             : r.gripper.type == "parallel_jaw" ? r.gripper.parallel_jaw.friction
                                                                : 0.5;
    return r;
}

std::string documentedConfig(const Config& cfg) {
    std::ostringstream out;
    out << "// GraspForge configuration. Every key is optional; omitted keys take the defaults\n"
           "// shown here. Lengths in metres, angles in degrees. Comments are allowed.\n{\n";
    emitDocumented(out, cfg, "", 1);
    out << "}\n";
    return out.str();
}

json configSchema() {
    json root = {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
                 {"title", "GraspForge configuration"},
                 {"type", "object"},
                 {"additionalProperties", false},
                 {"properties", json::object()}};
    root["properties"]["$schema"] = {{"type", "string"}};
    auto nodeFor = [&root](const std::string& groupKey) -> json& {
        json* node = &root;
        std::size_t start = 0;
        while (start < groupKey.size()) {
            std::size_t dot = groupKey.find('.', start);
            if (dot == std::string::npos)
                dot = groupKey.size();
            json& child = (*node)["properties"][groupKey.substr(start, dot - start)];
            if (child.is_null()) {
                child = {{"type", "object"},
                         {"additionalProperties", false},
                         {"properties", json::object()}};
                for (const auto& g : optionGroups())
                    if (g.key == groupKey.substr(0, dot))
                        child["title"] = g.title;
            }
            node = &child;
            start = dot + 1;
        }
        return *node;
    };
    for (const auto& o : optionTable()) {
        json& g = nodeFor(o.group);
        g["properties"][o.key.substr(o.group.empty() ? 0 : o.group.size() + 1)] = schemaFor(o);
    }
    return root;
}

std::string configMarkdownTable() {
    std::ostringstream out;
    out << "| key | type | default | range / choices | unit | description |\n"
           "|---|---|---|---|---|---|\n";
    for (const auto& o : optionTable()) {
        const char* type = o.kind == OptionKind::Number    ? "number"
                           : o.kind == OptionKind::Integer ? "integer"
                           : o.kind == OptionKind::Bool    ? "bool"
                           : o.kind == OptionKind::Enum    ? "enum"
                                                           : "list";
        std::string range;
        if (o.kind == OptionKind::Number || o.kind == OptionKind::Integer)
            range = fmtNumber(o.min) + " .. " + fmtNumber(o.max);
        else if (!o.choices.empty())
            range = joinChoices(o.choices);
        out << "| `" << o.key << "` | " << type << " | `" << o.defaultValue.dump() << "` | "
            << range << " | " << o.unit << " | " << o.description << " |\n";
    }
    return out.str();
}

std::string configHash(const Config& config, const std::vector<std::string>& prefixes) {
    const Config cfg = resolvedConfig(config);
    std::string canon;
    for (const auto& o : optionTable()) {
        bool take = prefixes.empty();
        for (const auto& p : prefixes)
            if (o.key.rfind(p, 0) == 0)
                take = true;
        if (take)
            canon += o.key + "=" + o.get(cfg).dump() + "\n";
    }
    return sha256Hex(canon).substr(0, 16);
}

const std::vector<const OptionSpec*>& stageOptions(Stage stage) {
    static const auto byStage = [] {
        std::array<std::vector<const OptionSpec*>, kStageCount> t;
        for (int s = 0; s < kStageCount; ++s)
            for (const auto& o : optionTable())
                if (o.stages == 0 || (o.stages & stageUpstream(Stage(s))))
                    t[std::size_t(s)].push_back(&o);
        return t;
    }();
    return byStage[std::size_t(stage)];
}

std::string configHash(const Config& config, Stage stage) {
    const Config cfg = resolvedConfig(config);
    std::string canon;
    for (const OptionSpec* o : stageOptions(stage))
        canon += o->key + "=" + o->get(cfg).dump() + "\n";
    return sha256Hex(canon).substr(0, 16);
}

std::size_t editDistance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j)
        prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j)
            cur[j] = std::min(
                {prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

} // namespace gf
