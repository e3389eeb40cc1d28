// The manual page and the shell completion of graspforge, generated from the command-line table
// (the flags the parser accepts, their value placeholders and help lines, the subcommands) and
// the options schema (optionTable(): every config key with its type, default, range and
// description). The build runs `graspforge --print-man` and `--print-completion bash` to produce
// the installed files, so they say what --help and the README's config table say.
#pragma once

#include <string>
#include <vector>

namespace gf::cli {

/// How a shell completes a flag's value (or a subcommand's argument).
enum class ValueKind {
    None,       ///< the flag takes no value
    Number,     ///< nothing to offer
    File,       ///< any file
    ConfigFile, ///< a .json file
    Directory,  ///< a folder
    MeshPath,   ///< mesh files, list files and folders
    Assignment, ///< KEY=VALUE over the config keys, then the key's choices
    Preset,     ///< a preset name
    Word,       ///< one of FlagDoc::words
};

struct FlagDoc {
    std::string name;  ///< "--config"
    std::string alias; ///< a short form ("-h"), or empty
    std::string value; ///< placeholder ("FILE", "PATH"); empty: takes no value
    std::string help;  ///< one line
    ValueKind kind = ValueKind::None;
    std::vector<std::string> words; ///< ValueKind::Word: the values accepted
    bool repeats = false;           ///< takes several values in a row (--input a.obj b.obj)
};

struct SubcommandDoc {
    std::string name; ///< "report"
    std::string args; ///< positional placeholders for the synopsis, e.g. "OUT"
    ValueKind argKind = ValueKind::Directory;
    std::string help;
    std::vector<FlagDoc> flags; ///< flags of this subcommand only
};

struct CliReference {
    std::vector<FlagDoc> flags;             ///< flags of the main command
    std::vector<SubcommandDoc> subcommands; ///< `graspforge NAME ...`; one entry per command
};

/// The command line as the parser accepts it, documented. Throws std::logic_error when a flag
/// the parser accepts has no help line (so that the build, which prints the man page, fails).
const CliReference& cliReference();

/// man(7) source of graspforge(1): synopsis, options, commands, every config key, exit status,
/// environment, files, examples.
std::string manPage(const CliReference& ref = cliReference());

/// Bash completion: flags, subcommands, file arguments by kind, config keys and their choices.
std::string bashCompletion(const CliReference& ref = cliReference());

} // namespace gf::cli
