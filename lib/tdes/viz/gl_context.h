// A headless OpenGL context: EGL on Mesa's surfaceless platform, desktop GL (llvmpipe, Mesa's
// software rasterizer, when there is no GPU), no window, no display server and no pbuffer.
// MuJoCo's renderer then draws into its own offscreen framebuffer (mjFB_OFFSCREEN).
#pragma once

namespace tdes {

class HeadlessGl {
 public:
  // Creates the context and makes it current on the calling thread; throws RuntimeError naming
  // the Debian package that is missing (libegl-mesa0, libgl1-mesa-dri) when EGL cannot.
  HeadlessGl();
  ~HeadlessGl();
  HeadlessGl(const HeadlessGl&) = delete;
  HeadlessGl& operator=(const HeadlessGl&) = delete;

 private:
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
};

}  // namespace tdes
