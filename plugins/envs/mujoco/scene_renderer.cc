// SPDX-License-Identifier: MIT
// Offscreen MuJoCo rendering: mjv scene update, mjr render into the offscreen buffer, pixels
// read back and flipped to top-down rows.
#include "scene_renderer.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "offscreen_gl.h"

namespace xplore::mujoco {
namespace {

int even_size(int n) { return std::clamp(n, 16, 4096) & ~1; }

}  // namespace

SceneRenderer::SceneRenderer(mjModel* model, CameraView view) : model_(model), view_(view) {
  mjv_defaultScene(&scene_);
  mjv_defaultCamera(&camera_);
  mjv_defaultOption(&option_);
  mjr_defaultContext(&context_);
  camera_.type = mjCAMERA_FREE;  // MuJoCo's tracking camera smooths over frames; we do not
  std::copy(std::begin(view_.lookat), std::end(view_.lookat), camera_.lookat);
  camera_.distance = view_.distance;
  camera_.azimuth = view_.azimuth;
  camera_.elevation = view_.elevation;
  mjv_makeScene(model_, &scene_, 2000);
}

SceneRenderer::~SceneRenderer() {
  if (has_context_) {
    try {
      OffscreenGl::Scope gl;
      mjr_freeContext(&context_);
    } catch (...) {
      // no GL now means none was made either; nothing to free
    }
  }
  mjv_freeScene(&scene_);
}

void SceneRenderer::make_context(int width, int height) {
  if (has_context_ && context_.offWidth >= width && context_.offHeight >= height) return;
  if (has_context_) mjr_freeContext(&context_);
  model_->vis.global.offwidth = std::max(model_->vis.global.offwidth, width);
  model_->vis.global.offheight = std::max(model_->vis.global.offheight, height);
  mjr_makeContext(model_, &context_, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  has_context_ = true;
}

void SceneRenderer::render(mjData* data, int width, int height, std::span<const Marker> markers, Frame& frame) {
  width = even_size(width);
  height = even_size(height);
  OffscreenGl::Scope gl;
  make_context(width, height);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  if (view_.track_body >= 0) {
    camera_.lookat[0] = data->xpos[3 * view_.track_body];
    camera_.lookat[1] = data->xpos[3 * view_.track_body + 1];
  }
  mjv_updateScene(model_, data, &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
  for (const Marker& m : markers) {
    if (scene_.ngeom >= scene_.maxgeom) break;
    const mjtNum size[3] = {m.radius, m.radius, m.radius};
    mjv_initGeom(&scene_.geoms[scene_.ngeom], mjGEOM_SPHERE, size, m.pos, nullptr, m.rgba);
    scene_.geoms[scene_.ngeom].category = mjCAT_DECOR;
    ++scene_.ngeom;
  }
  const mjrRect viewport{0, 0, width, height};
  mjr_render(viewport, &scene_, &context_);
  frame.width = width;
  frame.height = height;
  frame.rgb.resize(static_cast<std::size_t>(width) * height * 3);
  std::vector<unsigned char> bottom_up(frame.rgb.size());
  mjr_readPixels(bottom_up.data(), nullptr, viewport, &context_);
  const std::size_t row = static_cast<std::size_t>(width) * 3;
  for (int y = 0; y < height; ++y)
    std::memcpy(&frame.rgb[static_cast<std::size_t>(y) * row], &bottom_up[static_cast<std::size_t>(height - 1 - y) * row], row);
}

}  // namespace xplore::mujoco
