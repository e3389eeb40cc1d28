#include "ui/GuiMain.h"

#include "core/common/Error.h"
#include "core/pipeline/BatchExporter.h"
#include "ui/MainWindow.h"

#include <QApplication>
#include <QMessageBox>
#include <QSurfaceFormat>
#include <QTimer>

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

int runGui(int argc, char** argv, const std::vector<std::string>& files) {
    // Debian's GLEW (inside VTK) is GLX-only: use X11 (or XWayland) unless told otherwise.
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
        qputenv("QT_QPA_PLATFORM", "xcb");
    setDefaultSurfaceFormat();
    QApplication app(argc, argv);
    QApplication::setApplicationName("GraspForge");
    QApplication::setOrganizationName("GraspForge");
    std::vector<ObjectSource> objects;
    QString error;
    try {
        objects = files.empty() ? demoObjects() : collectInputs(files);
    } catch (const Error& e) {
        error = QString::fromStdString(e.what());
    }
    MainWindow w(Config(), objects);
    w.show();
    if (!error.isEmpty())
        QTimer::singleShot(
            0, &w, [&w, error] { QMessageBox::critical(&w, QObject::tr("Cannot open"), error); });
    return app.exec();
}

} // namespace gf::ui
