// Reading configs: layers (files, texts, JSON, --set assignments) applied in order, every problem
// of every layer collected with its file and line, cross-field checks at the end.
#include "core/common/Error.h"
#include "core/options/Options.h"
#include "internal/JsonText.h"
#include "internal/OptionsInternal.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <iomanip>
#include <map>
#include <sstream>
#include <type_traits>

namespace gf {

using nlohmann::json;

namespace {

/// Larger config files are refused (a config is a few kB; /dev/zero never ends).
constexpr std::size_t kMaxConfigBytes = 64u << 20;
/// At most this many problems are listed; the count says how many more there are.
constexpr std::size_t kMaxListed = 20;

struct Problem {
    std::string source; ///< the layer (file name, "--set ...")
    std::string where;  ///< "file:line" or "file:line:column" or the source alone
    std::string what;
};

std::string at(const std::string& source, int line) {
    return line > 0 ? source + ":" + std::to_string(line) : source;
}

/// A parsed value with positions.
struct NodeView {
    const jsontext::Node* node;
    const std::string* text;

    bool isObject() const { return node->kind == jsontext::Node::Kind::Object; }
    int line() const { return node->pos.line; }
    json value() const { return jsontext::toJson(*node); }
    std::string shown() const { return jsontext::excerpt(*text, node->begin, node->end); }
    template <class F> void forEachMember(F&& f) const {
        for (std::size_t k = 0; k < node->items.size(); ++k)
            f(node->keys[k].text, node->keys[k].pos.line, NodeView{&node->items[k], text});
    }
};

/// A JSON value without positions (configs built in code, the GUI's presets).
struct JsonView {
    const json* j;

    bool isObject() const { return j->is_object(); }
    int line() const { return 0; }
    json value() const { return *j; }
    std::string shown() const { return detail::describeJson(*j); }
    template <class F> void forEachMember(F&& f) const {
        for (auto it = j->begin(); it != j->end(); ++it)
            f(it.key(), 0, JsonView{&*it});
    }
};

std::string unknownKey(const std::string& key) {
    const std::string near = detail::closest(key, detail::allKeys());
    return "unknown key " + jsontext::quote(key) +
           (near.empty() ? "; graspforge --print-default-config lists every key"
                         : "; did you mean \"" + near + "\"?");
}

std::string twoLines(int a, int b) {
    if (a > 0 && b > 0)
        return " (lines " + std::to_string(a) + " and " + std::to_string(b) + ")";
    return "";
}

/// Round `v` to three significant digits, up or down, for a suggested limit.
std::string roundedSig(double v, bool up) {
    if (!(v > 0) || !std::isfinite(v))
        return detail::fmtNumber(v);
    const double scale = std::pow(10.0, std::floor(std::log10(v)) - 2);
    const double r = (up ? std::ceil(v / scale - 1e-9) : std::floor(v / scale + 1e-9)) * scale;
    std::ostringstream ss;
    ss << std::setprecision(3) << r;
    return ss.str();
}

} // namespace

struct ConfigLoader::Impl {
    Config cfg;
    std::vector<Problem> problems;
    /// key -> (source, where) of the layer that set it last
    std::map<std::string, std::pair<std::string, std::string>> setAt;
    std::string lastSource = "config";
    std::size_t unlisted = 0; ///< problems beyond kMaxListed: counted, their messages not built
    mutable std::vector<std::string> listed;

    /// One layer's bookkeeping: where each option and group appeared in it.
    struct Layer {
        std::string source;
        std::map<std::string, int> optionLine, groupLine;
    };

    /// `what` is a string or a callable making one; beyond kMaxListed problems it is not called
    /// (a file of a million unknown keys must not cost a million "did you mean" searches).
    template <class What>
    void problem(const std::string& source, const std::string& where, What&& what) {
        if (problems.size() >= kMaxListed) {
            ++unlisted;
            return;
        }
        if constexpr (std::is_invocable_v<What>)
            problems.push_back({source, where, what()});
        else
            problems.push_back({source, where, std::string(what)});
    }

