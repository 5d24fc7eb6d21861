// SPDX-License-Identifier: MIT
// An example third-party env: RiverSwim (Strehl and Littman, 2008), the classic hard
// exploration chain. Swimming left always works and pays a pittance at the left bank;
// swimming right fights the current and pays well only at the far bank, so a policy that
// dithers settles for the pittance. Observations are one-hot states; the episode measure
// furthest_cell (how far right the swimmer got) shows how far exploration reached.
#include <algorithm>
#include <memory>

#include "xplore/episode_guard.h"
#include "xplore/plugin.h"

namespace {

constexpr float kLeftBankReward = 0.0005f;  // 5 / 10000, the original's figures scaled
constexpr float kRightBankReward = 1.0f;    // 10000 / 10000

class RiverSwim : public xplore::Env {
 public:
  explicit RiverSwim(const xplore::Params& p)
      : states_(static_cast<int>(p.get_int("states"))), guard_("example/RiverSwim-v0") {
    spec_.observation = xplore::Space::box(static_cast<std::size_t>(states_), 0.0f, 1.0f);
    spec_.action = xplore::Space::discrete(2);  // 0: swim left, 1: swim right
    spec_.max_episode_steps = static_cast<int>(p.get_int("max_episode_steps"));
    spec_.episode_measures = {"furthest_cell"};  // the kernel's env/furthest_cell column
  }

  const xplore::EnvSpec& spec() const override { return spec_; }

  void reset(std::optional<std::uint64_t> seed, std::span<float> observation) override {
    guard_.check_size("observation buffer", observation.size(), spec_.observation.dim());
    if (seed) rng_ = xplore::Rng(*seed);
    state_ = 1 + static_cast<int>(rng_.integer(2));  // state 1 or 2, as the original
    furthest_ = state_;
    guard_.begin();
    write(observation);
  }

  xplore::StepResult step(std::span<const float> action, std::span<float> observation) override {
    guard_.check_step(action, 1, observation, spec_.observation.dim());
    if (!spec_.action.contains(action))
      throw xplore::EnvUsageError("example/RiverSwim-v0: action must be 0 (left) or 1 (right)");
    xplore::StepResult r;
    const int last = states_ - 1;
    if (action[0] == 0.0f) {  // left: always succeeds
      if (state_ == 0) r.reward = kLeftBankReward;
      state_ = state_ > 0 ? state_ - 1 : 0;
    } else {  // right, against the current
      const float u = rng_.uniform();
      if (state_ == 0) {
        state_ = u < 0.4f ? 1 : 0;
      } else if (state_ == last) {
        if (u < 0.6f) r.reward = kRightBankReward;  // holds on at the far bank
        else state_ = last - 1;
      } else {
        state_ += u < 0.35f ? 1 : (u < 0.95f ? 0 : -1);
      }
    }
    furthest_ = std::max(furthest_, state_);
    r.truncated = guard_.count_step(spec_.max_episode_steps);
    guard_.end_if(r.truncated);
    write(observation);
    return r;
  }

  // the furthest cell right this episode so far: part of the state save_state writes
  void measure_episode(std::span<double> out) const override { out[0] = furthest_; }

  bool save_state(xplore::ArchiveWriter& out) const override {
    guard_.save(out);
    out.put_rng("rng", rng_);
    out.put_u64("state", static_cast<std::uint64_t>(state_));
    out.put_u64("furthest", static_cast<std::uint64_t>(furthest_));
    return true;
  }

  void load_state(const xplore::ArchiveReader& in) override {
    xplore::EpisodeGuard guard = guard_;
    guard.load(in);
    xplore::Rng rng;
    in.get_rng("rng", rng);
    const auto state = in.get_u64("state"), furthest = in.get_u64("furthest");
    if (state >= static_cast<std::uint64_t>(states_) || furthest >= static_cast<std::uint64_t>(states_) || furthest < state)
      throw xplore::ArchiveError("example/RiverSwim-v0: state out of range");
    guard_ = guard;
    rng_ = rng;
    state_ = static_cast<int>(state);
    furthest_ = static_cast<int>(furthest);
  }

 private:
  void write(std::span<float> observation) const {
    for (int s = 0; s < states_; ++s) observation[static_cast<std::size_t>(s)] = s == state_ ? 1.0f : 0.0f;
  }

  int states_;
  xplore::EnvSpec spec_;
  xplore::EpisodeGuard guard_;
  xplore::Rng rng_;
  int state_ = 1;
  int furthest_ = 1;  // the furthest cell right this episode
};

xplore::ParamSchema schema() {
  xplore::ParamSchema s;
  s.add_int("states", 6, "states along the river (the original: 6)").range(3, 64);
  s.add_int("max_episode_steps", 20, "steps after which the episode is truncated").at_least(1);
  return s;
}

}  // namespace

XPLORE_PLUGIN("river_swim", "0.1.0", registry) {
  registry.add_env("example/RiverSwim-v0", "RiverSwim: a chain whose far bank pays, against the current", schema(),
                   [](const xplore::Params& p, const xplore::EnvContext&) { return std::make_unique<RiverSwim>(p); });
}
