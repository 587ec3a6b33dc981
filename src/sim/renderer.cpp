#include "sim/renderer.h"

#include "sim/depth_image.h"
#include "sim/mujoco_errors.h"

// No X11 types from the EGL headers: we only use the surfaceless platform.
#ifndef EGL_NO_X11
#define EGL_NO_X11
#endif
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <dlfcn.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <mutex>
#include <stdexcept>

#ifndef EGL_PLATFORM_SURFACELESS_MESA
#define EGL_PLATFORM_SURFACELESS_MESA 0x31DD
#endif

namespace sag::sim {

namespace {

// Why EGL and OSMesa are dlopen()ed instead of linked: MuJoCo 2.2 resolves GL functions once per process,
// through the first of eglGetProcAddress / OSMesaGetProcAddress / glXGetProcAddressARB that is visible in
// the global symbol table. A linked libEGL would therefore always win, and GL calls made in an OSMesa
// context would go to GLVND's dispatch stubs (nothing current there): the OSMesa fallback could never work.
// So libEGL is opened RTLD_LOCAL and promoted to RTLD_GLOBAL only once its context works, and libOSMesa is
// opened RTLD_GLOBAL only when it is used.
struct EglApi {
  void* lib = nullptr;
  PFNEGLGETPLATFORMDISPLAYPROC GetPlatformDisplay = nullptr;
  PFNEGLGETDISPLAYPROC GetDisplay = nullptr;
  PFNEGLINITIALIZEPROC Initialize = nullptr;
  PFNEGLBINDAPIPROC BindAPI = nullptr;
  PFNEGLCHOOSECONFIGPROC ChooseConfig = nullptr;
  PFNEGLCREATECONTEXTPROC CreateContext = nullptr;
  PFNEGLDESTROYCONTEXTPROC DestroyContext = nullptr;
  PFNEGLMAKECURRENTPROC MakeCurrent = nullptr;
  PFNEGLGETCURRENTCONTEXTPROC GetCurrentContext = nullptr;
  PFNEGLGETERRORPROC GetError = nullptr;
  PFNEGLRELEASETHREADPROC ReleaseThread = nullptr;
  PFNEGLGETPROCADDRESSPROC GetProcAddress = nullptr;
  PFNEGLQUERYDEVICESEXTPROC QueryDevices = nullptr;           // EGL_EXT_device_enumeration, optional
  PFNEGLQUERYDEVICESTRINGEXTPROC QueryDeviceString = nullptr;  // EGL_EXT_device_query, optional
};

struct OsMesaApi {
  void* lib = nullptr;
  OSMesaContext (*CreateContextExt)(GLenum, GLint, GLint, GLint, OSMesaContext) = nullptr;
  GLboolean (*MakeCurrent)(OSMesaContext, void*, GLenum, GLsizei, GLsizei) = nullptr;
  OSMesaContext (*GetCurrentContext)() = nullptr;
  void (*DestroyContext)(OSMesaContext) = nullptr;
  void* (*GetProcAddress)(const char*) = nullptr;
};

template <typename F>
bool loadSym(void* lib, const char* name, F& f) {
  f = reinterpret_cast<F>(dlsym(lib, name));
  return f != nullptr;
}

void* openFirst(std::initializer_list<const char*> names, int flags, std::string& err) {
  for (const char* n : names)
    if (void* h = dlopen(n, flags)) return h;
  const char* e = dlerror();
  err = std::string("cannot dlopen ") + *names.begin() + (e ? std::string(" (") + e + ")" : std::string());
  return nullptr;
}

// All state below is process-wide and guarded by g_mutex: EGL displays are per-process singletons (never
// terminated: see releaseLocked), and MuJoCo binds GL entry points once per process, so the
// first backend that works is kept for every later Renderer.
std::mutex g_mutex;
EglApi g_egl;
OsMesaApi g_osm;
const char* g_backend_in_use = nullptr;  // "egl" / "osmesa" once a context worked
int g_gpu = 0;                           // an EGL GPU device: 0 not tried yet, 1 in use, -1 none that works

// The first EGL device with a DRM node (a GPU: Mesa's software device has none), or EGL_NO_DEVICE_EXT.
// SAG_EGL_DEVICE=0 skips the search (the surfaceless platform, llvmpipe, even where a GPU exists).
EGLDeviceEXT findGpuDevice(std::string& drm_file) {
  const char* env = std::getenv("SAG_EGL_DEVICE");
  if ((env && std::strcmp(env, "0") == 0) || !g_egl.QueryDevices || !g_egl.QueryDeviceString ||
      !g_egl.GetPlatformDisplay)
    return EGL_NO_DEVICE_EXT;
  EGLDeviceEXT devices[16];
  EGLint n = 0;
  if (!g_egl.QueryDevices(16, devices, &n)) return EGL_NO_DEVICE_EXT;
  for (EGLint i = 0; i < n; ++i) {
    const char* ext = g_egl.QueryDeviceString(devices[i], EGL_EXTENSIONS);
    if (!ext || !std::strstr(ext, "EGL_EXT_device_drm") || std::strstr(ext, "EGL_MESA_device_software")) continue;
    const char* file = g_egl.QueryDeviceString(devices[i], EGL_DRM_DEVICE_FILE_EXT);
    drm_file = file ? file : "";
    return devices[i];
  }
  return EGL_NO_DEVICE_EXT;
}

std::string loadEgl() {
  if (g_egl.lib) return {};
  std::string err;
  void* lib = openFirst({"libEGL.so.1", "libEGL.so"}, RTLD_NOW | RTLD_LOCAL, err);
  if (!lib) return err;
  EglApi a;
  a.lib = lib;
  const bool ok = loadSym(lib, "eglGetDisplay", a.GetDisplay) && loadSym(lib, "eglInitialize", a.Initialize) &&
                  loadSym(lib, "eglBindAPI", a.BindAPI) &&
                  loadSym(lib, "eglChooseConfig", a.ChooseConfig) &&
                  loadSym(lib, "eglCreateContext", a.CreateContext) &&
                  loadSym(lib, "eglDestroyContext", a.DestroyContext) &&
                  loadSym(lib, "eglMakeCurrent", a.MakeCurrent) &&
                  loadSym(lib, "eglGetCurrentContext", a.GetCurrentContext) &&
                  loadSym(lib, "eglGetError", a.GetError) && loadSym(lib, "eglReleaseThread", a.ReleaseThread) &&
                  loadSym(lib, "eglGetProcAddress", a.GetProcAddress);
  if (!ok) return "libEGL lacks EGL 1.4 entry points";
  loadSym(lib, "eglGetPlatformDisplay", a.GetPlatformDisplay);  // EGL 1.5, optional
  a.QueryDevices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(a.GetProcAddress("eglQueryDevicesEXT"));
  a.QueryDeviceString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(a.GetProcAddress("eglQueryDeviceStringEXT"));
  g_egl = a;  // the library stays loaded for the process: Mesa's drivers do not like being unloaded
  return {};
}

std::string loadOsMesa() {
  if (g_osm.lib) return {};
  std::string err;
  void* lib = openFirst({"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"}, RTLD_NOW | RTLD_GLOBAL, err);
  if (!lib) return err;
  OsMesaApi a;
  a.lib = lib;
  const bool ok = loadSym(lib, "OSMesaCreateContextExt", a.CreateContextExt) &&
                  loadSym(lib, "OSMesaMakeCurrent", a.MakeCurrent) &&
                  loadSym(lib, "OSMesaGetCurrentContext", a.GetCurrentContext) &&
                  loadSym(lib, "OSMesaDestroyContext", a.DestroyContext) &&
                  loadSym(lib, "OSMesaGetProcAddress", a.GetProcAddress);
  if (!ok) return "libOSMesa lacks OSMesaCreateContextExt/MakeCurrent/DestroyContext";
  g_osm = a;
  return {};
}

std::string eglErrorString(const char* call) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "%s failed (EGL error 0x%04X)", call,
                g_egl.GetError ? static_cast<unsigned>(g_egl.GetError()) : 0u);
  return buf;
}

