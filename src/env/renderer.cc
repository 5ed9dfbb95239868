#include "env/renderer.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <vector>

#include "core/error.h"

namespace lcagent {
namespace {

constexpr const char* kEglFix =
    "headless rendering needs EGL: install Mesa's (apt-get install libegl-mesa0 libgl1-mesa-dri, "
    "see scripts/install-deps.sh) and set EGL_PLATFORM=surfaceless, or use a machine with the "
    "NVIDIA driver ('lcagent sparseness' needs no rendering)";

std::string EglErrorName(EGLint e) {
  switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error " + std::to_string(e);
  }
}

[[noreturn]] void FailEgl(const std::string& call) {
  throw Error("rendering: " + call + " failed (" + EglErrorName(eglGetError()) + "); " + kEglFix);
}

// Each EGL device's own display, in the devices' order (EGL_NO_DISPLAY where a device has none);
// empty without the device platform.
std::vector<EGLDisplay> DeviceDisplays() {
  std::vector<EGLDisplay> out;
  auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!get_platform_display || !query_devices || !client_ext || !std::strstr(client_ext, "EGL_EXT_platform_device")) {
    return out;
  }
  EGLDeviceEXT devices[8];
  EGLint n = 0;
  if (!query_devices(8, devices, &n)) return out;
  for (EGLint i = 0; i < n; ++i) out.push_back(get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr));
  return out;
}

// Picks a display: EGL_PLATFORM from the environment if set, else Mesa's surfaceless platform,
// else the first EGL device (NVIDIA), else the default display.
EGLDisplay OpenDisplay() {
  // llvmpipe rasterises on a pool of its own threads by default; with one renderer per actor
  // thread that pool fights the actors for the cores (README, "Speed", has the scaling measured
  // both ways). Rendering in the calling thread is also faster for 128x128 frames. A user's value wins.
  setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);
  if (const char* p = std::getenv("EGL_PLATFORM"); p && *p) return eglGetDisplay(EGL_DEFAULT_DISPLAY);
  auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (get_platform_display && client_ext && std::strstr(client_ext, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay d = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d != EGL_NO_DISPLAY) return d;
  }
  const std::vector<EGLDisplay> devices = DeviceDisplays();
  if (!devices.empty() && devices[0] != EGL_NO_DISPLAY) return devices[0];
  return eglGetDisplay(EGL_DEFAULT_DISPLAY);
}

// The other displays a renderer may use: every EGL device's own display but `primary`.
std::vector<EGLDisplay> OtherDisplays(EGLDisplay primary) {
  std::vector<EGLDisplay> out;
  for (EGLDisplay d : DeviceDisplays()) {
    if (d != EGL_NO_DISPLAY && d != primary && std::find(out.begin(), out.end(), d) == out.end()) out.push_back(d);
  }
  return out;
}

// An OpenGL context on `display` (initialised here). A failing call throws lcagent::Error naming
// it and the fix when `or_throw` is set, and otherwise gives EGL_NO_CONTEXT.
EGLContext CreateContext(EGLDisplay display, bool or_throw) {
  auto failed = [&](const char* call) {
    if (or_throw) FailEgl(call);
    return EGL_NO_CONTEXT;
  };
  constexpr EGLint kAttribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                 EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8,
                                 EGL_DEPTH_SIZE, 24, EGL_NONE};
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) return failed("eglInitialize");
  EGLConfig config;
  EGLint n = 0;
  if (!eglChooseConfig(display, kAttribs, &config, 1, &n) || n < 1) return failed("eglChooseConfig");
  if (!eglBindAPI(EGL_OPENGL_API)) return failed("eglBindAPI(EGL_OPENGL_API)");
  const EGLContext c = eglCreateContext(display, config, EGL_NO_CONTEXT, nullptr);
  return c == EGL_NO_CONTEXT ? failed("eglCreateContext") : c;
}

// GL_RENDERER of a context on `display` ("" when none can be made), e.g. "llvmpipe (LLVM 15.0.6,
// 256 bits)": two displays with the same string rasterise the same pixels.
std::string GlRendererOf(EGLDisplay display) {
  const EGLContext c = CreateContext(display, /*or_throw=*/false);
  if (c == EGL_NO_CONTEXT) return "";
  std::string name;
  if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, c)) {
    if (const GLubyte* r = glGetString(GL_RENDERER)) name = reinterpret_cast<const char*>(r);
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  eglDestroyContext(display, c);
  return name;
}

// MuJoCo loads its GL entry points once per process; serialise context creation.
std::mutex& GlInitMutex() {
  static std::mutex mu;
  return mu;
}

}  // namespace

struct Renderer::Egl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;

  void MakeCurrent() {
    if (eglGetCurrentContext() == context) return;
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
      if (eglGetError() == EGL_BAD_ACCESS) {
        throw Error("rendering: this renderer's EGL context is current on another thread; call "
                    "Renderer::Release() on that thread first (one renderer per thread)");
      }
      FailEgl("eglMakeCurrent");
    }
  }
  ~Egl() {
    if (context != EGL_NO_CONTEXT) {
      if (eglGetCurrentContext() == context) eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display, context);
    }
    // The display is shared process-wide by EGL; terminating it would break other renderers.
  }
};

