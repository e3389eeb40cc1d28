#include "app/Docs.h"

#include "app/HeadlessCli.h"
#include "core/options/Options.h"
#include "core/pipeline/BatchExporter.h"

#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace gf::cli {
namespace {

// The completion of a value follows from its placeholder (flagTable() in HeadlessCli.cpp, the
// one list of flags, with their placeholders and help lines).
FlagDoc makeFlag(const Flag& t) {
    FlagDoc f;
    f.name = t.name;
    f.alias = t.alias;
    f.value = t.value;
    f.help = t.help;
    const std::string& v = f.value;
    if (v.empty())
        f.kind = ValueKind::None;
    else if (v == "FILE" && f.name == "--config")
        f.kind = ValueKind::ConfigFile;
    else if (v == "FILE")
        f.kind = ValueKind::File;
    else if (v == "DIR" || v == "OUT")
        f.kind = ValueKind::Directory;
    else if (v == "PATH")
        f.kind = ValueKind::MeshPath;
    else if (v == "KEY=VALUE")
        f.kind = ValueKind::Assignment;
    else if (v == "NAME" || v == "PRESET")
        f.kind = ValueKind::Preset;
    else if (v == "SHELL") {
        f.kind = ValueKind::Word;
        f.words = {"bash"};
    } else
        f.kind = ValueKind::Number;
    f.repeats = t.repeats;
    return f;
}

// ---- roff ---------------------------------------------------------------------------------------

// Text for a roff text line: backslashes escaped, a leading control character neutralised,
// non-ASCII as \[uXXXX]. `code` also turns '-' into \- (a minus, so that flags and keys copy
// and paste as typed; groff renders a plain '-' as a hyphen).
std::string roff(const std::string& s, bool code = false) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        if (c == '\\')
            out += "\\e";
        else if (c == '-' && code)
            out += "\\-";
        else if (c < 0x80)
            out += char(c);
        else {
            // UTF-8 sequence to one code point.
            unsigned cp = 0;
            int extra = c >= 0xF0 ? 3 : c >= 0xE0 ? 2 : 1;
            cp = c & (0x3F >> extra);
            for (int k = 0; k < extra && i + 1 < s.size(); ++k)
                cp = (cp << 6) | (static_cast<unsigned char>(s[++i]) & 0x3F);
            char buf[16];
            std::snprintf(buf, sizeof buf, "\\[u%04X]", cp);
            out += buf;
        }
    }
    if (!out.empty() && (out[0] == '.' || out[0] == '\''))
        out = "\\&" + out;
    return out;
}

std::string bold(const std::string& s) {
    return "\\fB" + roff(s, true) + "\\fR";
}
std::string italic(const std::string& s) {
    return "\\fI" + roff(s, true) + "\\fR";
}

std::string flagHead(const FlagDoc& f) {
    std::string s;
    if (!f.alias.empty())
        s = bold(f.alias) + ", ";
    s += bold(f.name);
    if (!f.value.empty())
        s += " " + italic(f.value) + (f.repeats ? " ..." : "");
    return s;
}

std::string number(double v, bool integer) {
    char buf[40];
    if (integer)
        std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
    else
        std::snprintf(buf, sizeof buf, "%.12g", v);
    return buf;
}

std::string valueText(const nlohmann::json& v, bool integer) {
    if (v.is_string())
        return v.get<std::string>();
    if (v.is_boolean())
        return v.get<bool>() ? "true" : "false";
    if (v.is_number())
        return number(v.get<double>(), integer);
    if (v.is_array()) {
        std::string s;
        for (const auto& e : v)
            s += (s.empty() ? "" : ",") + valueText(e, integer);
        return s.empty() ? "(none)" : s;
    }
    return v.dump();
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
    std::string s;
    for (const auto& e : v)
        s += (s.empty() ? "" : sep) + e;
    return s;
}

