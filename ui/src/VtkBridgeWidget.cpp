#include "VtkBridgeWidget.h"

#include "VtkInteractorStyle.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QScreen>
#include <QWheelEvent>

#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkObjectFactory.h>
#include <vtkOpenGLFramebufferObject.h>
#include <vtkOpenGLState.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include <cmath>

namespace pamc::ui {
namespace {

// Exposes the protected Initialized flag: after a good OpenGLInitContext() it is the reliable
// sign of success (GetOpenGLVersion() still reads 0.0 at that point).
class BridgeRenderWindow : public vtkGenericOpenGLRenderWindow {
 public:
  static BridgeRenderWindow* New();
  vtkTypeMacro(BridgeRenderWindow, vtkGenericOpenGLRenderWindow)
  bool isInitialized() const { return this->Initialized; }

 protected:
  BridgeRenderWindow() = default;
  ~BridgeRenderWindow() override = default;
};
vtkStandardNewMacro(BridgeRenderWindow);

}  // namespace

struct VtkBridgeWidget::Impl {
  vtkSmartPointer<BridgeRenderWindow> renderWindow;
  vtkSmartPointer<vtkGenericRenderWindowInteractor> interactor;
  vtkSmartPointer<VtkInteractorStyle> style;
  vtkSmartPointer<vtkCallbackCommand> windowObserver;
  vtkSmartPointer<vtkCallbackCommand> interactorObserver;
  unsigned long makeCurrentTag = 0, isCurrentTag = 0, frameTag = 0, interactorRenderTag = 0;
  QMetaObject::Connection contextDestroyed;
  bool renderPending = true;
  bool inPaint = false;
  bool vtkReady = false;
  int renderCount = 0;
  double wheelAccumulator = 0.0;
};

VtkBridgeWidget::VtkBridgeWidget(QWidget* parent) : QOpenGLWidget(parent), d(std::make_unique<Impl>()) {
  d->renderWindow = vtkSmartPointer<BridgeRenderWindow>::New();
  d->renderWindow->SetReadyForRendering(false);
  d->renderWindow->SetFrameBlitModeToNoBlit();

  d->interactor = vtkSmartPointer<vtkGenericRenderWindowInteractor>::New();
  d->style = vtkSmartPointer<VtkInteractorStyle>::New();
  d->interactor->SetInteractorStyle(d->style);
  d->interactor->SetRenderWindow(d->renderWindow);
  d->interactor->Initialize();
  // The style asks for a render after every camera move; renders happen only in paintGL, so
  // interaction is coalesced like every other request (see the RenderEvent observer below).
  d->interactor->EnableRenderOff();

  d->interactorObserver = vtkSmartPointer<vtkCallbackCommand>::New();
  d->interactorObserver->SetClientData(this);
  d->interactorObserver->SetCallback([](vtkObject*, unsigned long, void* clientData, void*) {
    auto* self = static_cast<VtkBridgeWidget*>(clientData);
    if (!self->d->inPaint) self->requestRender();
  });
  d->interactorRenderTag = d->interactor->AddObserver(vtkCommand::RenderEvent, d->interactorObserver);

  setFocusPolicy(Qt::StrongFocus);
  setMouseTracking(true);
  setUpdateBehavior(QOpenGLWidget::NoPartialUpdate);
  // Also fires when the device pixel ratio changes.
  connect(this, &QOpenGLWidget::resized, this, &VtkBridgeWidget::updateSize);
}

VtkBridgeWidget::~VtkBridgeWidget() {
  // The context's aboutToBeDestroyed would otherwise call into a half-destroyed object.
  disconnect(d->contextDestroyed);
  cleanupVtk();
  d->interactor->RemoveObserver(d->interactorRenderTag);
}

vtkGenericOpenGLRenderWindow* VtkBridgeWidget::renderWindow() const { return d->renderWindow; }
vtkGenericRenderWindowInteractor* VtkBridgeWidget::interactor() const { return d->interactor; }
void VtkBridgeWidget::addRenderer(vtkRenderer* renderer) {
  d->renderWindow->AddRenderer(renderer);
  requestRender();
}

bool VtkBridgeWidget::isVtkInitialized() const { return d->vtkReady; }
int VtkBridgeWidget::renderCount() const { return d->renderCount; }

void VtkBridgeWidget::requestRender() {
  d->renderPending = true;
  update();
}

void VtkBridgeWidget::initializeGL() {
  BridgeRenderWindow* rw = d->renderWindow;
  rw->GetState()->Reset();
  rw->GetState()->vtkglDepthFunc(GL_LEQUAL);  // Qt leaves GL_LESS

  d->windowObserver = vtkSmartPointer<vtkCallbackCommand>::New();
  d->windowObserver->SetClientData(this);
  d->windowObserver->SetCallback([](vtkObject*, unsigned long event, void* clientData, void* callData) {
    auto* self = static_cast<VtkBridgeWidget*>(clientData);
    QOpenGLContext* ctx = self->context();
    switch (event) {
      case vtkCommand::WindowMakeCurrentEvent:
        // Not QOpenGLWidget::makeCurrent(): it rebinds Qt's framebuffer behind VTK's state cache.
        if (ctx) ctx->makeCurrent(ctx->surface());
        break;
      case vtkCommand::WindowIsCurrentEvent:
        *static_cast<bool*>(callData) = ctx != nullptr && QOpenGLContext::currentContext() == ctx;
        break;
      case vtkCommand::WindowFrameEvent:
        if (!self->d->inPaint) self->update();
        break;
      default:
        break;
    }
  });
  d->makeCurrentTag = rw->AddObserver(vtkCommand::WindowMakeCurrentEvent, d->windowObserver);
  d->isCurrentTag = rw->AddObserver(vtkCommand::WindowIsCurrentEvent, d->windowObserver);
  d->frameTag = rw->AddObserver(vtkCommand::WindowFrameEvent, d->windowObserver);

  rw->SetUseOffScreenBuffers(false);
  rw->SetForceMaximumHardwareLineWidth(1);
  rw->SetOwnContext(0);
  rw->SetIsDirect(1);
  rw->SetSupportsOpenGL(1);
  rw->SetReadyForRendering(true);
  rw->OpenGLInitContext();
  d->vtkReady = rw->isInitialized();

  disconnect(d->contextDestroyed);
  d->contextDestroyed = connect(context(), &QOpenGLContext::aboutToBeDestroyed, this,
                                &VtkBridgeWidget::cleanupVtk, Qt::DirectConnection);
  if (!d->vtkReady) {
    const QSurfaceFormat format = context()->format();
    const QString reason = QStringLiteral("VTK could not initialise OpenGL on this context (OpenGL %1.%2)")
                               .arg(format.majorVersion())
                               .arg(format.minorVersion());
    rw->SetReadyForRendering(false);
    QMetaObject::invokeMethod(this, [this, reason] { emit initializationFailed(reason); },
                              Qt::QueuedConnection);
    return;
  }
  updateSize();
}

void VtkBridgeWidget::updateSize() {
  const double dpr = devicePixelRatioF();
  const int w = static_cast<int>(std::lround(width() * dpr));
  const int h = static_cast<int>(std::lround(height() * dpr));
  d->interactor->UpdateSize(w, h);
  if (const QScreen* s = screen()) {
    d->renderWindow->SetScreenSize(static_cast<int>(std::lround(s->size().width() * dpr)),
                                   static_cast<int>(std::lround(s->size().height() * dpr)));
  }
  d->renderWindow->SetDPI(static_cast<int>(std::lround(72.0 * dpr)));
  d->renderPending = true;
}

void VtkBridgeWidget::paintGL() {
  if (!d->vtkReady) return;
  BridgeRenderWindow* rw = d->renderWindow;
  vtkOpenGLState* state = rw->GetState();
  state->Reset();
  state->Push();
  state->vtkglDepthFunc(GL_LEQUAL);

  if (d->renderPending) {
    d->renderPending = false;
    d->inPaint = true;
    emit aboutToRender();
    d->interactor->EnableRenderOn();
    d->interactor->Render();  // VTK draws into its own framebuffers
    d->interactor->EnableRenderOff();
    d->inPaint = false;
    ++d->renderCount;
  }

  makeCurrent();  // here the QOpenGLWidget one is right: it binds Qt's framebuffer
  QOpenGLExtraFunctions* f = context()->extraFunctions();
  f->glBindFramebuffer(GL_DRAW_FRAMEBUFFER, defaultFramebufferObject());
  const GLenum drawBuffer = GL_COLOR_ATTACHMENT0;
  f->glDrawBuffers(1, &drawBuffer);
  state->ResetFramebufferBindings();

  const bool scissor = f->glIsEnabled(GL_SCISSOR_TEST) == GL_TRUE;
  if (scissor) {
    state->vtkglDisable(GL_SCISSOR_TEST);
    f->glDisable(GL_SCISSOR_TEST);
  }
  const double dpr = devicePixelRatioF();
  const int wDev = static_cast<int>(std::lround(width() * dpr));
  const int hDev = static_cast<int>(std::lround(height() * dpr));
  if (vtkOpenGLFramebufferObject* fbo = rw->GetRenderFramebuffer()) {
    const int* rendered = fbo->GetLastSize();
    rw->BlitDisplayFramebuffer(0, 0, 0, rendered[0], rendered[1], 0, 0, wDev, hDev,
                               GL_COLOR_BUFFER_BIT, GL_LINEAR);
  }

  // Opaque alpha, or Mesa composites the picture with what lies behind the window.
  GLboolean colorMask[4];
  f->glGetBooleanv(GL_COLOR_WRITEMASK, colorMask);
  GLfloat clearColor[4];
  f->glGetFloatv(GL_COLOR_CLEAR_VALUE, clearColor);
  f->glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
  f->glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
  f->glClear(GL_COLOR_BUFFER_BIT);
  f->glColorMask(colorMask[0], colorMask[1], colorMask[2], colorMask[3]);
  f->glClearColor(clearColor[0], clearColor[1], clearColor[2], clearColor[3]);

  if (scissor) {
    state->vtkglEnable(GL_SCISSOR_TEST);
    f->glEnable(GL_SCISSOR_TEST);
  }
  state->Pop();
  emit rendered();
}

void VtkBridgeWidget::cleanupVtk() {
  if (!d->renderWindow) return;
  const bool hadContext = context() != nullptr;
  if (hadContext) makeCurrent();
  d->renderWindow->Finalize();
  d->renderWindow->SetReadyForRendering(false);
  if (d->windowObserver) {
    d->renderWindow->RemoveObserver(d->makeCurrentTag);
    d->renderWindow->RemoveObserver(d->isCurrentTag);
    d->renderWindow->RemoveObserver(d->frameTag);
    d->windowObserver = nullptr;
  }
  d->vtkReady = false;
  d->renderPending = true;  // a new context (re-parenting) starts with a full render
  if (hadContext) doneCurrent();
}

namespace {

void setEventInformation(vtkGenericRenderWindowInteractor* iren, const QWidget* widget,
                         const QPointF& position, Qt::KeyboardModifiers modifiers, int repeat) {
  const double dpr = widget->devicePixelRatioF();
  iren->SetEventInformationFlipY(static_cast<int>(std::lround(position.x() * dpr)),
                                 static_cast<int>(std::lround(position.y() * dpr)),
                                 (modifiers & Qt::ControlModifier) ? 1 : 0,
                                 (modifiers & Qt::ShiftModifier) ? 1 : 0, 0, repeat);
  iren->SetAltKey((modifiers & Qt::AltModifier) ? 1 : 0);
}

unsigned long pressEventFor(Qt::MouseButton button) {
  switch (button) {
    case Qt::LeftButton: return vtkCommand::LeftButtonPressEvent;
    case Qt::MiddleButton: return vtkCommand::MiddleButtonPressEvent;
    case Qt::RightButton: return vtkCommand::RightButtonPressEvent;
    default: return vtkCommand::NoEvent;
  }
}

unsigned long releaseEventFor(Qt::MouseButton button) {
  switch (button) {
    case Qt::LeftButton: return vtkCommand::LeftButtonReleaseEvent;
    case Qt::MiddleButton: return vtkCommand::MiddleButtonReleaseEvent;
    case Qt::RightButton: return vtkCommand::RightButtonReleaseEvent;
    default: return vtkCommand::NoEvent;
  }
}

}  // namespace

void VtkBridgeWidget::mousePressEvent(QMouseEvent* event) {
  setEventInformation(d->interactor, this, event->position(), event->modifiers(), 0);
  if (const unsigned long id = pressEventFor(event->button()); id != vtkCommand::NoEvent)
    d->interactor->InvokeEvent(id, nullptr);
  event->accept();
}

void VtkBridgeWidget::mouseDoubleClickEvent(QMouseEvent* event) {
  setEventInformation(d->interactor, this, event->position(), event->modifiers(), 1);
  if (const unsigned long id = pressEventFor(event->button()); id != vtkCommand::NoEvent)
    d->interactor->InvokeEvent(id, nullptr);
  event->accept();
}

void VtkBridgeWidget::mouseReleaseEvent(QMouseEvent* event) {
  setEventInformation(d->interactor, this, event->position(), event->modifiers(), 0);
  if (const unsigned long id = releaseEventFor(event->button()); id != vtkCommand::NoEvent)
    d->interactor->InvokeEvent(id, nullptr);
  event->accept();
}

void VtkBridgeWidget::mouseMoveEvent(QMouseEvent* event) {
  setEventInformation(d->interactor, this, event->position(), event->modifiers(), 0);
  d->interactor->InvokeEvent(vtkCommand::MouseMoveEvent, nullptr);
  event->accept();
}

void VtkBridgeWidget::wheelEvent(QWheelEvent* event) {
  setEventInformation(d->interactor, this, event->position(), event->modifiers(), 0);
  d->wheelAccumulator += event->angleDelta().y();
  while (d->wheelAccumulator >= 120.0) {
    d->interactor->InvokeEvent(vtkCommand::MouseWheelForwardEvent, nullptr);
    d->wheelAccumulator -= 120.0;
  }
  while (d->wheelAccumulator <= -120.0) {
    d->interactor->InvokeEvent(vtkCommand::MouseWheelBackwardEvent, nullptr);
    d->wheelAccumulator += 120.0;
  }
  event->accept();
}

void VtkBridgeWidget::keyPressEvent(QKeyEvent* event) {
  const QByteArray text = event->text().toLatin1();
  const char keyCode = text.isEmpty() ? '\0' : text.at(0);
  d->interactor->SetKeyEventInformation((event->modifiers() & Qt::ControlModifier) ? 1 : 0,
                                        (event->modifiers() & Qt::ShiftModifier) ? 1 : 0, keyCode,
                                        event->isAutoRepeat() ? 1 : 0, nullptr);
  d->interactor->InvokeEvent(vtkCommand::KeyPressEvent, nullptr);
  d->interactor->InvokeEvent(vtkCommand::CharEvent, nullptr);
  QOpenGLWidget::keyPressEvent(event);  // let the app's shortcuts and parents see it
}

void VtkBridgeWidget::keyReleaseEvent(QKeyEvent* event) {
  const QByteArray text = event->text().toLatin1();
  const char keyCode = text.isEmpty() ? '\0' : text.at(0);
  d->interactor->SetKeyEventInformation((event->modifiers() & Qt::ControlModifier) ? 1 : 0,
                                        (event->modifiers() & Qt::ShiftModifier) ? 1 : 0, keyCode,
                                        0, nullptr);
  d->interactor->InvokeEvent(vtkCommand::KeyReleaseEvent, nullptr);
  QOpenGLWidget::keyReleaseEvent(event);
}

void VtkBridgeWidget::enterEvent(QEnterEvent* event) {
  d->interactor->InvokeEvent(vtkCommand::EnterEvent, nullptr);
  QOpenGLWidget::enterEvent(event);
}

void VtkBridgeWidget::leaveEvent(QEvent* event) {
  d->interactor->InvokeEvent(vtkCommand::LeaveEvent, nullptr);
  QOpenGLWidget::leaveEvent(event);
}

}  // namespace pamc::ui
