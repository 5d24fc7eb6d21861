// SPDX-License-Identifier: MIT
// The environment interface: spaces, reset and step, Gymnasium's conventions.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "xplore/archive.h"
#include "xplore/space.h"

namespace xplore {

// Where the goal parts sit inside a goal environment's flat observation
// (observation, then achieved goal, then desired goal, or as the env documents).
struct GoalLayout {
  std::size_t goal_dim = 0;
  std::size_t achieved_offset = 0;
  std::size_t desired_offset = 0;
};

struct EnvSpec {
  Space observation;
  Space action;
  int max_episode_steps = 0;          // the env truncates itself at this step count
  std::optional<GoalLayout> goal;     // set by goal environments only
  // False for an env whose rollouts do not depend on the seed at all (a fixed start and
  // deterministic dynamics); the conformance suite then skips the "another seed changes
  // the rollout" check.
  bool seed_sensitive = true;
  // The observation's image shape, channels last (height, width, channels), for envs
  // whose flat observation is an image (pixel games); empty for a plain vector. The
  // product equals observation.dim(). Learners with convolutions read it.
  std::vector<std::size_t> observation_shape;
  // The names of the figures the env measures over each episode beside its return (how
  // far the torso got, how far the block moved), in the order measure_episode writes
  // them; empty for an env that measures nothing. Each name is lower-case letters, digits
  // and '_', starting with a letter (check_measure_names), and unique.
  std::vector<std::string> episode_measures;
};

// An RGB picture of an env's state: rows top to bottom, 3 bytes per pixel.
struct Frame {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3 bytes
};

struct StepResult {
  float reward = 0.0f;
  bool terminated = false;  // a true end of the episode: no bootstrap
  bool truncated = false;   // a time limit: bootstrap
  // 1 or 0 where the task has a notion of success, NaN where it does not.
  float is_success = std::numeric_limits<float>::quiet_NaN();
};

// Thrown when an env is used against its protocol (step before reset, wrong sizes).
class EnvUsageError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
  ~EnvUsageError() override;  // out of line: the type's identity lives in libxplore_sdk
};

class Env {
 public:
  virtual ~Env() = default;

  // Spaces and limits; stable for the life of the object.
  virtual const EnvSpec& spec() const = 0;

  // Starts an episode and writes the first observation. An explicit seed reseeds the
  // env's stream; none continues it.
  virtual void reset(std::optional<std::uint64_t> seed, std::span<float> observation) = 0;

  // Applies an action and writes the next observation. Throws EnvUsageError before the
  // first reset and after an episode has ended.
  virtual StepResult step(std::span<const float> action, std::span<float> observation) = 0;

  // Optional: the env's whole state mid-episode (physics, step count, RNG), so a run can
  // checkpoint at any step. Return false when unsupported; the kernel then checkpoints
  // only when every actor is between episodes (it seeds every episode itself).
  virtual bool save_state(ArchiveWriter& out) const {
    (void)out;
    return false;
  }
  // Restores what save_state wrote; only called for envs whose save_state returned true.
  virtual void load_state(const ArchiveReader& in) {
    (void)in;
    throw EnvUsageError("load_state: this env does not save its state");
  }

  // Optional: draws the current state, about width x height pixels (an env may round the
  // size to what it draws best, and says so in frame). Return false when unsupported.
  // Needs no display: envs render offscreen.
  virtual bool render(int width, int height, Frame& frame) {
    (void)width;
    (void)height;
    (void)frame;
    return false;
  }

  // Optional: the figures named in spec().episode_measures for the episode so far (since
  // the last reset), one per name into `out` (as many values as names): finite once the
  // episode has taken a step (right after reset, NaN for one the env has no value of yet).
  // The kernel reads them after the step that ends an episode and averages them over the
  // episodes between two metrics rows. They are part of the episode's state: an env that saves its state
  // mid-episode saves them too, so a resumed episode measures what it would have.
  virtual void measure_episode(std::span<double> out) const { (void)out; }

  // Goal environments: the reward step would give for these goals.
  virtual float compute_reward(std::span<const float> achieved, std::span<const float> desired) const {
    (void)achieved;
    (void)desired;
    throw EnvUsageError("compute_reward: not a goal environment");
  }
};

// "" when every name of an EnvSpec's episode_measures is well formed (a lower-case
// letter, then lower-case letters, digits or '_'; at most 48 characters) and unique; else
// what is wrong, naming the measure.
std::string check_measure_names(const std::vector<std::string>& names);

// What the kernel tells an env at construction.
struct EnvContext {
  std::string instance_name;  // e.g. "actor0", "eval"
};

}  // namespace xplore