// "number, m; default 0.07; 0.001 to 2"
std::string keySummary(const OptionSpec& o) {
    const bool integer = o.kind == OptionKind::Integer;
    std::string s;
    switch (o.kind) {
    case OptionKind::Number:
        s = "number";
        break;
    case OptionKind::Integer:
        s = "integer";
        break;
    case OptionKind::Bool:
        s = "true or false";
        break;
    case OptionKind::Enum:
        s = "one of " + join(o.choices, ", ");
        break;
    case OptionKind::List:
        s = "list of " + join(o.choices, ", ");
        break;
    }
    if (!o.unit.empty())
        s += ", " + o.unit;
    if (o.kind == OptionKind::Number || o.kind == OptionKind::Integer)
        s += "; " + number(o.min, integer) + " to " + number(o.max, integer);
    s += "; default " + valueText(o.defaultValue, integer);
    return s;
}

std::string groupTitle(const std::string& key) {
    for (const auto& g : optionGroups())
        if (g.key == key)
            return g.title;
    return key;
}

std::string upper(std::string s) {
    for (char& c : s)
        if (c >= 'a' && c <= 'z')
            c = char(c - 'a' + 'A');
    return s;
}

// ---- bash ---------------------------------------------------------------------------------------

std::string meshGlob() {
    std::vector<std::string> e;
    for (const auto& x : meshExtensions())
        e.push_back(x.substr(1)); // ".obj" -> "obj"
    e.push_back("txt");
    e.push_back("lst");
    return "'@(" + join(e, "|") + ")'";
}

// The shell code that completes one value of the given kind (cur is the word).
std::string completeValue(ValueKind kind, const std::vector<std::string>& words) {
    switch (kind) {
    case ValueKind::None:
    case ValueKind::Number:
        return "";
    case ValueKind::File:
        return "_filedir";
    case ValueKind::ConfigFile:
        return "_filedir json";
    case ValueKind::Directory:
        return "_filedir -d";
    case ValueKind::MeshPath:
        return "_filedir " + meshGlob();
    case ValueKind::Assignment:
        return "_graspforge_assignment";
    case ValueKind::Preset:
        return "COMPREPLY=($(compgen -W \"$(_graspforge_presets \"$1\")\" -- \"$cur\"))";
    case ValueKind::Word:
        return "COMPREPLY=($(compgen -W \"" + join(words, " ") + "\" -- \"$cur\"))";
    }
    return "";
}

// One `case` arm: complete the value, then stop.
std::string caseArm(const std::string& pattern, const std::string& body,
                    const std::string& indent) {
    std::string s = indent + pattern + ")\n";
    if (!body.empty())
        s += indent + "    " + body + "\n";
    return s + indent + "    return\n" + indent + "    ;;\n";
}

std::string flagWords(const std::vector<FlagDoc>& flags) {
    std::vector<std::string> w;
    for (const auto& f : flags) {
        w.push_back(f.name);
        if (!f.alias.empty())
            w.push_back(f.alias);
    }
    return join(w, " ");
}

} // namespace