    template <class View> void applyTop(const View& top, const std::string& source) {
        lastSource = source;
        if (!top.isObject()) {
            problem(source, at(source, top.line()),
                    "the config must be a JSON object ({ \"key\": value, ... }), got " +
                        top.shown());
            return;
        }
        // The layout presets had before they became config files: {"name": ..., "config": {...}}.
        bool oldPreset = false;
        top.forEachMember([&](const std::string& key, int, const View& value) {
            oldPreset = oldPreset || (key == "config" && value.isObject());
        });
        if (oldPreset) {
            problem(source, at(source, top.line()),
                    "a preset in the old {\"name\": ..., \"config\": {...}} layout; presets are "
                    "config files now: move the keys of \"config\" to the top level and \"name\" "
                    "to \"$name\"");
            return;
        }
        Layer layer{source, {}, {}};
        applyObject(top, "", layer);
    }

    template <class View>
    void applyObject(const View& obj, const std::string& prefix, Layer& layer) {
        obj.forEachMember([&](const std::string& key, int line, const View& value) {
            if (!key.empty() && (key[0] == '$' || key.rfind("//", 0) == 0))
                return; // "$schema", "$name", "$comment" and "//" notes are allowed anywhere
            const std::string full = prefix.empty() ? key : prefix + "." + key;
            const std::string where = at(layer.source, line);
            if (const OptionSpec* spec = findOption(full)) {
                if (const auto seen = layer.optionLine.find(full); seen != layer.optionLine.end()) {
                    problem(layer.source, where,
                            "\"" + full + "\" is set twice" + twoLines(seen->second, line) +
                                "; keep one (a dotted and a nested key name the same setting)");
                    return;
                }
                layer.optionLine[full] = line;
                const json v = value.value();
                const std::string bad = detail::checkValue(*spec, v, value.shown());
                if (!bad.empty()) {
                    problem(layer.source, where, bad);
                    return;
                }
                spec->set(cfg, v);
                setAt[full] = {layer.source, where};
            } else if (const OptionGroup* group = detail::findGroup(full)) {
                if (!value.isObject()) {
                    problem(layer.source, where,
                            "\"" + full + "\" must be a JSON object (the group \"" + group->title +
                                "\"), got " + value.shown());
                    return;
                }
                if (const auto seen = layer.groupLine.find(full); seen != layer.groupLine.end())
                    problem(layer.source, where,
                            "the group \"" + full + "\" appears twice" +
                                twoLines(seen->second, line) + "; merge them into one");
                else
                    layer.groupLine[full] = line;
                applyObject(value, full, layer);
            } else {
                problem(layer.source, where, [&] { return unknownKey(full); });
            }
        });
    }