// mju_error() normally prints, waits for Enter and exits; while the GL resources are created it throws.
}  // namespace

struct Renderer::Gl {
  enum class Kind { None, Egl, OsMesa } kind = Kind::None;
  EGLDisplay dpy = EGL_NO_DISPLAY;
  EGLContext ctx = EGL_NO_CONTEXT;
  OSMesaContext osm = nullptr;
  bool gpu = false;  // an EGL GPU device, not the surfaceless (software) platform
  std::vector<uint8_t> osm_buffer;  // OSMesa needs a colour buffer to bind; MuJoCo renders into its own FBO
  int osm_w = 0, osm_h = 0;

  // Returns an empty string on success, otherwise why EGL could not be used. Caller holds g_mutex.
  std::string tryEgl() {
    if (std::string e = loadEgl(); !e.empty()) return e;
    kind = Kind::Egl;
    // A GPU first, where there is one (issue 12); once none worked, the process stays with llvmpipe.
    if (g_gpu >= 0) {
      std::string drm;
      const EGLDeviceEXT dev = findGpuDevice(drm);
      if (dev != EGL_NO_DEVICE_EXT) {
        dpy = g_egl.GetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, dev, nullptr);
        if (dpy != EGL_NO_DISPLAY && contextOn().empty()) {
          g_gpu = 1;
          gpu = true;
          return promoteEgl();
        }
        releaseLocked();  // back to a clean state for the surfaceless display
        kind = Kind::Egl;
      }
      if (g_gpu == 0) g_gpu = -1;
    }
    if (g_egl.GetPlatformDisplay)
      dpy = g_egl.GetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (dpy == EGL_NO_DISPLAY) {
      // libEGL without EGL 1.5 platform displays: Mesa honours EGL_PLATFORM for eglGetDisplay.
      setenv("EGL_PLATFORM", "surfaceless", 0);
      dpy = g_egl.GetDisplay(EGL_DEFAULT_DISPLAY);
    }
    if (dpy == EGL_NO_DISPLAY) return eglErrorString("eglGetPlatformDisplay(SURFACELESS_MESA)/eglGetDisplay");
    if (std::string e = contextOn(); !e.empty()) return e;
    return promoteEgl();
  }

  // A desktop-GL context on dpy, made current. Caller holds g_mutex.
  std::string contextOn() {
    EGLint major = 0, minor = 0;
    if (!g_egl.Initialize(dpy, &major, &minor)) return eglErrorString("eglInitialize");
    if (!g_egl.BindAPI(EGL_OPENGL_API)) return eglErrorString("eglBindAPI(EGL_OPENGL_API)");
    // No surface is ever created, so the surface type is irrelevant (0 matches every config).
    const EGLint cfg_attr[] = {EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8,
                               EGL_DEPTH_SIZE, 24, EGL_STENCIL_SIZE, 8, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                               EGL_SURFACE_TYPE, 0, EGL_NONE};
    EGLConfig cfg = nullptr;
    EGLint ncfg = 0;
    if (!g_egl.ChooseConfig(dpy, cfg_attr, &cfg, 1, &ncfg)) return eglErrorString("eglChooseConfig");
    if (ncfg < 1) return "eglChooseConfig found no RGBA8/depth24 desktop-GL config";
    // Default attributes give a compatibility-profile context: MuJoCo 2.2 uses fixed-function GL.
    ctx = g_egl.CreateContext(dpy, cfg, EGL_NO_CONTEXT, nullptr);
    if (ctx == EGL_NO_CONTEXT) return eglErrorString("eglCreateContext(desktop GL)");
    if (!g_egl.MakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx))
      return eglErrorString("eglMakeCurrent(EGL_NO_SURFACE)");
    return {};
  }

  std::string promoteEgl() {
    // Works: make eglGetProcAddress globally visible, so that MuJoCo (which looks for it first) binds GL
    // through EGL even if libOSMesa or libGLX are loaded too.
    const int promote = RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL;
    if (!dlopen("libEGL.so.1", promote) && !dlopen("libEGL.so", promote))
      return "cannot make libEGL global for MuJoCo's GL loader";
    return {};
  }

  // Caller holds g_mutex.
  std::string tryOsMesa(int w, int h) {
    if (dlsym(RTLD_DEFAULT, "eglGetProcAddress"))
      return "libEGL is loaded globally (linked into the program?), so MuJoCo 2.2 would bind GL through "
             "EGL, not OSMesa";
    if (std::string e = loadOsMesa(); !e.empty()) return e;
    osm = g_osm.CreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (!osm) return "OSMesaCreateContextExt(OSMESA_RGBA, depth 24, stencil 8) returned null";
    kind = Kind::OsMesa;
    osm_w = w;
    osm_h = h;
    osm_buffer.assign(static_cast<size_t>(w) * h * 4, 0);
    if (!g_osm.MakeCurrent(osm, osm_buffer.data(), GL_UNSIGNED_BYTE, w, h)) return "OSMesaMakeCurrent failed";
    return {};
  }

  void makeCurrent() {
    if (kind == Kind::Egl) {
      if (g_egl.GetCurrentContext() != ctx) g_egl.MakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx);
    } else if (kind == Kind::OsMesa) {
      if (g_osm.GetCurrentContext() != osm)
        g_osm.MakeCurrent(osm, osm_buffer.data(), GL_UNSIGNED_BYTE, osm_w, osm_h);
    }
  }

  void release() {
    std::lock_guard<std::mutex> lock(g_mutex);
    releaseLocked();
  }

  void releaseLocked() {
    if (kind == Kind::Egl) {
      if (ctx != EGL_NO_CONTEXT) {
        if (g_egl.GetCurrentContext() == ctx)
          g_egl.MakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        g_egl.DestroyContext(dpy, ctx);
      }
      ctx = EGL_NO_CONTEXT;
      // The display stays initialised for the process (no eglTerminate): terminating unloads Mesa's driver,
      // which the next Renderer loads again, and the driver's per-thread allocations then belong to an unloaded
      // library that LeakSanitizer can neither name nor suppress (scripts/asan.supp).
      g_egl.ReleaseThread();
      dpy = EGL_NO_DISPLAY;
    } else if (kind == Kind::OsMesa) {
      if (osm) {
        if (g_osm.GetCurrentContext() == osm) g_osm.MakeCurrent(nullptr, nullptr, 0, 0, 0);
        g_osm.DestroyContext(osm);
      }
      osm = nullptr;
      osm_buffer.clear();
      osm_buffer.shrink_to_fit();
    }
    kind = Kind::None;
  }
};