const CliReference& cliReference() {
    static const CliReference ref = [] {
        CliReference r;
        for (const Flag& t : flagTable()) {
            if (!*t.help)
                throw std::logic_error(std::string("the command-line flag ") + t.name +
                                       " has no help line (flagTable() in app/HeadlessCli.cpp)");
            r.flags.push_back(makeFlag(t));
        }
        // Subcommands: one SubcommandDoc each (the parser is parseArguments()).
        r.subcommands.push_back(
            {"export-json",
             "DATASET DEST",
             ValueKind::Directory,
             "Write DEST/dataset.json, the single-file JSON of the dataset in DATASET (every "
             "object's candidates and every image's visible grasps in the camera frame), read "
             "one label file at a time; DEST must not be DATASET",
             {makeFlag(
                 {FlagId::Help, "--help", "-h", "", "Print the usage of export-json, and exit"})}});
        FlagDoc singleJson = makeFlag({FlagId::Help, "--single-json", "", "DIR",
                                       "After merging, also write DIR/dataset.json, the "
                                       "single-file JSON (as export-json)"});
        r.subcommands.push_back(
            {"merge",
             "OUT SHARD...",
             ValueKind::Directory,
             "Combine the shard folders of a --shard K/N run into the dataset OUT, byte-identical "
             "to a single run over the same inputs; every shard 0 .. N-1 must be given, complete, "
             "and made by the same build with the same config and inputs, else nothing is "
             "written and every reason is named (docs/CLUSTER.md). Exit status 0 merged (the "
             "shards' failed objects are listed), 1 a shard's file is damaged or OUT cannot be "
             "written, 2 the shards cannot be merged",
             {makeFlag({FlagId::Help, "--dry-run", "", "",
                        "Check the shards and print their status; write nothing"}),
              singleJson,
              makeFlag({FlagId::Help, "--help", "-h", "", "Print the usage of merge, and exit"})}});
        r.subcommands.push_back(
            {"status",
             "PATH...",
             ValueKind::Directory,
             "Say which shards and objects of a sharded run are done, failed or missing, and print "
             "the commands that finish it; PATH is a shard or dataset folder, or a cluster output "
             "folder holding shards/K. Exit status 0 all done, 1 some objects failed, 2 shards "
             "that conflict, 3 work left",
             {makeFlag(
                 {FlagId::Help, "--help", "-h", "", "Print the usage of status, and exit"})}});
        r.subcommands.push_back(
            {"report",
             "DATASET",
             ValueKind::Directory,
             "Write DATASET/report.html and its pictures under DATASET/report/: the selection "
             "funnel per object and in total, a histogram of every metric, a contact sheet of "
             "each object's depth views with the visible grasps drawn, the objects with zero "
             "candidates and why, and the failures; needs no display",
             {makeFlag(
                 {FlagId::Help, "--help", "-h", "", "Print the usage of report, and exit"})}});
        // The flags of prune are parsed by parsePruneArguments() (app/PruneCli.cpp).
        r.subcommands.push_back(
            {"prune",
             "DATASET",
             ValueKind::Directory,
             "Prune the kept candidates of the dataset in DATASET that a rule matches (their "
             "status becomes pruned, their records stay) and save the review: only the changed "
             "label files and the manifest are rewritten",
             {{"--where",
               "",
               "RULE",
               "The rule, e.g. \"epsilon < 0.002\" or \"simulated_success < 0.5 or width > "
               "0.065\" (metrics and fields; and, or, not, parentheses)",
               ValueKind::Number,
               {},
               false},
              {"--object", "", "ID", "Only this object (repeatable)", ValueKind::Number, {}, false},
              {"--dry-run",
               "",
               "",
               "Print what would be pruned, change nothing",
               ValueKind::None,
               {},
               false},
              makeFlag({FlagId::Help, "--help", "-h", "", "Print the usage of prune, and exit"})}});
        return r;
    }();
    return ref;
}

