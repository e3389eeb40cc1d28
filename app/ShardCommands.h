// `graspforge merge` and `graspforge status` (docs/CLUSTER.md): the command-line side of
// core/dataset/Merge.h, printing what is done, failed and missing and the commands that finish
// the work.
#pragma once

#include "app/HeadlessCli.h"

#include <string>
#include <vector>

namespace gf::cli {

/// `graspforge merge OUT SHARD... [--dry-run] [--single-json DIR]`. Exit codes: 0 merged (or,
/// with --dry-run, would merge; the shards' failed objects are listed, not an error of the
/// merge), 1 a shard's file is damaged or OUT cannot be written, 2 bad usage or the shards cannot
/// be merged (mismatched, duplicated, missing or incomplete; every reason printed), or OUT is in
/// use.
int runMerge(const Arguments& args);

/// `graspforge status PATH...`: PATH is a dataset or shard folder, or a cluster output folder
/// holding shards/K. Exit codes: 0 everything done, 1 everything accounted for but some objects
/// failed, 2 bad usage or shards that conflict (no rerun fixes them), 3 work left (a shard not
/// run, incomplete or missing objects).
int runStatus(const Arguments& args);

/// A command line as a POSIX shell reads it back.
std::string shellQuote(const std::vector<std::string>& args);

} // namespace gf::cli
