#include "ui/VtkView.h"

#include <QRubberBand>

#include <QDragEnterEvent>
#include <QDropEvent>
#include <QKeyEvent>
#include <QMimeData>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLFramebufferObject>
#include <QOpenGLWindow>
#include <QVBoxLayout>
#include <QWheelEvent>

#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkOpenGLState.h>
#include <vtkRenderer.h>

namespace gf::ui {

/// The native window VTK draws into; everything it receives goes to its VtkView.
class VtkWindow : public QOpenGLWindow {
public:
    explicit VtkWindow(VtkView* view) : QOpenGLWindow(NoPartialUpdate), view_(view) {}

protected:
    void initializeGL() override { view_->initializeVtk(); }
    void resizeGL(int w, int h) override { view_->resizeVtk(w, h); }
    void paintGL() override { view_->paintFrame(defaultFramebufferObject()); }
    void mousePressEvent(QMouseEvent* e) override { view_->handlePress(e); }
    void mouseReleaseEvent(QMouseEvent* e) override { view_->handleRelease(e); }
    void mouseMoveEvent(QMouseEvent* e) override { view_->handleMove(e); }
    void wheelEvent(QWheelEvent* e) override { view_->handleWheel(e); }
    void keyPressEvent(QKeyEvent* e) override {
        if (!view_->handleKey(e))
            QOpenGLWindow::keyPressEvent(e);
    }
    bool event(QEvent* e) override {
        switch (e->type()) {
        case QEvent::Enter:
            view_->handleEnter();
            break;
        case QEvent::Leave:
            view_->handleLeave();
            break;
        case QEvent::DragEnter:
        case QEvent::DragMove: {
            auto* d = static_cast<QDragMoveEvent*>(e);
            if (d->mimeData()->hasUrls())
                d->acceptProposedAction();
            return true;
        }
        case QEvent::Drop: {
            auto* d = static_cast<QDropEvent*>(e);
            QStringList paths;
            for (const QUrl& u : d->mimeData()->urls())
                if (u.isLocalFile())
                    paths << u.toLocalFile();
            d->acceptProposedAction();
            if (!paths.isEmpty())
                emit view_->filesDropped(paths);
            return true;
        }
        default:
            break;
        }
        return QOpenGLWindow::event(e);
    }

private:
    VtkView* view_;
};

VtkView::VtkView(QWidget* parent) : QWidget(parent) {
    setFocusPolicy(Qt::StrongFocus);
    setMinimumSize(320, 240);

    vtkWindow_ = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
    renderer_ = vtkSmartPointer<vtkRenderer>::New();
    interactor_ = vtkSmartPointer<vtkGenericRenderWindowInteractor>::New();
    style_ = vtkSmartPointer<vtkInteractorStyleTrackballCamera>::New();

    // VTK must never render on its own: Qt owns the context and the frame (paintGL).
    vtkWindow_->SetReadyForRendering(false);
    vtkWindow_->SetFrameBlitModeToNoBlit();
    vtkWindow_->SetOwnContext(false);
    vtkWindow_->SetForceMaximumHardwareLineWidth(1);
    vtkWindow_->AddRenderer(renderer_);
    vtkWindow_->SetMultiSamples(0);

    interactor_->SetRenderWindow(vtkWindow_);
    interactor_->SetInteractorStyle(style_);
    interactor_->EnableRenderOff(); // render requests become update() through RenderEvent

    callback_ = vtkSmartPointer<vtkCallbackCommand>::New();
    callback_->SetClientData(this);
    callback_->SetCallback(&VtkView::onVtkEvent);
    vtkWindow_->AddObserver(vtkCommand::WindowMakeCurrentEvent, callback_);
    vtkWindow_->AddObserver(vtkCommand::WindowIsCurrentEvent, callback_);
    vtkWindow_->AddObserver(vtkCommand::WindowFrameEvent, callback_);
    interactor_->AddObserver(vtkCommand::RenderEvent, callback_);

    renderer_->SetBackground(0.20, 0.22, 0.26);
    renderer_->SetBackground2(0.55, 0.58, 0.64);
    renderer_->GradientBackgroundOn();

    window_ = new VtkWindow(this);
    container_ = QWidget::createWindowContainer(window_, this);
    container_->setFocusPolicy(Qt::StrongFocus);
    auto* l = new QVBoxLayout(this);
    l->setContentsMargins(0, 0, 0, 0);
    l->addWidget(container_);
}

VtkView::~VtkView() {
    delete band_; // top-level, not a child
    // Release GL resources with our context current, then detach VTK from it.
    if (initialized_ && window_->context()) {
        window_->makeCurrent();
        vtkWindow_->RemoveObserver(callback_);
        interactor_->RemoveObserver(callback_);
        vtkWindow_->Finalize();
        window_->doneCurrent();
    } else {
        vtkWindow_->RemoveObserver(callback_);
        interactor_->RemoveObserver(callback_);
    }
}

vtkRenderer* VtkView::renderer() const {
    return renderer_;
}
vtkGenericOpenGLRenderWindow* VtkView::renderWindow() const {
    return vtkWindow_;
}

QWindow* VtkView::nativeWindow() const {
    return window_;
}

double VtkView::dpr() const {
    return window_->devicePixelRatio();
}

void VtkView::requestRender() {
    window_->update();
}

void VtkView::resetView() {
    renderer_->ResetCamera();
    renderer_->ResetCameraClippingRange();
    requestRender();
}

void VtkView::onVtkEvent(vtkObject*, unsigned long eventId, void* clientData, void* callData) {
    auto* self = static_cast<VtkView*>(clientData);
    QOpenGLContext* ctx = self->window_->context();
    switch (eventId) {
    case vtkCommand::WindowMakeCurrentEvent:
        // Only the context, never rebinding Qt's framebuffer behind VTK's state cache in the
        // middle of a render (black picture; docs/STACK.md).
        if (ctx && QOpenGLContext::currentContext() != ctx)
            ctx->makeCurrent(self->window_);
        break;
    case vtkCommand::WindowIsCurrentEvent: {
        bool* isCurrent = static_cast<bool*>(callData);
        *isCurrent = ctx && QOpenGLContext::currentContext() == ctx;
        break;
    }
    case vtkCommand::WindowFrameEvent:
        // Render() fires this at the end of every frame it draws, including the frames we ask
        // for: scheduling another paint from there would redraw forever while idle. Only a
        // frame VTK draws on its own (never, with ReadyForRendering off) asks for a paint.
        if (!self->painting_)
            self->requestRender();
        break;
    case vtkCommand::RenderEvent:
        // The interactor asks for a render (camera moved by the mouse): paint once, later.
        self->requestRender();
        break;
    default:
        break;
    }
}

void VtkView::initializeVtk() {
    vtkWindow_->GetState()->Reset();
    vtkWindow_->OpenGLInitContext();
    initialized_ = true;
    const int pw = int(window_->width() * dpr()), ph = int(window_->height() * dpr());
    vtkWindow_->SetSize(pw, ph);
    interactor_->SetSize(pw, ph);
    interactor_->Initialize();
}

void VtkView::resizeVtk(int w, int h) {
    const int pw = int(w * dpr()), ph = int(h * dpr());
    vtkWindow_->SetSize(pw, ph);
    interactor_->SetSize(pw, ph);
    interactor_->ConfigureEvent();
}

void VtkView::renderInto(unsigned framebuffer) {
    vtkOpenGLState* state = vtkWindow_->GetState();
    state->Reset();
    state->Push();
    // Qt leaves GL_LESS; VTK expects GL_LEQUAL.
    state->vtkglDepthFunc(GL_LEQUAL);
    painting_ = true;
    vtkWindow_->SetReadyForRendering(true);
    vtkWindow_->Render();
    vtkWindow_->SetReadyForRendering(false);
    painting_ = false;
    const int* sz = vtkWindow_->GetSize();
    state->vtkglBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer);
    vtkWindow_->BlitDisplayFramebuffer(0, 0, 0, sz[0], sz[1], 0, 0, sz[0], sz[1],
                                       GL_COLOR_BUFFER_BIT, GL_NEAREST);
    // Translucent props (the transparent mesh, the grippers) leave destination alpha below 1;
    // a window or a grab composited with that alpha shows false colours. The picture is
    // opaque: force alpha to 1.
    state->vtkglDisable(GL_SCISSOR_TEST);
    state->vtkglColorMask(false, false, false, true);
    state->vtkglClearColor(0, 0, 0, 1);
    state->vtkglClear(GL_COLOR_BUFFER_BIT);
    state->vtkglColorMask(true, true, true, true);
    state->Pop();
}