Renderer::Renderer(const mjModel* model, RenderConfig config, int slot)
    : config_(std::move(config)), egl_(std::make_unique<Egl>()) {
  if (config_.width <= 0 || config_.height <= 0) throw Error("rendering: image size must be positive");
  if (config_.width > model->vis.global.offwidth || config_.height > model->vis.global.offheight) {
    throw Error("rendering: " + std::to_string(config_.width) + "x" + std::to_string(config_.height) +
                " exceeds the scene's offscreen buffer " + std::to_string(model->vis.global.offwidth) + "x" +
                std::to_string(model->vis.global.offheight) + "; raise <visual><global offwidth/offheight>");
  }
  for (const std::string& name : config_.cameras) {
    const int id = mj_name2id(model, mjOBJ_CAMERA, name.c_str());
    if (id < 0) throw Error("rendering: the scene has no camera named '" + name + "'");
    camera_ids_.push_back(id);
  }
  std::lock_guard<std::mutex> lock(GlInitMutex());
  egl_->display = OpenDisplay();
  if (egl_->display == EGL_NO_DISPLAY) FailEgl("eglGetDisplay");
  // Another display for this slot, if it draws exactly what the first one draws (the same GL
  // renderer): on Mesa the surfaceless platform and the software device are two llvmpipe screens,
  // each with its own rasteriser lock (see the header).
  if (slot > 0) {
    const std::vector<EGLDisplay> others = OtherDisplays(egl_->display);
    if (const int k = slot % static_cast<int>(others.size() + 1); k > 0) {
      const std::string primary = GlRendererOf(egl_->display);
      if (!primary.empty() && GlRendererOf(others[k - 1]) == primary) {
        egl_->display = others[k - 1];
        display_index_ = k;
      }
    }
  }
  egl_->context = CreateContext(egl_->display, /*or_throw=*/true);
  egl_->MakeCurrent();

  mjv_defaultScene(&scene_);
  mjv_defaultOption(&option_);
  mjr_defaultContext(&context_);
  mjv_makeScene(model, &scene_, 1000);
  mjr_makeContext(model, &context_, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  if (context_.currentBuffer != mjFB_OFFSCREEN) throw Error("rendering: MuJoCo has no offscreen buffer; " + std::string(kEglFix));
  scene_.flags[mjRND_SHADOW] = config_.shadows;
  scene_.flags[mjRND_REFLECTION] = config_.reflections;
  scene_.flags[mjRND_SKYBOX] = config_.skybox;
}

Renderer::~Renderer() {
  if (egl_ && egl_->context != EGL_NO_CONTEXT && eglMakeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_->context)) {
    mjr_freeContext(&context_);
  }
  mjv_freeScene(&scene_);
}

std::vector<RgbImage> Renderer::Render(const mjModel* model, const mjData* data) {
  egl_->MakeCurrent();
  const mjrRect viewport = {0, 0, config_.width, config_.height};
  std::vector<RgbImage> images;
  images.reserve(camera_ids_.size());
  std::vector<unsigned char> flipped(static_cast<size_t>(config_.width) * config_.height * 3);
  for (size_t i = 0; i < camera_ids_.size(); ++i) {
    mjvCamera camera;
    mjv_defaultCamera(&camera);
    camera.type = mjCAMERA_FIXED;
    camera.fixedcamid = camera_ids_[i];
    // The geoms do not depend on the camera: one scene update, then only the camera moves
    // (the same pixels as a full update per camera: tested; ~1% of rendering's time).
    if (i == 0) {
      mjv_updateScene(model, const_cast<mjData*>(data), &option_, nullptr, &camera, mjCAT_ALL, &scene_);
    } else {
      mjv_updateCamera(model, const_cast<mjData*>(data), &camera, &scene_);
    }
    mjr_render(viewport, &scene_, &context_);
    mjr_readPixels(flipped.data(), nullptr, viewport, &context_);
    // OpenGL's first row is the bottom one.
    RgbImage img(config_.width, config_.height);
    const size_t row = static_cast<size_t>(config_.width) * 3;
    for (int y = 0; y < config_.height; ++y) {
      std::memcpy(img.pixels.data() + y * row, flipped.data() + (config_.height - 1 - y) * row, row);
    }
    images.push_back(std::move(img));
  }
  return images;
}

void Renderer::Release() {
  if (eglGetCurrentContext() == egl_->context) {
    eglMakeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
}

std::string Renderer::GlVersion() {
  egl_->MakeCurrent();
  const GLubyte* v = glGetString(GL_VERSION);
  std::string text = v ? reinterpret_cast<const char*>(v) : "unknown";
  Release();
  return text;
}

std::string Renderer::Vendor() const {
  const char* v = eglQueryString(egl_->display, EGL_VENDOR);
  return v ? v : "unknown";
}

}  // namespace lcagent
