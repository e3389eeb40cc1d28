// graspforge: the desktop inspector, or with --headless the batch exporter. The headless path
// never creates a QApplication: it runs with DISPLAY and QT_QPA_PLATFORM unset.
#include "app/HeadlessCli.h"

#include "core/common/Error.h"

#include <iostream>

#include <malloc.h>

#ifdef GRASPFORGE_HAVE_GUI_APP
#include "ui/GuiMain.h"
#endif

int main(int argc, char** argv) {
    // Depth images are a few MB each; by default glibc returns such blocks to the OS on free and
    // page-faults fresh ones on the next view, which costs more than the ray casting. Keep them.
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 128 << 20);
    std::vector<std::string> args(argv + 1, argv + argc);
    gf::cli::Arguments a;
    try {
        a = gf::cli::parseArguments(args);
    } catch (const gf::Error& e) {
        std::cerr << "graspforge: " << e.what() << "\n\n" << gf::cli::usage();
        return 2;
    }
    if (const int rc = gf::cli::runInfoCommands(a); rc >= 0)
        return rc;
    if (!a.command.empty())
        return gf::cli::runCommand(a);
    if (a.headless)
        return gf::cli::runHeadless(a);
    if (!a.preset.empty() || !a.sets.empty()) {
        std::cerr << "graspforge: --preset and --set apply to --headless runs (the inspector has a "
                     "preset menu and a parameter panel)\n";
        return 2;
    }
#ifdef GRASPFORGE_HAVE_GUI_APP
    // The inspector honours --config, --seed and the paths (positional or --input); the export
    // options only apply to --headless (the GUI's File > Export asks for its folder).
    if (!a.output.empty() || a.jobs > 0 || a.resume || a.quiet || a.haveShard)
        std::cerr << "graspforge: --output, --jobs, --resume, --shard and --quiet apply to "
                     "--headless only; ignored\n";
    gf::ui::GuiArguments gui;
    gui.config = a.config;
    gui.paths = a.positional;
    gui.paths.insert(gui.paths.end(), a.inputs.begin(), a.inputs.end());
    if (a.haveSeed)
        gui.seed = a.seed;
    return gf::ui::runGui(argc, argv, gui);
#else
    std::cerr << "graspforge: this build has no desktop inspector; use --headless (see --help)\n";
    return 2;
#endif
}