Renderer::Renderer(const mjModel* m, int max_width, int max_height, int multisamples)
    : gl_(std::make_unique<Gl>()), m_(m), max_w_(max_width), max_h_(max_height) {
  if (!m) throw std::invalid_argument("Renderer: null mjModel");
  if (max_width <= 0 || max_height <= 0)
    throw std::invalid_argument("Renderer: max size must be positive, got " + std::to_string(max_width) + "x" +
                                std::to_string(max_height));
  // Check before creating any GL state: MuJoCo sizes its offscreen FBO from the model.
  if (max_width > m->vis.global.offwidth || max_height > m->vis.global.offheight)
    throw std::runtime_error("Renderer: requested " + std::to_string(max_width) + "x" +
                             std::to_string(max_height) + " exceeds the model's offscreen buffer " +
                             std::to_string(m->vis.global.offwidth) + "x" +
                             std::to_string(m->vis.global.offheight) +
                             " (raise <visual><global offwidth/offheight>)");

  openGl();
  makeMujocoContext(multisamples);
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_backend_in_use = backend();
  }
  // What draws: llvmpipe, softpipe or a GPU's name (glGetString through the backend's loader).
  using GetString = const unsigned char* (*)(unsigned);
  auto get_string = reinterpret_cast<GetString>(
      gl_->kind == Gl::Kind::Egl ? reinterpret_cast<void*>(g_egl.GetProcAddress("glGetString"))
                                 : g_osm.GetProcAddress("glGetString"));
  const unsigned char* name = get_string ? get_string(0x1F01 /* GL_RENDERER */) : nullptr;
  device_ = name ? reinterpret_cast<const char*>(name) : "unknown";

  findDirectReadback();
  setDirectReadback(true);
}

