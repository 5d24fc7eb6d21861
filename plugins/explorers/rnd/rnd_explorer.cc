// SPDX-License-Identifier: MIT
// rnd-v1: random network distillation on top of the learner's noisy greedy actions.
#include "rnd_explorer.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace xplore::rnd {

const ConfigSchema<RndExplorer::Config>& RndExplorer::config_schema() {
  static const ConfigSchema<Config> schema = [] {
    ConfigSchema<Config> s;
    s.add("beta", &Config::beta,
          "intrinsic coefficient: the learner trains on r + beta * bonus (0.5 is the original RND's "
          "2:1 ratio of extrinsic to intrinsic coefficients)")
        .at_least(0.0);
    s.add("gamma_intrinsic", &Config::gamma_intrinsic,
          "discount of the per-episode intrinsic return whose running std divides the bonus")
        .range(0.0, 1.0);
    s.include(bonus::rnd_config_schema(""), [](Config& c) -> bonus::RndConfig& { return c.rnd; });
    s.add("batch_size", &Config::batch_size,
          "rows of each predictor step, drawn from the actor's stream; 0 uses the learner's batch size")
        .at_least(0);
    s.include(ActionNoise::config_schema(), [](Config& c) -> NoiseConfig& { return c.noise; });
    return s;
  }();
  return schema;
}

namespace {
bonus::RndConfig with_threads(bonus::RndConfig config, int threads) {
  config.threads = threads;
  return config;
}
}  // namespace

RndExplorer::RndExplorer(Config config, const ExplorerContext& context)
    : config_(config),
      obs_dim_(context.spec.observation.box_dim("rnd-v1", "observation")),
      act_dim_(context.spec.action.dim()),
      noise_(config.noise, context.spec.action, context.learner, context.rng.derive("act")),
      rnd_(obs_dim_, with_threads(config.rnd, context.threads), context.rng.derive("rnd")),
      return_scale_(1, config.gamma_intrinsic),
      sample_rng_(context.rng.derive("sample")),
      train_rng_(context.rng.derive("train")) {
  if (config_.batch_size == 0) config_.batch_size = context.batch_size;
  if (config_.batch_size == 0) throw std::invalid_argument("rnd-v1: batch_size is 0 and the context gives none");
  train_batch_.resize(config_.batch_size, obs_dim_, act_dim_);
}

void RndExplorer::act(int actor, std::span<const float> obs, std::span<float> action) {
  if (actor != 0) throw std::out_of_range("rnd-v1 has one actor (0), asked for actor " + std::to_string(actor));
  noise_.act(obs, action);
}

void RndExplorer::observe(int actor, const TransitionView& t) {
  if (actor != 0) throw std::out_of_range("rnd-v1 has one actor (0), told of actor " + std::to_string(actor));
  // the normaliser first, then this step's raw error into the discounted intrinsic return;
  // until the predictor's first step (warm-up) only the normaliser learns (see README)
  rnd_.observe(t.next_obs);
  if (rnd_.train_steps() == 0) return;
  float error = 0.0f;
  rnd_.error(t.next_obs.data(), 1, &error);
  return_scale_.add(0, error, t.terminated || t.truncated);
}

void RndExplorer::bonus(const float* next_obs, std::size_t rows, float* out) {
  rnd_.error(next_obs, rows, out);
  const bool known = return_scale_.count() >= 2;
  const auto scale = static_cast<float>(return_scale_.scale());
  for (std::size_t i = 0; i < rows; ++i) out[i] = known ? out[i] / scale : 0.0f;
}

void RndExplorer::make_batch(std::span<ReplayBuffer* const> streams, Batch& batch) {
  if (streams.empty() || streams[0] == nullptr) throw std::invalid_argument("rnd-v1: no replay stream");
  sample_uniform(*streams[0], sample_rng_, batch);
  const std::size_t rows = batch.size();
  if (bonus_.size() < rows) bonus_.resize(rows);
  rnd_.error(batch.next_obs_data(), rows, bonus_.data());

  // shape: r + beta * error / scale; no bonus while the scale is still unknown (before
  // the predictor's first step there are no intrinsic returns to measure it by)
  const bool known = return_scale_.count() >= 2;
  const auto scale = static_cast<float>(return_scale_.scale());
  const auto beta = static_cast<float>(config_.beta);
  auto reward = batch.reward();
  for (std::size_t i = 0; i < rows; ++i) {
    error_.add(bonus_[i]);
    bonus_[i] = known ? bonus_[i] / scale : 0.0f;
    reward[i] += beta * bonus_[i];
    bonus_stats_.add(bonus_[i]);
  }
}

void RndExplorer::update(std::span<ReplayBuffer* const> streams) {
  if (streams.empty() || streams[0] == nullptr) throw std::invalid_argument("rnd-v1: no replay stream");
  sample_uniform(*streams[0], train_rng_, train_batch_);
  loss_.add(rnd_.train(train_batch_.next_obs_data(), train_batch_.size()));
}

void RndExplorer::report(Metrics& out) {
  out.add("bonus_mean", bonus_stats_.mean());
  out.add("bonus_max", bonus_stats_.max());
  out.add("error_mean", error_.mean());
  out.add("predictor_loss", loss_.mean());
  out.add("intrinsic_return_std", return_scale_.stddev());
  noise_.report(out);
  bonus_stats_.reset();
  error_.reset();
  loss_.reset();
}

void RndExplorer::save(ArchiveWriter& out) const {
  noise_.save(out, "noise");
  ArchiveWriter rnd_out = out.scope("rnd");
  rnd_.save(rnd_out);
  return_scale_.save(out, "return_scale");
  out.put_rng("sample_rng", sample_rng_);
  out.put_rng("train_rng", train_rng_);
  bonus_stats_.save(out, "bonus");
  error_.save(out, "error");
  loss_.save(out, "loss");
}

void RndExplorer::load(const ArchiveReader& in) {
  noise_.load(in, "noise");
  rnd_.load(in.scope("rnd"));
  return_scale_.load(in, "return_scale");
  in.get_rng("sample_rng", sample_rng_);
  in.get_rng("train_rng", train_rng_);
  bonus_stats_.load(in, "bonus");
  error_.load(in, "error");
  loss_.load(in, "loss");
}

}  // namespace xplore::rnd
