#include "tdes/viz/scene_renderer.h"

#include <algorithm>
#include <cstring>

#include "tdes/core/error.h"

namespace tdes {

namespace {

constexpr int kMaxSceneGeoms = 2000;

std::string CameraNames(const mjModel* m) {
  std::string names;
  for (int i = 0; i < m->ncam; ++i) {
    if (!names.empty()) names += ", ";
    names += mj_id2name(m, mjOBJ_CAMERA, i);
  }
  return names.empty() ? "none" : names;
}

// overlay text at about 1/30 of the frame height
int FontScale(int height) {
  if (height < 400) return mjFONTSCALE_50;
  if (height < 800) return mjFONTSCALE_100;
  return mjFONTSCALE_150;
}

}  // namespace

int PoseSize(const mjModel* m) { return m->nq + 7 * m->nmocap; }

void CapturePose(const mjModel* m, const mjData* d, std::span<double> pose) {
  double* p = pose.data();
  p = std::copy_n(d->qpos, m->nq, p);
  p = std::copy_n(d->mocap_pos, 3 * m->nmocap, p);
  std::copy_n(d->mocap_quat, 4 * m->nmocap, p);
}

SceneRenderer::SceneRenderer(const mjModel* model, const std::string& camera, RenderSize size,
                             Quality quality)
    : size_(size) {
  if (size.width < 1 || size.height < 1 || size.width > kMaxRenderSize ||
      size.height > kMaxRenderSize) {
    throw UsageError("frame size " + std::to_string(size.width) + "x" +
                     std::to_string(size.height) + " is outside 1.." +
                     std::to_string(kMaxRenderSize) + " per side");
  }
  const int camera_id = mj_name2id(model, mjOBJ_CAMERA, camera.c_str());
  if (camera_id < 0) {
    throw UsageError("unknown camera '" + camera + "' (valid: " + CameraNames(model) + ")");
  }
  gl_ = std::make_unique<HeadlessGl>();
  model_.reset(mj_copyModel(nullptr, model));
  if (!model_) throw RuntimeError("mj_copyModel failed");
  // the offscreen buffer is exactly the frame
  model_->vis.global.offwidth = size.width;
  model_->vis.global.offheight = size.height;
  model_->vis.quality.offsamples = quality == Quality::kFine ? 4 : 0;
  data_ = MakeData(model_.get());
  mj_forward(model_.get(), data_.get());

  mjv_defaultCamera(&camera_);
  camera_.type = mjCAMERA_FIXED;
  camera_.fixedcamid = camera_id;
  mjv_defaultOption(&option_);
  option_.geomgroup[kRobotGroup] = 1;
  mjv_defaultScene(&scene_);
  mjv_makeScene(model_.get(), &scene_, kMaxSceneGeoms);
  scene_.flags[mjRND_SHADOW] = quality == Quality::kFine ? 1 : 0;
  mjr_defaultContext(&context_);
  mjr_makeContext(model_.get(), &context_, FontScale(size.height));
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  if (context_.currentBuffer != mjFB_OFFSCREEN || context_.offWidth < size.width ||
      context_.offHeight < size.height) {
    mjr_freeContext(&context_);
    mjv_freeScene(&scene_);
    throw UsageError("the offscreen buffer cannot hold " + std::to_string(size.width) + "x" +
                     std::to_string(size.height) + " frames");
  }
  pixels_.resize(static_cast<std::size_t>(size.width) * size.height * 3);
}

SceneRenderer::~SceneRenderer() {
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
}

void SceneRenderer::SetPose(std::span<const double> pose) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  if (static_cast<int>(pose.size()) != PoseSize(m)) {
    throw RuntimeError("SetPose: " + std::to_string(pose.size()) + " values for a pose of " +
                       std::to_string(PoseSize(m)));
  }
  const double* p = pose.data();
  std::copy_n(p, m->nq, d->qpos);
  std::copy_n(p + m->nq, 3 * m->nmocap, d->mocap_pos);
  std::copy_n(p + m->nq + 3 * m->nmocap, 4 * m->nmocap, d->mocap_quat);
  mj_forward(m, d);
}

void SceneRenderer::SetGroupVisible(int group, bool visible) {
  if (group < 0 || group >= mjNGROUP) throw UsageError("no geom group " + std::to_string(group));
  option_.geomgroup[group] = visible ? 1 : 0;
}

Image SceneRenderer::Render(const std::string& overlay_names, const std::string& overlay_values) {
  const mjrRect viewport = {0, 0, size_.width, size_.height};
  mjv_updateScene(model_.get(), data_.get(), &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
  mjr_render(viewport, &scene_, &context_);
  if (!overlay_names.empty()) {
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, overlay_names.c_str(),
                overlay_values.c_str(), &context_);
  }
  mjr_readPixels(pixels_.data(), nullptr, viewport, &context_);
  // OpenGL reads bottom-up; images are top-down
  Image image{size_.width, size_.height, std::vector<std::uint8_t>(pixels_.size())};
  const std::size_t stride = static_cast<std::size_t>(size_.width) * 3;
  for (int y = 0; y < size_.height; ++y) {
    std::memcpy(image.rgb.data() + y * stride, pixels_.data() + (size_.height - 1 - y) * stride,
                stride);
  }
  return image;
}

}  // namespace tdes