// An offscreen OpenGL context: EGL surfaceless, else OSMesa (SAG_GL forces one).
void Renderer::openGl() {
  const char* force = std::getenv("SAG_GL");
  std::string want = force ? force : "";
  if (!want.empty() && want != "egl" && want != "osmesa")
    throw std::runtime_error("Renderer: SAG_GL must be 'egl' or 'osmesa', got '" + want + "'");
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    // MuJoCo keeps the GL entry points of the first context for the whole process.
    if (g_backend_in_use) {
      if (!want.empty() && want != g_backend_in_use)
        throw std::runtime_error("Renderer: SAG_GL=" + want + " but this process already renders with " +
                                 g_backend_in_use + " (MuJoCo binds GL once per process)");
      want = g_backend_in_use;
    }
    std::string egl_err = "not tried (SAG_GL=osmesa)", osm_err = "not tried (SAG_GL=egl)";
    bool ok = false;
    if (want != "osmesa") {
      egl_err = gl_->tryEgl();
      ok = egl_err.empty();
      if (!ok) gl_->releaseLocked();
    }
    if (!ok && want != "egl") {
      osm_err = gl_->tryOsMesa(max_w_, max_h_);
      ok = osm_err.empty();
      if (!ok) gl_->releaseLocked();
    }
    if (!ok)
      throw std::runtime_error("Renderer: no offscreen OpenGL context. EGL surfaceless: " + egl_err +
                               ". OSMesa: " + osm_err + ".");
  }

}

