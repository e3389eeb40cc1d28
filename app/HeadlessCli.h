// The command line of graspforge (docs/DESIGN.md 4.1): parsing, --print-default-config, and the
// headless batch export with progress on stderr. No Qt, no display, no GL.
#pragma once

#include <string>
#include <vector>

namespace gf::cli {

enum class FlagId {
    Headless,
    Config,
    Preset,
    Set,
    Input,
    Output,
    Jobs,
    Resume,
    Shard,
    OverwriteReview,
    Seed,
    Quiet,
    Report,
    ListPresets,
    PrintDefaultConfig,
    PrintSchema,
    PrintConfigTable,
    PrintMan,
    PrintCompletion,
    Version,
    Help
};

/// One command-line flag. flagTable() is the one list of flags: the parser, usage(), the "did
/// you mean" of a mistyped flag, the man page and the shell completion (app/Docs.cpp) come from it.
struct Flag {
    FlagId id;
    const char* name;     ///< "--config"
    const char* alias;    ///< "-h" or ""
    const char* value;    ///< placeholder of its value ("FILE"), "" for a switch
    const char* help;     ///< one line
    bool repeats = false; ///< takes several values in a row (--input a.obj b.obj)
};
const std::vector<Flag>& flagTable();

struct Arguments {
    bool headless = false;
    bool printDefaultConfig = false;
    bool printSchema = false;
    bool printConfigTable = false;
    bool printMan = false;
    std::string printCompletion; ///< shell name; empty: not asked
    bool help = false;
    bool version = false;
    bool listPresets = false;
    std::string config;
    std::string preset;
    std::vector<std::string> sets; ///< --set KEY=VALUE, in order
    std::vector<std::string> inputs;
    std::string output;
    int jobs = 0;
    bool resume = false;
    bool haveShard = false;
    int shardIndex = 0, shardCount = 1; ///< --shard K/N
    bool overwriteReview = false;
    bool quiet = false;
    bool report = false; ///< --report: write OUT/report.html after the export
    bool haveSeed = false;
    long long seed = 0;
    std::vector<std::string> positional; ///< GUI: files or folders to open
    /// A command word before the flags ("export-json", "merge", "status"); its operands are in
    /// `positional`.
    std::string command;
    bool dryRun = false;    ///< merge --dry-run, prune --dry-run
    std::string singleJson; ///< merge --single-json FILE
    /// `prune` (app/PruneCli.h): the rule and the objects it is limited to.
    std::string where;
    std::vector<std::string> objects;
};

/// Throws gf::ConfigError for bad usage (exit code 2).
Arguments parseArguments(const std::vector<std::string>& args);
std::string usage();
/// Every flag the parser accepts (flagTable()'s names), in the order --help documents them.
const std::vector<std::string>& optionNames();

/// Exit codes: 0 all done, 1 some objects failed or the output could not be written (disk
/// full, read-only), 2 bad usage or config (or the output folder is in use), 130 interrupted.
int runHeadless(const Arguments& args);
/// Folders searched for --preset NAME, in order: $GRASPFORGE_PRESET_DIR (':'-separated) if set,
/// <folder of the executable>/../share/graspforge/presets (the installed layout), then the
/// source tree's resources/presets.
std::vector<std::string> presetFolders();

/// The subcommands: `graspforge export-json DATASET DEST` (the single-file JSON of a dataset,
/// docs/DATASET.md; exit 0 written, 1 the dataset cannot be read or DEST written, 2 bad usage),
/// `graspforge merge OUT SHARD...` and `graspforge status PATH...` (docs/CLUSTER.md, with their
/// exit codes).
int runCommand(const Arguments& args);
/// `graspforge report OUT`: OUT/report.html and its pictures (app/Report.h). Exit codes: 0
/// written, 1 the dataset cannot be read or the report written.
int runReportCommand(const Arguments& args);
/// Handles --help, --version, --print-*, --list-presets; returns -1 when none applies.
int runInfoCommands(const Arguments& args);

} // namespace gf::cli