    /// (source, where) of the first of `keys` that a layer set, else the last source.
    std::pair<std::string, std::string> whereOf(std::initializer_list<const char*> keys) const {
        for (const char* k : keys)
            if (const auto it = setAt.find(k); it != setAt.end())
                return it->second;
        return {lastSource, lastSource};
    }
};

namespace {

using Locate =
    std::function<std::pair<std::string, std::string>(std::initializer_list<const char*>)>;

/// Cross-field checks; `locate` gives (source, where) of a problem from the keys it involves.
std::vector<Problem> crossFieldProblems(const Config& cfg, const Locate& locate) {
    using detail::fmtNumber;
    std::vector<Problem> out;
    auto need = [&](bool ok, std::initializer_list<const char*> keys, const std::string& msg) {
        if (!ok) {
            const auto [source, where] = locate(keys);
            out.push_back({source, where, msg});
        }
    };
    const auto& pj = cfg.gripper.parallel_jaw;
    need(pj.min_width <= pj.max_width,
         {"gripper.parallel_jaw.min_width", "gripper.parallel_jaw.max_width"},
         "\"gripper.parallel_jaw.min_width\" (" + fmtNumber(pj.min_width) +
             ") must not exceed \"gripper.parallel_jaw.max_width\" (" + fmtNumber(pj.max_width) +
             ")");
    need(!pj.modes.empty(), {"gripper.parallel_jaw.modes"},
         "\"gripper.parallel_jaw.modes\" must name at least one mode");
    const auto& r = cfg.render;
    const auto& cam = cfg.camera;
    need(r.radius_min <= r.radius_max, {"render.radius_min", "render.radius_max"},
         "\"render.radius_min\" (" + fmtNumber(r.radius_min) +
             ") must not exceed \"render.radius_max\" (" + fmtNumber(r.radius_max) + ")");
    need(cam.near < cam.far, {"camera.near", "camera.far"},
         "\"camera.near\" (" + fmtNumber(cam.near) + ") must be less than \"camera.far\" (" +
             fmtNumber(cam.far) + ")");
    need(cfg.export_.png || cfg.export_.exr, {"export.png", "export.exr"},
         "at least one of \"export.png\" and \"export.exr\" must be true");
    // Settings that would make the output meaningless.
    const double pngRange = 65535.0 * cfg.export_.depth_scale;
    need(!cfg.export_.png || pngRange >= cam.far, {"export.depth_scale", "camera.far"},
         "\"export.depth_scale\" = " + fmtNumber(cfg.export_.depth_scale) +
             " m: a 16-bit PNG then holds depths up to 65535 x " +
             fmtNumber(cfg.export_.depth_scale) + " = " + roundedSig(pngRange, false) +
             " m, less than \"camera.far\" = " + fmtNumber(cam.far) +
             " m (farther pixels would clip to 65535); use a depth_scale of at least " +
             roundedSig(cam.far / 65535.0, true) + " or a smaller camera.far");
    need(cam.near < r.radius_max, {"camera.near", "render.radius_max"},
         "\"camera.near\" = " + fmtNumber(cam.near) +
             " m is not nearer than the farthest camera distance \"render.radius_max\" = " +
             fmtNumber(r.radius_max) + " m: every view would clip the object's centre");
    need(cam.far > r.radius_min, {"camera.far", "render.radius_min"},
         "\"camera.far\" = " + fmtNumber(cam.far) +
             " m is not farther than the nearest camera distance \"render.radius_min\" = " +
             fmtNumber(r.radius_min) + " m: every view would lose the object's centre");
    need(cam.cx < 0 || cam.cx <= cam.width, {"camera.cx", "camera.width"},
         "\"camera.cx\" = " + fmtNumber(cam.cx) + " px lies outside the image [0, " +
             std::to_string(cam.width) + "] px (\"camera.width\" = " + std::to_string(cam.width) +
             "); -1 puts it at the centre");
    need(cam.cy < 0 || cam.cy <= cam.height, {"camera.cy", "camera.height"},
         "\"camera.cy\" = " + fmtNumber(cam.cy) + " px lies outside the image [0, " +
             std::to_string(cam.height) + "] px (\"camera.height\" = " +
             std::to_string(cam.height) + "); -1 puts it at the centre");
    return out;
}

[[noreturn]] void throwProblems(const std::vector<Problem>& problems, std::size_t unlisted = 0) {
    if (problems.size() == 1 && unlisted == 0)
        throw ConfigError(problems.front().where + ": " + problems.front().what);
    bool oneSource = true;
    for (const auto& p : problems)
        oneSource = oneSource && p.source == problems.front().source;
    const std::size_t total = problems.size() + unlisted;
    std::string msg = (oneSource ? problems.front().source + ": " : std::string()) +
                      std::to_string(total) + (oneSource ? " errors:" : " configuration errors:");
    for (std::size_t i = 0; i < problems.size() && i < kMaxListed; ++i)
        msg += "\n  " + problems[i].where + ": " + problems[i].what;
    if (total > kMaxListed)
        msg += "\n  ... and " + std::to_string(total - kMaxListed) + " more";
    throw ConfigError(msg);
}

} // namespace

ConfigLoader::ConfigLoader(const Config& base) : impl_(std::make_unique<Impl>()) {
    impl_->cfg = base;
}

ConfigLoader::~ConfigLoader() = default;

void ConfigLoader::addText(const std::string& text, const std::string& source) {
    jsontext::Node root;
    jsontext::SyntaxError err;
    if (!jsontext::parse(text, root, err)) {
        impl_->lastSource = source;
        impl_->problem(source,
                       source + ":" + std::to_string(err.pos.line) + ":" +
                           std::to_string(err.pos.column),
                       "invalid JSON: " + err.what);
        return;
    }
    impl_->applyTop(NodeView{&root, &text}, source);
}

void ConfigLoader::addFile(const std::filesystem::path& file) {
    const std::string source = file.string();
    std::error_code ec;
    if (std::filesystem::is_directory(file, ec)) {
        impl_->problem(source, source, "is a folder, not a config file");
        return;
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) {
        const int e = errno;
        impl_->problem(source, source,
                       std::string("cannot open config file") +
                           (e ? " (" + std::string(std::strerror(e)) + ")" : ""));
        return;
    }
    // Read in chunks up to the limit: the file may be a pipe (--config <(...)) or endless.
    std::string text;
    char buf[1 << 16];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
        text.append(buf, std::size_t(in.gcount()));
        if (text.size() > kMaxConfigBytes) {
            impl_->problem(source, source,
                           "is larger than " + std::to_string(kMaxConfigBytes >> 20) +
                               " MB; not a config file");
            return;
        }
    }
    if (in.bad()) {
        impl_->problem(source, source, "cannot read config file");
        return;
    }
    addText(text, source);
}