// MuJoCo's render context on it, with `multisamples` (-1: the model's) and the offscreen buffer current.
void Renderer::makeMujocoContext(int multisamples) {
  const mjModel* m = m_;
  const int max_width = max_w_, max_height = max_h_;
  mjr_defaultContext(&con_);
  try {
    MujocoErrorsThrow trap;
    if (multisamples >= 0 && multisamples != m->vis.quality.offsamples) {
      // mjr_makeContext takes the sample count from the model: hand it a shallow copy (it keeps no pointer).
      auto tweaked = std::make_unique<mjModel>(*m);
      tweaked->vis.quality.offsamples = multisamples;
      mjr_makeContext(tweaked.get(), &con_, mjFONTSCALE_100);
    } else {
      mjr_makeContext(m, &con_, mjFONTSCALE_100);
    }
    context_made_ = true;
    mjr_setBuffer(mjFB_OFFSCREEN, &con_);
    if (con_.currentBuffer != mjFB_OFFSCREEN) throw std::runtime_error("MuJoCo offscreen framebuffer unavailable");
    if (con_.offWidth < max_width || con_.offHeight < max_height)
      throw std::runtime_error("MuJoCo offscreen buffer is " + std::to_string(con_.offWidth) + "x" +
                               std::to_string(con_.offHeight) + ", smaller than requested");
  } catch (const std::exception& e) {
    // A throwing constructor skips the destructor: free by hand.
    const std::string which = backend();
    if (context_made_) mjr_freeContext(&con_);
    gl_->release();
    throw std::runtime_error("Renderer (" + which + "): " + e.what());
  }
}

void Renderer::findDirectReadback() {
  // The direct readback, where the offscreen buffer is single-sampled RGBA8 + depth 24 / stencil 8 (MuJoCo's
  // offscreen FBO; with MSAA, mjr_readPixels first resolves it into another).
  const auto proc = [this](const char* name) {
    return gl_->kind == Gl::Kind::Egl ? reinterpret_cast<void*>(g_egl.GetProcAddress(name)) : g_osm.GetProcAddress(name);
  };
  using AttachmentParam = void (*)(unsigned, unsigned, unsigned, int*);
  auto attachment_param = reinterpret_cast<AttachmentParam>(proc("glGetFramebufferAttachmentParameteriv"));
  auto read_pixels = reinterpret_cast<decltype(read_pixels_)>(proc("glReadPixels"));
  if (con_.offSamples == 0 && attachment_param && read_pixels) {
    int red = 0, alpha = 0, depth = 0, stencil = 0;
    attachment_param(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_FRAMEBUFFER_ATTACHMENT_RED_SIZE, &red);
    attachment_param(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_FRAMEBUFFER_ATTACHMENT_ALPHA_SIZE, &alpha);
    attachment_param(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_FRAMEBUFFER_ATTACHMENT_DEPTH_SIZE, &depth);
    attachment_param(GL_FRAMEBUFFER, GL_STENCIL_ATTACHMENT, GL_FRAMEBUFFER_ATTACHMENT_STENCIL_SIZE, &stencil);
    if (red == 8 && alpha == 8 && depth == 24 && stencil == 8) read_pixels_ = read_pixels;
  }
}

