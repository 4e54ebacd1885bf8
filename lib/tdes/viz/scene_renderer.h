// SceneRenderer: MuJoCo's own renderer (mjv_updateScene, mjr_render, mjr_overlay) drawing a
// task's scene from one of its named cameras into the offscreen buffer of a headless context,
// read back as top-down RGB.
//
// It owns a private copy of the model (its offscreen buffer is sized to the frame) and a private
// mjData that only ever holds poses (SetState), so it never touches an env. Construct, use and
// destroy it on one thread: the GL context is current there.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "tdes/core/mujoco.h"
#include "tdes/viz/gl_context.h"
#include "tdes/viz/image.h"

namespace tdes {

// The pose a frame shows: qpos, then every mocap body's position and quaternion.
int PoseSize(const mjModel* m);
void CapturePose(const mjModel* m, const mjData* d, std::span<double> pose);

class SceneRenderer {
 public:
  // The geom group of the robot's geoms (assets/franka/panda.xml puts them in group 3, which
  // MuJoCo hides by default; the renderer shows it).
  static constexpr int kRobotGroup = 3;

  // kFast (videos): no shadows and no multisampling, the quality at which llvmpipe renders about
  // 4x faster than kFine (stills): shadows and 4x multisampling (docs/benchmarks.md).
  enum class Quality { kFast, kFine };

  // Throws UsageError for an unknown camera (listing the model's cameras) or a size outside
  // 1..kMaxRenderSize, RuntimeError when no headless GL context can be made.
  SceneRenderer(const mjModel* model, const std::string& camera, RenderSize size,
                Quality quality = Quality::kFast);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // Sets the pose to show (PoseSize values) and recomputes the kinematics.
  void SetPose(std::span<const double> pose);
  // Shows or hides a geom group (kRobotGroup hides the arm and hand).
  void SetGroupVisible(int group, bool visible);
  // Renders the current pose; a non-empty overlay is drawn top left as two columns (names and
  // values, one line each, '\n'-separated).
  Image Render(const std::string& overlay_names = "", const std::string& overlay_values = "");

  RenderSize size() const { return size_; }
  const mjModel* model() const { return model_.get(); }
  mjData* data() { return data_.get(); }

 private:
  std::unique_ptr<HeadlessGl> gl_;  // made after the arguments are checked, destroyed last
  MjModelPtr model_;
  MjDataPtr data_;
  RenderSize size_;
  mjvCamera camera_;
  mjvOption option_;
  mjvScene scene_;
  mjrContext context_;
  std::vector<std::uint8_t> pixels_;  // bottom-up, as OpenGL reads them
};

}  // namespace tdes