std::string manPage(const CliReference& ref) {
    std::ostringstream m;
    const std::string version = GRASPFORGE_VERSION;
    m << ".\\\" Generated by graspforge --print-man from the command-line table and the options\n"
         ".\\\" schema. Do not edit.\n";
    m << ".TH GRASPFORGE 1 \"\" \"graspforge " << version << "\" \"User Commands\"\n";
    m << ".SH NAME\n"
         "graspforge \\- depth-image datasets labeled with grasp candidates, made from 3D "
         "meshes\n";

    m << ".SH SYNOPSIS\n"
         ".B graspforge\n"
         ".RI [ FILE | FOLDER \" ...]\"\n"
         ".br\n"
         ".B graspforge \\-\\-headless\n"
         ".RI [ OPTION \" ...]\"\n";
    for (const auto& c : ref.subcommands) {
        m << ".br\n.B graspforge " << roff(c.name, true) << "\n";
        if (!c.args.empty())
            m << ".I " << roff(c.args, true) << "\n";
        m << ".RI [ OPTION \" ...]\"\n";
    }

    m << ".SH DESCRIPTION\n"
         "GraspForge turns 3D object meshes into synthetic depth-image datasets labeled with "
         "grasp candidates and quality metrics.\n"
         "Per object it loads and prepares the mesh, samples its surface, selects candidates "
         "for a parallel-jaw, vacuum or three-finger gripper (every rejection is recorded), "
         "computes analytic metrics and optionally physics trials, renders depth images from "
         "randomized cameras by ray casting, and labels each image with the grasps visible in "
         "it.\n"
         ".PP\n"
         "Without "
      << bold("--headless")
      << " it opens the desktop inspector on the given meshes (default: the demo shapes). With "
      << bold("--headless")
      << " it exports a dataset without a display: 16-bit PNG or float EXR depth images, "
         "optional point clouds, one label file per object (JSON or HDF5) and a small "
      << bold("dataset.json")
      << " manifest. The same config and seed give a byte-identical dataset for any number of "
         "jobs.\n"
         ".PP\n"
         "Mesh formats: ";
    {
        std::vector<std::string> e;
        for (const auto& x : meshExtensions())
            e.push_back(upper(x.substr(1)));
        m << join(e, ", ") << ".\n";
    }

    m << ".SH OPTIONS\n";
    for (const auto& f : ref.flags)
        m << ".TP\n" << flagHead(f) << "\n" << roff(f.help) << ".\n";

    if (!ref.subcommands.empty()) {
        m << ".SH COMMANDS\n";
        for (const auto& c : ref.subcommands) {
            m << ".TP\n"
              << bold(c.name) << (c.args.empty() ? "" : " " + italic(c.args)) << "\n"
              << roff(c.help) << ".\n";
            if (!c.flags.empty()) {
                m << ".RS\n";
                for (const auto& f : c.flags)
                    m << ".TP\n" << flagHead(f) << "\n" << roff(f.help) << ".\n";
                m << ".RE\n";
            }
        }
    }

    m << ".SH CONFIGURATION\n"
         "A config file is JSON (";
    m << bold("//") << " and " << bold("/* */")
      << " comments are allowed) holding any subset of the keys below, as nested objects or "
         "as dotted keys (";
    m << bold("\"gripper.parallel_jaw.max_width\": 0.05")
      << "). Keys not given keep their defaults. Lengths are in metres, angles in degrees.\n"
      << bold("graspforge --print-default-config")
      << " prints every key with its documentation; an unknown key or a value out of range "
         "is an error naming the file, line and key, and every error of the file is reported "
         "at once. The configuration is built from the defaults, then "
      << bold("--config") << ", then " << bold("--preset") << ", then each " << bold("--set")
      << " in order.\n";
    std::string group;
    for (const auto& o : optionTable()) {
        if (o.group != group) {
            group = o.group;
            m << ".SS " << roff(groupTitle(group)) << " (" << roff(group, true) << ")\n";
        }
        m << ".TP\n" << bold(o.key) << "\n" << roff(keySummary(o), true) << ".\n";
        m << ".br\n" << roff(o.description) << ".\n";
    }

    m << ".SH EXIT STATUS\n"
         ".TP\n0\nAll done.\n"
         ".TP\n1\nSome objects failed; each is named with its error in the summary and in "
         "dataset.json's failures, all others are exported; or the output could not be "
         "written (disk full, read-only), which stops the run and keeps the finished "
         "objects.\n"
         ".TP\n2\nBad usage or configuration, or the output folder is in use by another run "
         "(named by its PID).\n"
         ".TP\n130\nInterrupted; dataset.json lists the finished objects (complete: false) and "
      << bold("--resume") << " continues.\n";

    m << ".SH ENVIRONMENT\n"
         ".TP\n.B GRASPFORGE_PRESET_DIR\n"
         "Folders (separated by :) searched for "
      << bold("--preset") << " names before " << italic("/usr/share/graspforge/presets")
      << ".\n"
         ".TP\n.B DISPLAY\n"
         "The inspector needs an X server; "
      << bold("--headless")
      << " does not use it.\n"
         ".TP\n.B QT_QPA_PLATFORM\n"
         "The inspector uses xcb when this is unset: its OpenGL view needs GLX (Wayland "
         "sessions work through XWayland).\n";

    m << ".SH FILES\n"
         ".TP\n.I /usr/share/graspforge/presets/*.json\n"
         "Gripper presets (Franka Panda, Robotiq 2F-85 and 3F, vacuum cups, the paper's "
         "settings).\n"
         ".TP\n"
      << italic("OUT/dataset.json")
      << "\nThe manifest: config, metric catalogue, camera, gripper frame, and per object its "
         "id, counts, label file and image files; failures.\n"
         ".TP\n"
      << italic("OUT/labels/ID.json") << ", " << italic("OUT/labels/ID.h5")
      << "\nOne object's labels (export.labels): its candidates in the object frame with "
         "their 6-DoF gripper poses, and per view the camera pose and the visible candidates; "
         "every file it references with size and SHA-256. "
      << bold("--resume")
      << " reuses an object whose label file and files still match.\n"
         ".TP\n"
      << italic("OUT/depth/ID/VIEW.png")
      << "\n16-bit depth; value times depth_scale is metres, 0 is no return.\n"
         ".TP\n"
      << italic("OUT/report.json") << "\nTimings of the last run.\n"
      << ".TP\n"
      << italic("OUT/.graspforge/lock") << "\nThe lock of the run writing OUT (its PID).\n";

    m << ".SH EXAMPLES\n"
         "Export the three demo shapes:\n"
         ".PP\n.RS\n.nf\n"
      << roff("graspforge --headless --output out/", true)
      << "\n.fi\n.RE\n"
         ".PP\n"
         "Write a documented config, edit it, and export a folder of meshes with four jobs:\n"
         ".PP\n.RS\n.nf\n"
      << roff("graspforge --print-default-config > job.json", true) << "\n"
      << roff("graspforge --headless --config job.json --input meshes/ --output out/ --jobs 4",
              true)
      << "\n.fi\n.RE\n";

    m << ".SH SEE ALSO\n"
         "The dataset format is described in docs/DATASET.md and by the JSON schemas shipped "
         "with the sources (docs/dataset.schema.json, docs/labels.schema.json); the "
         "configuration by "
      << bold("graspforge --print-schema") << ".\n";
    return m.str();
}

