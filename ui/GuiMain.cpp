#include "ui/GuiMain.h"

#include "core/common/Error.h"
#include "core/options/Options.h"
#include "core/pipeline/BatchExporter.h"
#include "ui/InputPaths.h"
#include "ui/MainWindow.h"

#include <QApplication>
#include <QSurfaceFormat>
#include <QTimer>

#include <iostream>

namespace gf::ui {

void setDefaultSurfaceFormat() {
    QSurfaceFormat fmt;
    fmt.setRenderableType(QSurfaceFormat::OpenGL);
    fmt.setVersion(3, 2);
    fmt.setProfile(QSurfaceFormat::CoreProfile);
    fmt.setSwapBehavior(QSurfaceFormat::DoubleBuffer);
    fmt.setRedBufferSize(8);
    fmt.setGreenBufferSize(8);
    fmt.setBlueBufferSize(8);
    fmt.setAlphaBufferSize(8);
    fmt.setDepthBufferSize(24);
    fmt.setStencilBufferSize(8);
    fmt.setSamples(0);
    fmt.setStereo(false);
    QSurfaceFormat::setDefaultFormat(fmt);
}

GuiStartup prepareStartup(const GuiArguments& args) {
    GuiStartup s;
    if (!args.config.empty()) {
        try {
            s.cfg = loadConfigFile(args.config);
        } catch (const Error& e) {
            s.errors << QStringLiteral("%1 (starting with the default config)").arg(e.what());
        }
    }
    if (args.seed)
        s.cfg.sampling.seed = *args.seed;
    std::vector<std::string> meshes;
    for (const auto& p : args.paths)
        if (isDatasetPath(p))
            s.datasets << QString::fromStdString(p);
        else
            meshes.push_back(p);
    if (args.paths.empty()) {
        s.objects = demoObjects();
    } else if (!meshes.empty()) {
        OpenedPaths opened = collectOpenable(meshes);
        s.objects = std::move(opened.objects);
        s.errors << opened.errors;
    }
    return s;
}

int runGui(int argc, char** argv, const GuiArguments& args) {
    // Debian's GLEW (inside VTK) is GLX-only: use X11 (or XWayland) unless told otherwise.
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "xcb");
    setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    QApplication::setApplicationName("GraspForge");
    QApplication::setOrganizationName("GraspForge");
    const GuiStartup start = prepareStartup(args);
    for (const QString& e : start.errors)
        std::cerr << "graspforge: " << e.toStdString() << "\n";
    MainWindow w(start.cfg, start.objects);
    w.show();
    if (!start.datasets.isEmpty())
        QTimer::singleShot(0, &w, [&w, start] { w.openDataset(start.datasets.front()); });
    if (!start.errors.isEmpty())
        QTimer::singleShot(0, &w, [&w, start] { w.reportStartupErrors(start.errors); });
    return app.exec();
}

} // namespace gf::ui
