#include "tdes/viz/gl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <string>

#include "tdes/core/error.h"

namespace tdes {

namespace {

std::string EglError(const char* what) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", static_cast<unsigned>(eglGetError()));
  return std::string(what) + " (EGL error " + code + ")";
}

}  // namespace

HeadlessGl::HeadlessGl() {
  // the surfaceless platform needs neither a GPU device node nor a display server
  const auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  EGLDisplay display = EGL_NO_DISPLAY;
  if (get_platform_display != nullptr) {
    display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  }
  if (display == EGL_NO_DISPLAY) {
    throw RuntimeError(
        EglError("no EGL display on Mesa's surfaceless platform: install Debian's "
                 "libegl-mesa0"));
  }
  EGLint major = 0, minor = 0;
  if (eglInitialize(display, &major, &minor) != EGL_TRUE) {
    throw RuntimeError(
        EglError("EGL cannot start Mesa's renderer: install Debian's "
                 "libgl1-mesa-dri"));
  }
  display_ = display;
  const EGLint attributes[] = {EGL_RED_SIZE,
                               8,
                               EGL_GREEN_SIZE,
                               8,
                               EGL_BLUE_SIZE,
                               8,
                               EGL_ALPHA_SIZE,
                               8,
                               EGL_DEPTH_SIZE,
                               24,
                               EGL_STENCIL_SIZE,
                               8,
                               EGL_SURFACE_TYPE,
                               EGL_PBUFFER_BIT,
                               EGL_RENDERABLE_TYPE,
                               EGL_OPENGL_BIT,
                               EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  if (eglChooseConfig(display, attributes, &config, 1, &count) != EGL_TRUE || count < 1) {
    eglTerminate(display);
    throw RuntimeError(
        EglError("EGL offers no desktop OpenGL config: install Debian's "
                 "libgl1-mesa-dri"));
  }
  // MuJoCo 2.2 renders with desktop (compatibility) OpenGL, not GLES
  eglBindAPI(EGL_OPENGL_API);
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, nullptr);
  if (context == EGL_NO_CONTEXT) {
    eglTerminate(display);
    throw RuntimeError(
        EglError("EGL cannot create an OpenGL context: install Debian's "
                 "libgl1-mesa-dri"));
  }
  if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) != EGL_TRUE) {
    eglDestroyContext(display, context);
    eglTerminate(display);
    throw RuntimeError(
        EglError("EGL cannot make a surfaceless context current (Mesa's "
                 "EGL_KHR_surfaceless_context): install Debian's libegl-mesa0"));
  }
  context_ = context;
}

HeadlessGl::~HeadlessGl() {
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(display_, context_);
  eglTerminate(display_);
}

}  // namespace tdes
