#include "ui/VtkView.h"

#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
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

VtkView::VtkView(QWidget* parent) : QOpenGLWidget(parent) {
    setFocusPolicy(Qt::StrongFocus);
    setMouseTracking(true);
    setMinimumSize(320, 240);

    window_ = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
    renderer_ = vtkSmartPointer<vtkRenderer>::New();
    interactor_ = vtkSmartPointer<vtkGenericRenderWindowInteractor>::New();
    style_ = vtkSmartPointer<vtkInteractorStyleTrackballCamera>::New();

    // VTK must never render on its own: Qt owns the context and the frame (paintGL).
    window_->SetReadyForRendering(false);
    window_->SetFrameBlitModeToNoBlit();
    window_->SetOwnContext(false);
    window_->SetForceMaximumHardwareLineWidth(1);
    window_->AddRenderer(renderer_);
    window_->SetMultiSamples(0);

    interactor_->SetRenderWindow(window_);
    interactor_->SetInteractorStyle(style_);
    interactor_->EnableRenderOff(); // render requests become update() through RenderEvent

    callback_ = vtkSmartPointer<vtkCallbackCommand>::New();
    callback_->SetClientData(this);
    callback_->SetCallback(&VtkView::onVtkEvent);
    window_->AddObserver(vtkCommand::WindowMakeCurrentEvent, callback_);
    window_->AddObserver(vtkCommand::WindowIsCurrentEvent, callback_);
    window_->AddObserver(vtkCommand::WindowFrameEvent, callback_);
    interactor_->AddObserver(vtkCommand::RenderEvent, callback_);

    renderer_->SetBackground(0.20, 0.22, 0.26);
    renderer_->SetBackground2(0.55, 0.58, 0.64);
    renderer_->GradientBackgroundOn();
}

VtkView::~VtkView() {
    // Release GL resources with our context current, then detach VTK from it.
    makeCurrent();
    if (window_) {
        window_->RemoveObserver(callback_);
        interactor_->RemoveObserver(callback_);
        window_->Finalize();
    }
    doneCurrent();
}

vtkRenderer* VtkView::renderer() const {
    return renderer_;
}
vtkGenericOpenGLRenderWindow* VtkView::renderWindow() const {
    return window_;
}

void VtkView::resetView() {
    renderer_->ResetCamera();
    renderer_->ResetCameraClippingRange();
    update();
}

void VtkView::onVtkEvent(vtkObject*, unsigned long eventId, void* clientData, void* callData) {
    auto* self = static_cast<VtkView*>(clientData);
    QOpenGLContext* ctx = self->context();
    switch (eventId) {
    case vtkCommand::WindowMakeCurrentEvent:
        // Only the context: QOpenGLWidget::makeCurrent() would rebind Qt's framebuffer behind
        // VTK's state cache in the middle of a render (black picture; docs/STACK.md).
        if (ctx && QOpenGLContext::currentContext() != ctx)
            ctx->makeCurrent(ctx->surface());
        break;
    case vtkCommand::WindowIsCurrentEvent: {
        bool* isCurrent = static_cast<bool*>(callData);
        *isCurrent = ctx && QOpenGLContext::currentContext() == ctx;
        break;
    }
    case vtkCommand::WindowFrameEvent:
        // Render() fires this at the end of every frame it draws, including the frames paintGL
        // asks for: scheduling another paint from there would redraw forever while idle. Only a
        // frame VTK draws on its own (never, with ReadyForRendering off) asks for a paint.
        if (!self->painting_)
            self->update();
        break;
    case vtkCommand::RenderEvent:
        // The interactor asks for a render (camera moved by the mouse): paint once, later.
        self->update();
        break;
    default:
        break;
    }
}

void VtkView::initializeGL() {
    window_->GetState()->Reset();
    window_->OpenGLInitContext();
    const qreal dpr = devicePixelRatioF();
    window_->SetSize(int(width() * dpr), int(height() * dpr));
    interactor_->SetSize(int(width() * dpr), int(height() * dpr));
    interactor_->Initialize();
}