void VtkView::paintFrame(unsigned framebuffer) {
    renderInto(framebuffer);
    ++frames_;
    emit rendered();
}

QImage VtkView::grabFramebuffer() {
    if (!initialized_ || !window_->context())
        return {};
    window_->makeCurrent();
    const int* sz = vtkWindow_->GetSize();
    QOpenGLFramebufferObject fbo(sz[0], sz[1], QOpenGLFramebufferObject::CombinedDepthStencil);
    renderInto(fbo.handle());
    QImage img = fbo.toImage().convertToFormat(QImage::Format_RGB32);
    img.setDevicePixelRatio(dpr());
    window_->doneCurrent();
    return img;
}

void VtkView::setEventPosition(const QPointF& p, Qt::KeyboardModifiers mods) {
    interactor_->SetEventInformationFlipY(int(p.x() * dpr()), int(p.y() * dpr()),
                                          (mods & Qt::ControlModifier) ? 1 : 0,
                                          (mods & Qt::ShiftModifier) ? 1 : 0);
    interactor_->SetAltKey((mods & Qt::AltModifier) ? 1 : 0);
}

void VtkView::handlePress(QMouseEvent* e) {
    if (e->button() == Qt::LeftButton && (e->modifiers() & Qt::ControlModifier)) {
        // The rubber band: not a camera motion, VTK does not see it.
        banding_ = true;
        pressPos_ = e->position().toPoint();
        if (!band_)
            band_ = new QRubberBand(QRubberBand::Rectangle);
        band_->setGeometry(QRect(mapToGlobal(pressPos_), QSize()));
        band_->show();
        e->accept();
        return;
    }
    setEventPosition(e->position(), e->modifiers());
    if (e->button() == Qt::LeftButton) {
        pressPos_ = e->position().toPoint();
        pressed_ = true;
        interactor_->InvokeEvent(vtkCommand::LeftButtonPressEvent);
    } else if (e->button() == Qt::RightButton) {
        interactor_->InvokeEvent(vtkCommand::RightButtonPressEvent);
    } else if (e->button() == Qt::MiddleButton) {
        interactor_->InvokeEvent(vtkCommand::MiddleButtonPressEvent);
    }
    e->accept();
}

