#include "core/options/Options.h"

#include "core/common/Error.h"
#include "core/common/Sha256.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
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

const Tables& tables() {
    static const Tables t = [] {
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

bool isGroup(const std::string& key) {
    for (const auto& g : tables().groups)
        if (g.key == key)
            return true;
    return false;
}

std::string closest(const std::string& key, const std::vector<std::string>& candidates) {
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
    return best;
}

std::string describeValue(const json& v) {
    std::string s = v.dump();
    if (s.size() > 60)
        s = s.substr(0, 57) + "...";
    return s;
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

using Locator = std::function<std::string(const std::string& key)>;

[[noreturn]] void fail(const Locator& where, const std::string& key, const std::string& msg) {
    throw ConfigError(where(key) + ": " + msg);
}

void validateAt(const OptionSpec& spec, const json& v, const Locator& where) {
    const std::string q = "\"" + spec.key + "\"";
    switch (spec.kind) {
    case OptionKind::Number:
    case OptionKind::Integer: {
        if (!v.is_number())
            fail(where, spec.key,
                 q + " must be " + (spec.kind == OptionKind::Integer ? "an integer" : "a number") +
                     ", got " + describeValue(v));
        const double d = v.get<double>();
        if (!std::isfinite(d))
            fail(where, spec.key, q + " must be finite");
        if (spec.kind == OptionKind::Integer && !v.is_number_integer() && d != std::floor(d))
            fail(where, spec.key, q + " must be an integer, got " + describeValue(v));
        if (d < spec.min || d > spec.max)
            fail(where, spec.key,
                 q + " = " + describeValue(v) + " is out of range [" + fmtNumber(spec.min) + ", " +
                     fmtNumber(spec.max) + "]" + (spec.unit.empty() ? "" : " " + spec.unit));
        break;
    }
    case OptionKind::Bool:
        if (!v.is_boolean())
            fail(where, spec.key, q + " must be true or false, got " + describeValue(v));
        break;
    case OptionKind::Enum: {
        if (!v.is_string())
            fail(where, spec.key,
                 q + " must be one of " + joinChoices(spec.choices) + ", got " + describeValue(v));
        const auto s = v.get<std::string>();
        if (std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end())
            fail(where, spec.key,
                 q + " must be one of " + joinChoices(spec.choices) + ", got \"" + s +
                     "\" (did you mean \"" + closest(s, spec.choices) + "\"?)");
        break;
    }
    case OptionKind::List: {
        if (!v.is_array())
            fail(where, spec.key,
                 q + " must be a list of " + joinChoices(spec.choices) + ", got " +
                     describeValue(v));
        std::vector<std::string> seen;
        for (const auto& e : v) {
            if (!e.is_string())
                fail(where, spec.key, q + " entries must be strings, got " + describeValue(e));
            const auto s = e.get<std::string>();
            if (std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end())
                fail(where, spec.key,
                     q + ": unknown entry \"" + s + "\" (did you mean \"" +
                         closest(s, spec.choices) + "\"?); valid: " + joinChoices(spec.choices));
            if (std::find(seen.begin(), seen.end(), s) != seen.end())
                fail(where, spec.key, q + ": entry \"" + s + "\" is listed twice");
            seen.push_back(s);
        }
        break;
    }
    }
}

void applyJson(const json& j, const std::string& prefix, Config& cfg, const Locator& where) {
    if (!j.is_object())
        fail(where, prefix,
             (prefix.empty() ? std::string("the config") : "\"" + prefix + "\"") +
                 " must be a JSON object, got " + describeValue(j));
    for (auto it = j.begin(); it != j.end(); ++it) {
        const std::string& k = it.key();
        if (!k.empty() && (k[0] == '$' || k.rfind("//", 0) == 0))
            continue; // "$schema", "$comment" and "//" notes are allowed anywhere
        const std::string full = prefix.empty() ? k : prefix + "." + k;
        if (const OptionSpec* spec = findOption(full)) {
            validateAt(*spec, it.value(), where);
            spec->set(cfg, it.value());
        } else if (isGroup(full)) {
            applyJson(it.value(), full, cfg, where);
        } else {
            std::vector<std::string> keys;
            for (const auto& o : optionTable())
                keys.push_back(o.key);
            for (const auto& g : optionGroups())
                keys.push_back(g.key);
            fail(where, full,
                 "unknown key \"" + full + "\"; did you mean \"" + closest(full, keys) + "\"?");
        }
    }
}

/// Line of a dotted key in the config text: finds each quoted component in turn.
int lineOfKey(const std::string& text, const std::string& key) {
    std::size_t pos = 0;
    std::size_t start = 0;
    bool found = false;
    while (start <= key.size()) {
        std::size_t dot = key.find('.', start);
        if (dot == std::string::npos)
            dot = key.size();
        std::string comp(1, '"');
        comp.append(key, start, dot - start);
        comp.push_back('"');
        const std::size_t p = text.find(comp, pos);
        if (p != std::string::npos) {
            pos = p + comp.size();
            found = true;
        }
        start = dot + 1;
    }
    if (!found)
        return 0;
    return 1 + int(std::count(text.begin(), text.begin() + std::ptrdiff_t(pos), '\n'));
}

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
    validateAt(spec, value, [](const std::string&) { return std::string("config"); });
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

Config configFromJson(const json& j, const Config& base, const std::string& source) {
    Config cfg = base;
    applyJson(j, "", cfg, [&](const std::string&) { return source; });
    checkConsistency(cfg, source);
    return cfg;
}

Config parseConfigText(const std::string& text, const std::string& source) {
    json j;
    try {
        j = json::parse(text, nullptr, true, /*ignore_comments=*/true);
    } catch (const json::parse_error& e) {
        // Convert the byte offset to line:column so the user can jump to it.
        const std::size_t off = std::min<std::size_t>(e.byte, text.size());
        const std::size_t upto = off > 0 ? off - 1 : 0;
        const int line =
            1 + int(std::count(text.begin(), text.begin() + std::ptrdiff_t(upto), '\n'));
        const std::size_t ls = text.rfind('\n', upto == 0 ? 0 : upto - 1);
        const std::size_t col = ls == std::string::npos ? upto + 1 : upto - ls;
        std::string what = e.what();
        const auto p = what.find("syntax error");
        if (p != std::string::npos)
            what = what.substr(p);
        throw ConfigError(source + ":" + std::to_string(line) + ":" + std::to_string(col) +
                          ": invalid JSON: " + what);
    }
    Config cfg;
    applyJson(j, "", cfg, [&](const std::string& key) {
        const int line = key.empty() ? 0 : lineOfKey(text, key);
        return line > 0 ? source + ":" + std::to_string(line) : source;
    });
    checkConsistency(cfg, source);
    return cfg;
}

Config loadConfigFile(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw ConfigError(file.string() + ": cannot open config file");
    std::ostringstream ss;
    ss << in.rdbuf();
    return parseConfigText(ss.str(), file.string());
}

void checkConsistency(const Config& cfg, const std::string& source) {
    auto need = [&](bool ok, const std::string& msg) {
        if (!ok)
            throw ConfigError(source + ": " + msg);
    };
    const auto& pj = cfg.gripper.parallel_jaw;
    need(pj.min_width <= pj.max_width,
         "\"gripper.parallel_jaw.min_width\" (" + fmtNumber(pj.min_width) +
             ") must not exceed \"gripper.parallel_jaw.max_width\" (" + fmtNumber(pj.max_width) +
             ")");
    need(!pj.modes.empty(), "\"gripper.parallel_jaw.modes\" must name at least one mode");
    need(cfg.render.radius_min <= cfg.render.radius_max,
         "\"render.radius_min\" (" + fmtNumber(cfg.render.radius_min) +
             ") must not exceed \"render.radius_max\" (" + fmtNumber(cfg.render.radius_max) + ")");
    need(cfg.camera.near < cfg.camera.far, "\"camera.near\" (" + fmtNumber(cfg.camera.near) +
                                               ") must be less than \"camera.far\" (" +
                                               fmtNumber(cfg.camera.far) + ")");
    need(cfg.export_.png || cfg.export_.exr,
         "at least one of \"export.png\" and \"export.exr\" must be true");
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

std::string configHash(const Config& cfg, const std::vector<std::string>& prefixes) {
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

std::string configHash(const Config& cfg, Stage stage) {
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
