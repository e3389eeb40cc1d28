#include "app/ShardCommands.h"

#include "core/common/Error.h"
#include "core/dataset/Merge.h"
#include "core/dataset/Names.h"
#include "core/dataset/OutputLock.h"
#include "core/dataset/Publish.h"
#include "core/dataset/SingleJson.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <ostream>
#include <set>

namespace gf::cli {

namespace fs = std::filesystem;

namespace {

std::string show(const fs::path& p) {
    return displayUtf8(p.string());
}

/// One line per shard, its failed and missing objects, then what blocks a merge and the
/// commands that finish the work.
void printStatus(std::ostream& os, const StatusReport& rep) {
    std::vector<const ShardState*> order;
    for (const auto& s : rep.shards)
        order.push_back(&s);
    std::stable_sort(order.begin(), order.end(), [](const ShardState* a, const ShardState* b) {
        return a->index != b->index && a->index >= 0 && b->index >= 0 && a->index < b->index;
    });
    for (const ShardState* s : order) {
        std::string head =
            s->isShard ? "shard " + std::to_string(s->index) + "/" + std::to_string(s->count)
                       : std::string(s->present ? "dataset" : "?");
        if (!s->present) {
            os << head << "  not run: " << s->error << "\n";
            continue;
        }
        const bool done = s->complete && s->missing.empty();
        os << head << "  " << (done ? "complete" : "incomplete") << "  " << s->done.size()
           << " done, " << s->failed.size() << " failed, " << s->missing.size() << " missing  "
           << show(s->dir) << "\n";
        for (const auto& f : s->failed)
            os << "    failed: " << f.id << ": " << f.error << "\n";
        if (!s->missing.empty())
            os << "    missing: " << listIds(s->missing, 20) << "\n";
    }
    for (int k : rep.missingShards)
        os << "shard " << k << "/" << rep.count << "  not given (no folder holds it)\n";
    if (!rep.problems.empty()) {
        os << "\nnot ready to merge:\n";
        for (const auto& p : rep.problems)
            os << "  " << p << "\n";
    }
    if (!rep.reruns.empty()) {
        os << "\nrerun (finished objects are reused; fix the inputs of failed objects first):\n";
        std::string only;
        for (const auto& [k, cmd] : rep.reruns) {
            if (!only.empty())
                only += ',';
            only += std::to_string(k);
            os << "  "
               << (cmd.empty() ? "shard " + std::to_string(k) + ": " +
                                     "no shard of this run records its command"
                               : shellQuote(cmd))
               << "\n";
        }
        os << "or, with packaging/slurm/submit.sh: the same arguments as before plus --only "
           << only << "\n";
    }
}

} // namespace

std::string shellQuote(const std::vector<std::string>& args) {
    std::string out;
    for (const auto& x : args) {
        if (!out.empty())
            out += ' ';
        const bool plain =
            !x.empty() && x.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "abcdefghijklmnopqrstuvwxyz"
                                              "0123456789@%+=:,./_-") == std::string::npos;
        if (plain) {
            out += x;
            continue;
        }
        out += '\'';
        for (char ch : x)
            out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
        out += '\'';
    }
    return out;
}

int runStatus(const Arguments& a) {
    if (a.help) {
        std::cout << "Usage: graspforge status PATH...\n"
                     "Says which shards and objects are done, failed or missing, and prints the "
                     "commands that\nfinish the work. PATH is a shard or dataset folder, or a "
                     "cluster output folder holding\nshards/0 ... shards/N-1 (docs/CLUSTER.md).\n"
                     "Exit codes: 0 all done, 1 all accounted for but some objects failed, 2 bad "
                     "usage or shards\nthat conflict, 3 work left (a shard not run, incomplete, "
                     "or missing objects).\n";
        return 0;
    }
    std::vector<fs::path> dirs;
    std::map<int, fs::path> layoutDir; ///< shard index -> folder, for a cluster output folder
    fs::path clusterRoot;
    for (const auto& p : a.positional) {
        std::error_code ec;
        const fs::path dir = p;
        if (fs::exists(dir / "dataset.json", ec) || !fs::is_directory(dir / "shards", ec)) {
            dirs.push_back(dir);
            continue;
        }
        // The cluster layout: OUT/shards/K, numbered folders in numeric order.
        clusterRoot = dir;
        std::vector<std::pair<long long, fs::path>> found;
        for (auto it = fs::directory_iterator(dir / "shards", ec);
             !ec && it != fs::directory_iterator(); it.increment(ec)) {
            const std::string n = it->path().filename().string();
            if (!n.empty() && n.size() < 10 &&
                n.find_first_not_of("0123456789") == std::string::npos)
                found.emplace_back(std::stoll(n), it->path());
        }
        std::sort(found.begin(), found.end());
        if (found.empty()) {
            std::cerr << "graspforge: status: " << show(dir / "shards") << " holds no shard\n";
            return 3;
        }
        for (const auto& [k, d] : found)
            dirs.push_back(d);
    }
    // One shard folder is asked about alone; several, or a cluster folder, are the whole run.
    const bool wholeRun = !clusterRoot.empty() || dirs.size() > 1;
    const StatusReport rep = shardStatus(dirs, wholeRun, [&](int k) {
        return clusterRoot.empty() ? fs::path() : clusterRoot / "shards" / std::to_string(k);
    });
    // A plain dataset (a single run or a merged one) is not a shard: its status is its own.
    bool anyShard = false;
    for (const auto& s : rep.shards)
        anyShard = anyShard || s.isShard;
    if (!anyShard) {
        bool failed = false, incomplete = false, unreadable = false;
        for (const auto& s : rep.shards) {
            if (!s.present) {
                std::cout << "not run: " << s.error << "\n";
                unreadable = true;
                continue;
            }
            // An incomplete run's manifest is refreshed at most every 30 s (and a resumed run
            // starts from an empty one): the label files present are what is done.
            std::set<std::string> done(s.done.begin(), s.done.end());
            done.insert(s.committed.begin(), s.committed.end());
            std::cout << "dataset  " << (s.complete ? "complete" : "incomplete") << "  "
                      << done.size() << " done, " << s.failed.size() << " failed  " << show(s.dir)
                      << "\n";
            if (done.size() > s.done.size())
                std::cout << "    " << done.size() - s.done.size()
                          << " of them finished after the manifest was last written (their label "
                             "files are present)\n";
            for (const auto& f : s.failed)
                std::cout << "    failed: " << f.id << ": " << f.error << "\n";
            failed = failed || !s.failed.empty();
            incomplete = incomplete || !s.complete;
        }
        return unreadable || incomplete ? 3 : failed ? 1 : 0;
    }
    printStatus(std::cout, rep);
    if (rep.conflict)
        return 2;
    if (!rep.problems.empty() || !rep.missingShards.empty())
        return 3;
    for (const auto& s : rep.shards)
        if (!s.complete || !s.missing.empty() || !s.present)
            return 3;
    for (const auto& s : rep.shards)
        if (!s.failed.empty())
            return 1;
    return 0;
}

