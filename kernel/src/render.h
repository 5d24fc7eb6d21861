// SPDX-License-Identifier: MIT
// `xplore render`: a trained policy's evaluation episodes drawn by the env, offscreen,
// into a video file, and (--values) the learner's value estimates along them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "experiment.h"

namespace xplore::kernel {

struct RenderOptions {
  std::filesystem::path output;  // .mp4, .gif or .png (a strip); empty: nothing drawn
  std::filesystem::path values;  // a CSV of the learner's Q along the episodes; empty: none
  std::string policy = "learner";  // "learner", an explorer's evaluation policy, or "random"
  int episodes = 1;
  int max_steps = 0;  // per episode; 0: the env's episode length
  int width = 480, height = 360;
  int fps = 20;
  int every = 1;          // draw every n-th step
  int strip_frames = 8;   // frames in a .png strip
};

// The learner's Q beside the discounted return that followed, over one episode: at its
// first step, and the means over its steps
struct EpisodeValues {
  double q_first = 0, q_greedy_first = 0, return_first = 0;
  double q_mean = 0, q_greedy_mean = 0, return_mean = 0;
};

struct RenderSummary {
  int frames = 0, width = 0, height = 0;
  std::uintmax_t bytes = 0;
  std::vector<double> returns;  // one per episode
  std::vector<float> success;   // one per episode (NaN where the env reports none)
  std::vector<std::vector<double>> measures;  // one per episode: the env's episode measures
  std::vector<EpisodeValues> values;  // one per episode with RenderOptions::values
};

// Restores the learner and the explorer from `checkpoint` (when given) and plays
// evaluation episodes 0 .. episodes-1 on the experiment's evaluation env, with the same
// episode seeds as the trainer's evaluation, drawing each step. With `values`, then
// (after the episodes, so that the learner's calls change none of them) writes each
// step's Q of the action played, Q of the learner's own greedy action there and the
// discounted return that followed (the learner's `gamma`). Throws when the env does not
// render, the policy is unknown (the message lists the policies there are), or values
// are asked of a learner without a `gamma`.
RenderSummary render_episodes(Experiment& x, const std::optional<std::filesystem::path>& checkpoint,
                              const RenderOptions& options);

}  // namespace xplore::kernel
