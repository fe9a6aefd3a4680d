#include "widgets/sceneview3d.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <osg/Group>
#include <osgGA/TrackballManipulator>
#include <osgViewer/GraphicsWindow>
#include <osgViewer/Viewer>
#include <thread>
#include <vector>

namespace evlm::widgets {

namespace {

int osgButton(Qt::MouseButton b) {
    switch (b) {
    case Qt::LeftButton:
        return 1;
    case Qt::MiddleButton:
        return 2;
    case Qt::RightButton:
        return 3;
    default:
        return 0;
    }
}

// The pbuffer is made once, as large as the view may grow; each frame uses its corner.
constexpr int kMaxWidth = 2560;
constexpr int kMaxHeight = 1600;
// At most this often a frame: a drag queues many changes, one frame shows them all.
constexpr auto kFrameInterval = std::chrono::milliseconds(16);

} // namespace

struct SceneView3D::Renderer {
    SceneView3D* view = nullptr; // receives frames through queued calls on the GUI thread
    std::thread thread;
    std::mutex mutex; // guards what follows, up to the render thread's own
    std::condition_variable wake;
    std::vector<std::function<void()>> posted;
    bool dirty = true;
    bool quit = false;
    int width = 1;
    int height = 1;

    // The render thread's own.
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLSurface surface = EGL_NO_SURFACE;
    EGLContext context = EGL_NO_CONTEXT;
    osg::ref_ptr<osgViewer::Viewer> viewer;
    osg::ref_ptr<osgViewer::GraphicsWindowEmbedded> window;
    osg::ref_ptr<osg::Group> root;

    void post(std::function<void()> f) {
        {
            std::lock_guard lock(mutex);
            posted.push_back(std::move(f));
            dirty = true;
        }
        wake.notify_one();
    }

    std::string makeContext() {
        auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
            eglGetProcAddress("eglGetPlatformDisplayEXT"));
        if (!getPlatformDisplay) {
            return "eglGetPlatformDisplayEXT is missing";
        }
        display = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
        EGLint major = 0, minor = 0;
        if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor)) {
            return "no surfaceless EGL display";
        }
        const EGLint configAttributes[] = {EGL_SURFACE_TYPE,
                                           EGL_PBUFFER_BIT,
                                           EGL_RED_SIZE,
                                           8,
                                           EGL_GREEN_SIZE,
                                           8,
                                           EGL_BLUE_SIZE,
                                           8,
                                           EGL_DEPTH_SIZE,
                                           24,
                                           EGL_RENDERABLE_TYPE,
                                           EGL_OPENGL_BIT,
                                           EGL_NONE};
        EGLConfig config = nullptr;
        EGLint count = 0;
        if (!eglChooseConfig(display, configAttributes, &config, 1, &count) || count == 0) {
            return "no RGB pbuffer configuration with a 24-bit depth buffer";
        }
        const EGLint size[] = {EGL_WIDTH, kMaxWidth, EGL_HEIGHT, kMaxHeight, EGL_NONE};
        surface = eglCreatePbufferSurface(display, config, size);
        if (surface == EGL_NO_SURFACE || !eglBindAPI(EGL_OPENGL_API)) {
            return "no pbuffer for desktop OpenGL";
        }
        // Debian's OpenSceneGraph draws with the fixed-function pipeline.
        const EGLint attributes[] = {EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                     EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT, EGL_NONE};
        context = eglCreateContext(display, config, EGL_NO_CONTEXT, attributes);
        if (context == EGL_NO_CONTEXT || !eglMakeCurrent(display, surface, surface, context)) {
            return "no compatibility-profile OpenGL context";
        }
        return {};
    }

    void makeViewer(int w, int h) {
        root = new osg::Group;
        viewer = new osgViewer::Viewer;
        window = viewer->setUpViewerAsEmbeddedInWindow(0, 0, w, h);
        viewer->setThreadingModel(osgViewer::Viewer::SingleThreaded);
        viewer->setKeyEventSetsDone(0);
        viewer->setQuitEventSetsDone(false);
        viewer->setSceneData(root.get());
        viewer->getCamera()->setClearColor(osg::Vec4(0.78f, 0.80f, 0.82f, 1.0f));
        auto* manipulator = new osgGA::TrackballManipulator;
        manipulator->setAllowThrow(false);
        // From the front left, above the robot's shoulder, looking at the table.
        manipulator->setHomePosition(osg::Vec3d(-0.9, 1.1, 1.2), osg::Vec3d(0.55, 0.0, 0.1),
                                     osg::Vec3d(0, 0, 1));
        viewer->setCameraManipulator(manipulator);
        manipulator->home(0.0);
    }

    void resize(int w, int h) {
        window->getEventQueue()->windowResize(0, 0, w, h);
        window->resized(0, 0, w, h);
        viewer->getCamera()->setViewport(0, 0, w, h);
        viewer->getCamera()->setProjectionMatrixAsPerspective(
            45.0, static_cast<double>(w) / std::max(1, h), 0.05, 20.0);
    }

    void run() {
        const std::string error = makeContext();
        if (!error.empty()) {
            QMetaObject::invokeMethod(
                view, [v = view, e = QString::fromStdString(error)] { v->showError(e); },
                Qt::QueuedConnection);
            return;
        }
        int shownWidth = 0, shownHeight = 0;
        {
            std::lock_guard lock(mutex);
            shownWidth = width;
            shownHeight = height;
        }
        makeViewer(shownWidth, shownHeight);
        resize(shownWidth, shownHeight);
        auto last = std::chrono::steady_clock::now() - kFrameInterval;
        while (true) {
            std::vector<std::function<void()>> work;
            int w = 0, h = 0;
            {
                std::unique_lock lock(mutex);
                wake.wait(lock, [&] { return quit || dirty; });
                if (quit) {
                    break;
                }
                const auto due = last + kFrameInterval;
                if (std::chrono::steady_clock::now() < due) {
                    wake.wait_until(lock, due, [&] { return quit; });
                    if (quit) {
                        break;
                    }
                }
                work.swap(posted);
                dirty = false;
                w = width;
                h = height;
            }
            for (auto& f : work) {
                f();
            }
            if (w != shownWidth || h != shownHeight) {
                resize(w, h);
                shownWidth = w;
                shownHeight = h;
            }
            viewer->frame();
            QImage image(w, h, QImage::Format_RGBA8888);
            glPixelStorei(GL_PACK_ALIGNMENT, 4);
            glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, image.bits());
            last = std::chrono::steady_clock::now();
            // OpenGL's rows run bottom to top.
            QMetaObject::invokeMethod(
                view, [v = view, frame = image.mirrored()] { v->showFrame(frame); },
                Qt::QueuedConnection);
        }
        viewer = nullptr; // releases its GL objects while the context is current
        window = nullptr;
        root = nullptr;
        eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(display, context);
        eglDestroySurface(display, surface);
        // The display stays initialised: the simulated camera's renderer shares it.
    }
};