std::string bashCompletion(const CliReference& ref) {
    std::ostringstream b;
    b << "# bash completion for graspforge                            -*- shell-script -*-\n"
         "# Generated by graspforge --print-completion bash from the command-line table and the\n"
         "# options schema. Do not edit.\n\n";

    // Config keys and the values each accepts (for KEY=VALUE arguments).
    std::vector<std::string> keys;
    for (const auto& o : optionTable())
        keys.push_back(o.key);
    b << "# The values a config key accepts, in REPLY.\n"
         "_graspforge_config_values()\n{\n    case $1 in\n";
    std::vector<std::string> bools;
    for (const auto& o : optionTable()) {
        if (o.kind == OptionKind::Bool)
            bools.push_back(o.key);
        else if (!o.choices.empty())
            b << "        " << o.key << ") REPLY=\"" << join(o.choices, " ") << "\" ;;\n";
    }
    if (!bools.empty())
        b << "        " << join(bools, " | ") << ") REPLY=\"true false\" ;;\n";
    b << "        *) REPLY=\"\" ;;\n    esac\n}\n\n";

    b << "# KEY=VALUE: the keys (with '='), then the key's values; a list value completes the\n"
         "# element after its last comma. '=' is a word break, so the replies after it are the\n"
         "# value alone.\n"
         "_graspforge_assignment()\n{\n"
         "    if [[ $cur == *=* ]]; then\n"
         "        local value=${cur#*=} prefix=\n"
         "        _graspforge_config_values \"${cur%%=*}\"\n"
         "        if [[ $value == *,* ]]; then\n"
         "            prefix=${value%,*},\n"
         "            value=${value##*,}\n"
         "        fi\n"
         "        COMPREPLY=($(compgen -P \"$prefix\" -W \"$REPLY\" -- \"$value\"))\n"
         "    else\n"
         "        local keys=\""
      << join(keys, " ")
      << "\"\n"
         "        COMPREPLY=($(compgen -S = -W \"$keys\" -- \"$cur\"))\n"
         "        compopt -o nospace\n"
         "    fi\n"
         "}\n\n";

    b << "# Preset names: the .json files where graspforge looks for presets.\n"
         "_graspforge_presets()\n{\n"
         "    local exe dir f\n"
         "    exe=$(type -P \"$1\" 2>/dev/null) || exe=$1\n"
         "    for dir in \"${GRASPFORGE_PRESET_DIR-}\" \"${exe%/*}/../share/graspforge/presets\"; "
         "do\n"
         "        [[ -n $dir && -d $dir ]] || continue\n"
         "        for f in \"$dir\"/*.json; do\n"
         "            [[ -e $f ]] || continue\n"
         "            f=${f##*/}\n"
         "            printf '%s\\n' \"${f%.json}\"\n"
         "        done\n"
         "    done\n"
         "}\n\n";

    b << "_graspforge()\n{\n"
         "    local cur prev words cword split\n"
         "    _init_completion -s -n = || return\n\n";

    // Subcommand: the first argument.
    b << "    local cmd= flags i\n";
    if (!ref.subcommands.empty()) {
        std::vector<std::string> names;
        for (const auto& c : ref.subcommands)
            names.push_back(c.name);
        b << "    if ((cword > 1)); then\n"
             "        case ${words[1]} in\n"
             "            "
          << join(names, " | ")
          << ") cmd=${words[1]} ;;\n"
             "        esac\n"
             "    fi\n";
    }
    b << "    case $cmd in\n";
    for (const auto& c : ref.subcommands)
        b << "        " << c.name << ") flags=\"" << flagWords(c.flags) << "\" ;;\n";
    b << "        *) flags=\"" << flagWords(ref.flags) << "\" ;;\n    esac\n\n";

    // The value of the previous flag.
    std::vector<const FlagDoc*> all;
    std::set<std::string> seen;
    for (const auto& f : ref.flags)
        if (seen.insert(f.name).second)
            all.push_back(&f);
    for (const auto& c : ref.subcommands)
        for (const auto& f : c.flags)
            if (seen.insert(f.name).second)
                all.push_back(&f);
    b << "    case $prev in\n";
    for (const FlagDoc* f : all)
        if (f->kind != ValueKind::None)
            b << caseArm(f->name, completeValue(f->kind, f->words), "        ");
    b << "    esac\n"
         "    $split && return\n\n";

    // Flags that take several values keep completing them until the next flag.
    std::vector<const FlagDoc*> repeating;
    for (const FlagDoc* f : all)
        if (f->repeats)
            repeating.push_back(f);
    if (!repeating.empty()) {
        b << "    if [[ $cur != -* ]]; then\n"
             "        for ((i = cword - 1; i > 0; i--)); do\n"
             "            case ${words[i]} in\n";
        for (const FlagDoc* f : repeating)
            b << caseArm(f->name, completeValue(f->kind, f->words), "                ");
        b << "                -*) break ;;\n"
             "            esac\n"
             "        done\n"
             "    fi\n\n";
    }

    b << "    if [[ $cur == -* ]]; then\n"
         "        COMPREPLY=($(compgen -W \"$flags\" -- \"$cur\"))\n"
         "        return\n"
         "    fi\n\n";

    // Positional arguments: the subcommand's, or meshes and folders for the inspector (and the
    // subcommand names as the first argument).
    b << "    case $cmd in\n";
    for (const auto& c : ref.subcommands)
        b << caseArm(c.name, completeValue(c.argKind, {}), "        ");
    b << "        *)\n"
         "            _filedir "
      << meshGlob() << "\n";
    if (!ref.subcommands.empty()) {
        std::vector<std::string> names;
        for (const auto& c : ref.subcommands)
            names.push_back(c.name);
        b << "            ((cword == 1)) && COMPREPLY+=($(compgen -W \"" << join(names, " ")
          << "\" -- \"$cur\"))\n";
    }
    b << "            ;;\n"
         "    esac\n"
         "} &&\n"
         "    complete -F _graspforge graspforge\n\n"
         "# ex: filetype=sh\n";
    return b.str();
}

} // namespace gf::cli