void Renderer::setDirectReadback(bool on) {
  direct_ = on && read_pixels_;
  const size_t n = static_cast<size_t>(max_w_) * max_h_;
  if (direct_) {
    rgba_bottom_up_.resize(4 * n);
    depth_stencil_.resize(n);
  } else {
    rgb_bottom_up_.resize(3 * n);
    depth_raw_.resize(n);
  }
}

Renderer::~Renderer() {
  if (gl_ && gl_->kind != Gl::Kind::None) gl_->makeCurrent();  // mjr_freeContext deletes GL objects
  if (context_made_) mjr_freeContext(&con_);
  if (gl_) gl_->release();
}

const char* Renderer::backend() const { return gl_->kind == Gl::Kind::Egl ? "egl" : "osmesa"; }

bool Renderer::gpu() const { return gl_->gpu; }

void Renderer::makeCurrent() { gl_->makeCurrent(); }

CameraIntrinsics Renderer::intrinsics(int cam_id, int width, int height) const {
  if (cam_id < 0 || cam_id >= m_->ncam)
    throw std::out_of_range("Renderer::intrinsics: camera id " + std::to_string(cam_id) + " not in model");
  return vision::cameraIntrinsics(m_, cam_id, width, height);
}

void Renderer::checkSize(int width, int height, const char* what) const {
  if (width <= 0 || height <= 0 || width > max_w_ || height > max_h_)
    throw std::invalid_argument(std::string("Renderer::") + what + ": size " + std::to_string(width) + "x" +
                                std::to_string(height) + " outside 1.." + std::to_string(max_w_) + "x" +
                                std::to_string(max_h_));
}

void Renderer::readBack(int width, int height, uint8_t* rgb_top_down, float* depth_top_down) {
  if (direct_) {
    // mjr_render leaves the single-sampled offscreen FBO bound for reading (mjr_setBuffer).
    read_pixels_(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba_bottom_up_.data());
    rgbFromRgbaRows(rgba_bottom_up_.data(), width, height, rgb_top_down);
    if (!depth_top_down) return;
    read_pixels_(0, 0, width, height, GL_DEPTH_STENCIL, GL_UNSIGNED_INT_24_8, depth_stencil_.data());
    depthFromDepthStencil(m_, depth_stencil_.data(), width, height, depth_top_down);
    return;
  }
  const mjrRect vp{0, 0, width, height};
  mjr_readPixels(rgb_bottom_up_.data(), depth_top_down ? depth_raw_.data() : nullptr, vp, &con_);
  flipRows(rgb_bottom_up_.data(), width, height, rgb_top_down);
  if (depth_top_down) depthFromBuffer(m_, depth_raw_.data(), width, height, depth_top_down);
}

void Renderer::renderCamera(const mjData* d, int cam_id, int width, int height, RgbdFrame& out) {
  checkSize(width, height, "renderCamera");
  if (cam_id < 0 || cam_id >= m_->ncam)
    throw std::out_of_range("Renderer::renderCamera: camera id " + std::to_string(cam_id) + " not in model");
  if (!cam_scene_) cam_scene_ = std::make_unique<CameraScene>(m_);
  cam_scene_->update(d, cam_id);
  renderCamera(*cam_scene_, width, height, out);
}

void Renderer::renderCamera(CameraScene& scene, int width, int height, RgbdFrame& out) {
  checkSize(width, height, "renderCamera");
  if (scene.m_ != m_ || scene.cam_id_ < 0)
    throw std::invalid_argument("Renderer::renderCamera: the scene is of another model or was never updated");
  gl_->makeCurrent();
  last_culled_ = culling_ ? cullOutsideFrustum(m_, scene.scn_, static_cast<double>(width) / height) : 0;
  const mjrRect vp{0, 0, width, height};
  mjr_render(vp, &scene.scn_, &con_);
  const size_t n = static_cast<size_t>(width) * height;
  if (out.width != width || out.height != height || out.rgb.size() != 3 * n || out.depth_m.size() != n) {
    out.width = width;
    out.height = height;
    out.rgb.resize(3 * n);
    out.depth_m.resize(n);
  }
  readBack(width, height, out.rgb.data(), out.depth_m.data());
}