SceneView3D::SceneView3D(QWidget* parent)
    : QWidget(parent)
    , m_renderer(std::make_unique<Renderer>()) {
    setObjectName(QStringLiteral("sceneView3D"));
    setMinimumSize(200, 150);
    setFocusPolicy(Qt::StrongFocus);
    setAttribute(Qt::WA_OpaquePaintEvent);
    setToolTip(tr("Drag to orbit, right-drag or wheel to zoom, middle-drag to pan, Space: home"));
    m_renderer->view = this;
    m_renderer->width = std::clamp(width(), 1, kMaxWidth);
    m_renderer->height = std::clamp(height(), 1, kMaxHeight);
    m_renderer->thread = std::thread([r = m_renderer.get()] { r->run(); });
}

SceneView3D::~SceneView3D() {
    {
        std::lock_guard lock(m_renderer->mutex);
        m_renderer->quit = true;
    }
    m_renderer->wake.notify_one();
    m_renderer->thread.join(); // frames still queued for this widget go with it
}

void SceneView3D::setScene(osg::ref_ptr<osg::Node> scene) {
    post([r = m_renderer.get(), scene] {
        r->root->removeChildren(0, r->root->getNumChildren());
        if (scene) {
            r->root->addChild(scene.get());
        }
    });
}

void SceneView3D::post(std::function<void()> change) {
    m_renderer->post(std::move(change));
}

void SceneView3D::home() {
    post([r = m_renderer.get()] { r->viewer->getCameraManipulator()->home(0.0); });
}

void SceneView3D::showFrame(const QImage& image) {
    m_image = image;
    ++m_frames;
    update();
}

void SceneView3D::showError(const QString& error) {
    m_error = tr("The 3D view cannot render: %1. Run scripts/setup.sh to install Mesa's EGL "
                 "driver.")
                  .arg(error);
    update();
}

void SceneView3D::paintEvent(QPaintEvent*) {
    QPainter p(this);
    if (!m_error.isEmpty() || m_image.isNull()) {
        p.fillRect(rect(), QColor(199, 204, 209));
        p.drawText(rect().adjusted(8, 8, -8, -8), Qt::AlignCenter | Qt::TextWordWrap, m_error);
        return;
    }
    // The image is the widget's size in device pixels; while a resize is on its way the last
    // one is stretched.
    p.drawImage(rect(), m_image);
}

void SceneView3D::resizeEvent(QResizeEvent*) {
    const qreal ratio = devicePixelRatioF();
    {
        std::lock_guard lock(m_renderer->mutex);
        m_renderer->width = std::clamp(static_cast<int>(width() * ratio), 1, kMaxWidth);
        m_renderer->height = std::clamp(static_cast<int>(height() * ratio), 1, kMaxHeight);
        m_renderer->dirty = true;
    }
    m_renderer->wake.notify_one();
}

void SceneView3D::mousePressEvent(QMouseEvent* e) {
    const float x = static_cast<float>(e->position().x() * devicePixelRatioF());
    const float y = static_cast<float>(e->position().y() * devicePixelRatioF());
    post([r = m_renderer.get(), x, y, b = osgButton(e->button())] {
        r->window->getEventQueue()->mouseButtonPress(x, y, b);
    });
}

void SceneView3D::mouseReleaseEvent(QMouseEvent* e) {
    const float x = static_cast<float>(e->position().x() * devicePixelRatioF());
    const float y = static_cast<float>(e->position().y() * devicePixelRatioF());
    post([r = m_renderer.get(), x, y, b = osgButton(e->button())] {
        r->window->getEventQueue()->mouseButtonRelease(x, y, b);
    });
}

void SceneView3D::mouseMoveEvent(QMouseEvent* e) {
    const float x = static_cast<float>(e->position().x() * devicePixelRatioF());
    const float y = static_cast<float>(e->position().y() * devicePixelRatioF());
    post([r = m_renderer.get(), x, y] { r->window->getEventQueue()->mouseMotion(x, y); });
}

void SceneView3D::wheelEvent(QWheelEvent* e) {
    const auto motion = e->angleDelta().y() > 0 ? osgGA::GUIEventAdapter::SCROLL_UP
                                                : osgGA::GUIEventAdapter::SCROLL_DOWN;
    post([r = m_renderer.get(), motion] { r->window->getEventQueue()->mouseScroll(motion); });
}

void SceneView3D::keyPressEvent(QKeyEvent* e) {
    if (e->key() == Qt::Key_Space) {
        home();
        return;
    }
    QWidget::keyPressEvent(e);
}

} // namespace evlm::widgets
