#include "app/PruneCli.h"

#include "core/common/Error.h"
#include "core/dataset/OutputLock.h"
#include "core/dataset/Review.h"

#include <algorithm>
#include <iostream>

namespace gf::cli {

Arguments parsePruneArguments(const std::vector<std::string>& args) {
    Arguments a;
    a.command = "prune";
    for (std::size_t i = 1; i < args.size(); ++i) {
        std::string arg = args[i], inlineValue;
        bool hasInline = false;
        if (arg.rfind("--", 0) == 0) {
            if (const auto eq = arg.find('='); eq != std::string::npos) {
                inlineValue = arg.substr(eq + 1);
                arg = arg.substr(0, eq);
                hasInline = true;
            }
        }
        auto value = [&]() -> std::string {
            if (hasInline)
                return inlineValue;
            if (i + 1 >= args.size())
                throw ConfigError("prune: " + arg + " expects a value");
            return args[++i];
        };
        if (arg == "--help" || arg == "-h")
            a.help = true;
        else if (arg == "--where")
            a.where = value();
        else if (arg == "--object")
            a.objects.push_back(value());
        else if (arg == "--dry-run" && !hasInline)
            a.dryRun = true;
        else if (arg.rfind("-", 0) == 0 && arg.size() > 1)
            throw ConfigError("prune: unknown option " + arg +
                              " (prune takes --where, --object, --dry-run)");
        else
            a.positional.push_back(arg);
    }
    if (a.help)
        return a;
    if (a.positional.size() != 1)
        throw ConfigError("prune expects one dataset folder (graspforge prune DATASET --where "
                          "RULE [--object ID] [--dry-run])");
    if (a.where.empty())
        throw ConfigError("prune: --where RULE is required, e.g. --where \"epsilon < 0.002\"");
    return a;
}

int runPrune(const Arguments& a) {
    if (a.help) {
        std::cout
            << "Usage: graspforge prune DATASET --where RULE [--object ID ...] [--dry-run]\n"
               "Prunes the kept candidates of DATASET that RULE matches (status \"pruned\"; the\n"
               "records stay) and saves the review. RULE compares metrics and fields:\n"
               "  epsilon < 0.002    simulated_success < 0.5 or width > 0.065\n"
               "  not (mode == expand) and views >= 2    epsilon == null\n"
               "with and/&&, or/||, not/!, parentheses (docs/DATASET.md, \"Review\").\n";
        return 0;
    }
    ReviewDataset ds;
    try {
        ds = ReviewDataset::open(a.positional.front());
    } catch (const Error& e) {
        std::cerr << "graspforge: prune: " << e.what() << "\n";
        return 1;
    }
    ReviewRule rule;
    try {
        rule = ds.parseRule(a.where);
    } catch (const RuleError& e) {
        std::cerr << "graspforge: prune: --where \"" << a.where << "\": " << e.what() << "\n";
        return 2;
    }
    std::vector<int> which;
    for (const auto& id : a.objects) {
        const int o = ds.findObject(id);
        if (o < 0) {
            std::cerr << "graspforge: prune: --object " << id << ": no such object in "
                      << a.positional.front() << " (" << ds.objects().size() << " objects";
            if (!ds.objects().empty())
                std::cerr << ", e.g. " << ds.objects().front().id;
            std::cerr << ")\n";
            return 2;
        }
        which.push_back(o);
    }
    if (which.empty())
        for (std::size_t o = 0; o < ds.objects().size(); ++o)
            which.push_back(int(o));
    std::sort(which.begin(), which.end());
    which.erase(std::unique(which.begin(), which.end()), which.end());

    ReviewAction all;
    all.rule = rule.text();
    std::size_t width = 6;
    for (int o : which)
        width = std::max(width, ds.objects()[std::size_t(o)].id.size());
    long long total = 0;
    int touched = 0;
    const char* verb = a.dryRun ? "would prune" : "pruned";
    for (int o : which) {
        const ReviewAction act = ds.pruneWhere(rule, o);
        const ReviewCounts before = ds.counts(o);
        const std::string& id = ds.objects()[std::size_t(o)].id;
        std::cout << id << std::string(width + 2 - id.size(), ' ') << verb << " "
                  << act.changes.size() << "; " << (before.kept - (long long)act.changes.size())
                  << " of " << before.candidates << " kept\n";
        total += (long long)act.changes.size();
        touched += act.changes.empty() ? 0 : 1;
        all.changes.insert(all.changes.end(), act.changes.begin(), act.changes.end());
    }
    std::cout << "total" << std::string(width + 2 - 5, ' ') << verb << " " << total << " in "
              << touched << " of " << which.size() << " objects (" << rule.text() << ")\n";
    if (a.dryRun || all.empty())
        return 0;
    ds.apply(all);
    try {
        ReviewSaveOptions so;
        so.tool = "graspforge prune";
        const ReviewSaveResult r = ds.save(so);
        std::cerr << "graspforge: prune: saved " << r.objects.size() << " label file"
                  << (r.objects.size() == 1 ? "" : "s") << " and the manifest\n";
    } catch (const LockedError& e) {
        std::cerr << "graspforge: prune: " << e.what() << "\n";
        return 2;
    } catch (const Error& e) {
        std::cerr << "graspforge: prune: " << e.what() << "; nothing was saved\n";
        return 1;
    }
    return 0;
}

} // namespace gf::cli