void Renderer::renderSegmentation(const mjData* d, int cam_id, int width, int height, std::vector<int>& geom_id) {
  checkSize(width, height, "renderSegmentation");
  if (cam_id < 0 || cam_id >= m_->ncam)
    throw std::out_of_range("Renderer::renderSegmentation: camera id " + std::to_string(cam_id) + " not in model");
  if (!cam_scene_) cam_scene_ = std::make_unique<CameraScene>(m_);
  cam_scene_->update(d, cam_id);
  mjvScene& scn = cam_scene_->scn_;
  gl_->makeCurrent();
  last_culled_ = culling_ ? cullOutsideFrustum(m_, scn, static_cast<double>(width) / height) : 0;
  // The scene id of each geom left after culling (culling compacts the array, each keeps its segid).
  std::vector<int> geom_of_segid(scn.maxgeom + 1, -1);
  for (int i = 0; i < scn.ngeom; ++i) {
    const mjvGeom& g = scn.geoms[i];
    if (g.segid >= 0 && g.segid < scn.maxgeom && g.objtype == mjOBJ_GEOM) geom_of_segid[g.segid] = g.objid;
  }
  scn.flags[mjRND_SEGMENT] = 1;
  scn.flags[mjRND_IDCOLOR] = 1;
  mjr_render(mjrRect{0, 0, width, height}, &scn, &con_);
  scn.flags[mjRND_SEGMENT] = 0;
  scn.flags[mjRND_IDCOLOR] = 0;
  std::vector<uint8_t> rgb(3 * static_cast<size_t>(width) * height);
  readBack(width, height, rgb.data(), nullptr);
  geom_id.assign(static_cast<size_t>(width) * height, -1);
  for (size_t k = 0; k < geom_id.size(); ++k) {
    const int id = rgb[3 * k] + (rgb[3 * k + 1] << 8) + (rgb[3 * k + 2] << 16) - 1;  // segid + 1, 0: background
    if (id >= 0 && id < scn.maxgeom) geom_id[k] = geom_of_segid[id];
  }
}

void Renderer::renderView(const mjData* d, const FreeView& v, int width, int height,
                          std::vector<uint8_t>& rgb_top_down) {
  renderViewImpl(d, v, width, height, rgb_top_down, nullptr);
}

int Renderer::renderView(const mjData* d, const FreeView& v, int width, int height,
                         std::vector<uint8_t>& rgb_top_down, const ViewMarkers& markers) {
  return renderViewImpl(d, v, width, height, rgb_top_down, &markers);
}

int Renderer::renderViewImpl(const mjData* d, const FreeView& v, int width, int height,
                             std::vector<uint8_t>& rgb_top_down, const ViewMarkers* markers) {
  checkSize(width, height, "renderView");
  if (!view_scene_) view_scene_ = std::make_unique<ViewScene>(m_);
  const int drawn = view_scene_->update(d, v, markers);
  renderView(*view_scene_, width, height, rgb_top_down);
  return drawn;
}

void Renderer::renderView(ViewScene& scene, int width, int height, std::vector<uint8_t>& rgb_top_down) {
  checkSize(width, height, "renderView");
  if (scene.m_ != m_ || !scene.updated_)
    throw std::invalid_argument("Renderer::renderView: the scene is of another model or was never updated");
  gl_->makeCurrent();
  last_culled_ = culling_ ? cullOutsideFrustum(m_, scene.scn_, static_cast<double>(width) / height) : 0;
  const mjrRect vp{0, 0, width, height};
  mjr_render(vp, &scene.scn_, &con_);
  rgb_top_down.resize(3 * static_cast<size_t>(width) * height);
  readBack(width, height, rgb_top_down.data(), nullptr);
}

}  // namespace sag::sim