void VtkView::resizeGL(int w, int h) {
    const qreal dpr = devicePixelRatioF();
    const int pw = int(w * dpr), ph = int(h * dpr);
    window_->SetSize(pw, ph);
    interactor_->SetSize(pw, ph);
    interactor_->ConfigureEvent();
}

void VtkView::paintGL() {
    vtkOpenGLState* state = window_->GetState();
    state->Reset();
    state->Push();
    // Qt leaves GL_LESS; VTK expects GL_LEQUAL.
    state->vtkglDepthFunc(GL_LEQUAL);
    painting_ = true;
    window_->SetReadyForRendering(true);
    window_->Render();
    window_->SetReadyForRendering(false);
    painting_ = false;
    const int* sz = window_->GetSize();
    state->vtkglBindFramebuffer(GL_DRAW_FRAMEBUFFER, defaultFramebufferObject());
    window_->BlitDisplayFramebuffer(0, 0, 0, sz[0], sz[1], 0, 0, sz[0], sz[1], GL_COLOR_BUFFER_BIT,
                                    GL_NEAREST);
    // Translucent props (the transparent mesh, the grippers) leave destination alpha below 1;
    // Qt composites the widget with that alpha, so they came out in false colours on screen
    // and in grabs. The picture is opaque: force alpha to 1.
    state->vtkglDisable(GL_SCISSOR_TEST);
    state->vtkglColorMask(false, false, false, true);
    state->vtkglClearColor(0, 0, 0, 1);
    state->vtkglClear(GL_COLOR_BUFFER_BIT);
    state->vtkglColorMask(true, true, true, true);
    state->Pop();
    ++frames_;
    emit rendered();
}

void VtkView::setEventPosition(const QPointF& p, Qt::KeyboardModifiers mods) {
    const qreal dpr = devicePixelRatioF();
    interactor_->SetEventInformationFlipY(int(p.x() * dpr), int(p.y() * dpr),
                                          (mods & Qt::ControlModifier) ? 1 : 0,
                                          (mods & Qt::ShiftModifier) ? 1 : 0);
    interactor_->SetAltKey((mods & Qt::AltModifier) ? 1 : 0);
}

void VtkView::mousePressEvent(QMouseEvent* e) {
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

void VtkView::mouseReleaseEvent(QMouseEvent* e) {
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

void VtkView::mouseMoveEvent(QMouseEvent* e) {
    setEventPosition(e->position(), e->modifiers());
    interactor_->InvokeEvent(vtkCommand::MouseMoveEvent);
    e->accept();
}

void VtkView::wheelEvent(QWheelEvent* e) {
    setEventPosition(e->position(), e->modifiers());
    const int dy = e->angleDelta().y();
    if (dy > 0)
        interactor_->InvokeEvent(vtkCommand::MouseWheelForwardEvent);
    else if (dy < 0)
        interactor_->InvokeEvent(vtkCommand::MouseWheelBackwardEvent);
    e->accept();
}

void VtkView::keyPressEvent(QKeyEvent* e) {
    // VTK's default key bindings ('e'/'q' exit, 'w'/'s' switch representation of everything)
    // are not forwarded; only reset view.
    if (e->key() == Qt::Key_R) {
        emit resetRequested();
        e->accept();
        return;
    }
    QOpenGLWidget::keyPressEvent(e);
}

void VtkView::enterEvent(QEnterEvent* e) {
    interactor_->InvokeEvent(vtkCommand::EnterEvent);
    QOpenGLWidget::enterEvent(e);
}

void VtkView::leaveEvent(QEvent* e) {
    interactor_->InvokeEvent(vtkCommand::LeaveEvent);
    QOpenGLWidget::leaveEvent(e);
}

} // namespace gf::ui
