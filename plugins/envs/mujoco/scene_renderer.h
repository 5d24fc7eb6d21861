// SPDX-License-Identifier: MIT
// Draws a MuJoCo model's current state into an RGB frame, offscreen, from a chosen camera,
// with optional marker spheres (a Fetch goal).
#pragma once

#include <mujoco/mujoco.h>

#include <span>

#include "xplore/env.h"

namespace xplore::mujoco {

struct CameraView {
  // A body whose x and y the lookat follows (height stays lookat[2]), or -1 for a fixed
  // lookat. Set anew each frame, so one state always gives one picture.
  int track_body = -1;
  double lookat[3] = {0, 0, 0};
  double distance = 3;
  double azimuth = 90;     // degrees
  double elevation = -20;  // degrees
};

struct Marker {
  double pos[3] = {0, 0, 0};
  double radius = 0.02;
  float rgba[4] = {1, 0, 0, 0.8f};
};

class SceneRenderer {
 public:
  // `model` must outlive the renderer; its visual settings (offscreen size) may be raised.
  SceneRenderer(mjModel* model, CameraView view);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // Renders `data` at width x height (each rounded to an even number in [16, 4096]);
  // reads nothing but positions, so the simulation is unchanged.
  void render(mjData* data, int width, int height, std::span<const Marker> markers, Frame& frame);

 private:
  void make_context(int width, int height);

  mjModel* model_;
  CameraView view_;
  mjvScene scene_;
  mjvCamera camera_;
  mjvOption option_;
  mjrContext context_;
  bool has_context_ = false;
};

}  // namespace xplore::mujoco