int runMerge(const Arguments& a) {
    if (a.help) {
        std::cout
            << "Usage: graspforge merge OUT SHARD... [--dry-run] [--single-json DIR]\n"
               "Combines the shard folders of a --shard K/N run into the dataset OUT, "
               "byte-identical to one\nrun over the same inputs (docs/CLUSTER.md). Every shard "
               "0 .. N-1 must be given, complete, and\nmade by the same graspforge with the "
               "same config and inputs.\n"
               "  --dry-run          check the shards and print their status; write nothing\n"
               "  --single-json DIR  also write DIR/dataset.json, the single-file JSON "
               "(export-json)\n"
               "Exit codes: 0 merged (failed objects of the shards are listed), 1 a shard's file "
               "is damaged or\nOUT cannot be written, 2 bad usage, shards that cannot be merged, "
               "or OUT in use.\n";
        return 0;
    }
    const fs::path out = a.positional.front();
    const std::vector<fs::path> shards(a.positional.begin() + 1, a.positional.end());
    if (a.dryRun) {
        const StatusReport rep = shardStatus(shards, true);
        printStatus(std::cout, rep);
        if (!rep.problems.empty()) {
            std::cerr << "graspforge: merge --dry-run: the shards cannot be merged yet (see "
                         "above)\n";
            return 2;
        }
        std::cerr << "graspforge: merge --dry-run: " << shards.size()
                  << " shards are ready to merge into " << show(out) << "\n";
        return 0;
    }
    MergeStats st;
    try {
        st = mergeShards(out, shards);
    } catch (const MergeRefused& e) {
        std::cerr << "graspforge: merge refused:\n";
        std::string msg = e.what();
        std::size_t b = 0;
        while (b <= msg.size()) {
            const std::size_t nl = msg.find('\n', b);
            std::cerr << "  " << msg.substr(b, nl == std::string::npos ? nl : nl - b) << "\n";
            if (nl == std::string::npos)
                break;
            b = nl + 1;
        }
        std::cerr << "graspforge: nothing was written; `graspforge status` lists what each "
                     "shard lacks\n";
        return 2;
    } catch (const LockedError& e) {
        std::cerr << "graspforge: merge: " << e.what() << "\n";
        return 2;
    } catch (const Error& e) {
        std::cerr << "graspforge: merge: " << e.what() << "\n"
                  << "graspforge: merge: " << show(out / "dataset.json")
                  << " says complete: false; merge again once the cause is fixed\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "graspforge: merge: " << e.what() << "\n";
        return 1;
    }
    std::cerr << "graspforge: merged " << shards.size() << " shards: " << st.objects << " objects, "
              << st.failed << " failed, " << st.files << " files (" << st.linked << " linked, "
              << st.copied << " copied"
              << (st.reused ? ", " + std::to_string(st.reused) + " objects already in place"
                            : std::string())
              << ") -> " << show(out / "dataset.json") << "\n";
    for (const auto& [k, f] : st.failures)
        std::cerr << "  failed in shard " << k << ": " << f.id << ": " << f.error << "\n";
    if (!a.singleJson.empty()) {
        try {
            const SingleJsonStats sj = writeSingleJson(out, a.singleJson);
            std::cerr << "graspforge: " << sj.objects << " objects, " << sj.images << " images, "
                      << sj.grasps << " grasps -> " << show(fs::path(a.singleJson) / "dataset.json")
                      << "\n";
        } catch (const std::exception& e) {
            std::cerr << "graspforge: merge --single-json: " << e.what() << "\n";
            return 1;
        }
    }
    // Failed objects are the shards' outcome (their runs exited 1 and the merged manifest lists
    // them); the merge itself succeeded.
    return 0;
}

} // namespace gf::cli