void VtkView::handleRelease(QMouseEvent* e) {
    if (banding_ && e->button() == Qt::LeftButton) {
        banding_ = false;
        if (band_)
            band_->hide();
        emit rectSelected(QRect(pressPos_, e->position().toPoint()).normalized());
        e->accept();
        return;
    }
    setEventPosition(e->position(), e->modifiers());
    if (e->button() == Qt::LeftButton) {
        interactor_->InvokeEvent(vtkCommand::LeftButtonReleaseEvent);
        const QPoint d = e->position().toPoint() - pressPos_;
        if (pressed_ && d.manhattanLength() <= 3)
            emit clicked(e->position().toPoint());
        pressed_ = false;
    } else if (e->button() == Qt::RightButton) {
        interactor_->InvokeEvent(vtkCommand::RightButtonReleaseEvent);
    } else if (e->button() == Qt::MiddleButton) {
        interactor_->InvokeEvent(vtkCommand::MiddleButtonReleaseEvent);
    }
    e->accept();
}

void VtkView::handleMove(QMouseEvent* e) {
    if (banding_) {
        if (band_)
            band_->setGeometry(
                QRect(mapToGlobal(pressPos_), mapToGlobal(e->position().toPoint())).normalized());
        e->accept();
        return;
    }
    setEventPosition(e->position(), e->modifiers());
    interactor_->InvokeEvent(vtkCommand::MouseMoveEvent);
    e->accept();
}

void VtkView::handleWheel(QWheelEvent* e) {
    setEventPosition(e->position(), e->modifiers());
    const int dy = e->angleDelta().y();
    if (dy > 0)
        interactor_->InvokeEvent(vtkCommand::MouseWheelForwardEvent);
    else if (dy < 0)
        interactor_->InvokeEvent(vtkCommand::MouseWheelBackwardEvent);
    e->accept();
}

bool VtkView::handleKey(QKeyEvent* e) {
    // VTK's default key bindings ('e'/'q' exit, 'w'/'s' switch representation of everything)
    // are not forwarded; only reset view.
    if (e->key() == Qt::Key_R) {
        emit resetRequested();
        e->accept();
        return true;
    }
    return false;
}

void VtkView::handleEnter() {
    interactor_->InvokeEvent(vtkCommand::EnterEvent);
}

void VtkView::handleLeave() {
    interactor_->InvokeEvent(vtkCommand::LeaveEvent);
}

void VtkView::mousePressEvent(QMouseEvent* e) {
    handlePress(e);
}
void VtkView::mouseReleaseEvent(QMouseEvent* e) {
    handleRelease(e);
}
void VtkView::mouseMoveEvent(QMouseEvent* e) {
    handleMove(e);
}
void VtkView::wheelEvent(QWheelEvent* e) {
    handleWheel(e);
}
void VtkView::keyPressEvent(QKeyEvent* e) {
    if (!handleKey(e))
        QWidget::keyPressEvent(e);
}

} // namespace gf::ui