void ConfigLoader::addJson(const json& j, const std::string& source) {
    impl_->applyTop(JsonView{&j}, source);
}

void ConfigLoader::addAssignment(const std::string& kv, const std::string& source) {
    impl_->lastSource = source;
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
        impl_->problem(source, source, "expects key=value, got " + jsontext::quote(kv));
        return;
    }
    const std::string key = kv.substr(0, eq);
    const std::string text = kv.substr(eq + 1);
    const OptionSpec* spec = findOption(key);
    if (!spec) {
        if (detail::findGroup(key)) {
            std::string example;
            for (const auto& o : optionTable())
                if (o.key.rfind(key + ".", 0) == 0) {
                    example = o.key;
                    break;
                }
            impl_->problem(source, source,
                           "\"" + key + "\" is a group of settings; set one of its keys, e.g. \"" +
                               example + "\"");
        } else {
            impl_->problem(source, source, unknownKey(key));
        }
        return;
    }
    json value;
    std::string shown;
    jsontext::Node node;
    jsontext::SyntaxError err;
    if (jsontext::parse(text, node, err)) {
        value = jsontext::toJson(node);
        shown = jsontext::excerpt(text, 0, text.size());
    } else if (spec->kind == OptionKind::List) {
        // Plain text for a list: comma-separated names.
        value = json::array();
        std::string cur;
        for (std::size_t i = 0; i <= text.size(); ++i) {
            if (i == text.size() || text[i] == ',') {
                const auto b = cur.find_first_not_of(' ');
                if (b != std::string::npos)
                    value.push_back(cur.substr(b, cur.find_last_not_of(' ') - b + 1));
                cur.clear();
            } else {
                cur += text[i];
            }
        }
        shown = jsontext::quote(text);
    } else {
        // Plain text: an enum's choice; for any other kind the type check reports it.
        value = text;
        shown = jsontext::quote(text);
    }
    const std::string bad = detail::checkValue(*spec, value, shown);
    if (!bad.empty()) {
        impl_->problem(source, source, bad);
        return;
    }
    spec->set(impl_->cfg, value);
    impl_->setAt[key] = {source, source};
}

const std::vector<std::string>& ConfigLoader::problems() const {
    impl_->listed.clear();
    for (const auto& p : impl_->problems)
        impl_->listed.push_back(p.where + ": " + p.what);
    return impl_->listed;
}

Config ConfigLoader::finish() const {
    std::vector<Problem> all = impl_->problems;
    for (auto& p : crossFieldProblems(impl_->cfg, [this](std::initializer_list<const char*> k) {
             return impl_->whereOf(k);
         }))
        all.push_back(std::move(p));
    if (!all.empty())
        throwProblems(all, impl_->unlisted);
    return impl_->cfg;
}

Config configFromJson(const json& j, const Config& base, const std::string& source) {
    ConfigLoader loader(base);
    loader.addJson(j, source);
    return loader.finish();
}

Config parseConfigText(const std::string& text, const std::string& source) {
    ConfigLoader loader;
    loader.addText(text, source);
    return loader.finish();
}

Config loadConfigFile(const std::filesystem::path& file) {
    ConfigLoader loader;
    loader.addFile(file);
    return loader.finish();
}

void checkConsistency(const Config& cfg, const std::string& source) {
    const auto problems = crossFieldProblems(cfg, [&](std::initializer_list<const char*>) {
        return std::pair<std::string, std::string>(source, source);
    });
    if (!problems.empty())
        throwProblems(problems);
}

} // namespace gf
