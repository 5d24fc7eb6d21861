// SPDX-License-Identifier: MIT
// qxplore-v1: acting, batch mixing, r_x, Qx's training, reports and checkpoints.
#include "qxplore.h"

#include <stdexcept>
#include <utility>

#include "mixing.h"

namespace xplore::qxplore {

namespace {
const char* kActorNames[2] = {"q_actor", "qx_actor"};
}  // namespace

std::string QXplore::actor_name(int actor) const {
  return actor >= 0 && actor < num_actors() ? kActorNames[actor] : Explorer::actor_name(actor);
}

QXplore::QXplore(Config config, const ExplorerContext& context)
    : config_(std::move(config)),
      spec_(context.spec),
      learner_(context.learner),
      sample_rng_(context.rng.derive("sample")) {
  const std::string where = std::string(kComponentId) + ": ";
  if (learner_ == nullptr) throw std::invalid_argument(where + "the context has no learner");
  if (const std::string problem = spec_.action.validate(); !problem.empty())
    throw std::invalid_argument(where + "bad action space: " + problem);

  // Qx: a second learner of the primary's kind, from the manifest's [learner] table
  if (!config_.single_policy) {
    if (!context.make_learner)
      throw std::invalid_argument(where + "the context cannot make a second learner (Qx); set single_policy = true "
                                          "to run without one");
    qx_ = context.make_learner(config_.qx, "qxplore/qx");
    if (!qx_) throw std::invalid_argument(where + "the kernel made no learner for Qx");
  }
  // each actor's noise over its own policy, drawing from a stream of its own
  noise_[0] = ActionNoise(config_.noise, spec_.action, learner_, context.rng.derive("noise_q"));
  if (qx_) noise_[1] = ActionNoise(config_.noise, spec_.action, qx_.get(), context.rng.derive("noise_qx"));
  intrinsic_ = make_intrinsic(config_, context, context.rng.derive("aux_init"));

  const std::size_t rows = context.batch_size ? context.batch_size : 1;
  qx_batch_.resize(rows, spec_.observation.dim(), spec_.action.dim());
  rx_.resize(rows);
}

void QXplore::check_actor(int actor, const char* what) const {
  if (actor < 0 || actor >= num_actors())
    throw std::out_of_range(std::string(kComponentId) + ": " + what + " for actor " + std::to_string(actor) +
                            ", but this explorer has " + std::to_string(num_actors()) + " actor(s)");
}

// ---- acting -------------------------------------------------------------------------

void QXplore::act(int actor, std::span<const float> obs, std::span<float> action) {
  check_actor(actor, "act");
  if (action.size() != spec_.action.dim())
    throw std::invalid_argument(std::string(kComponentId) + ": action buffer has " + std::to_string(action.size()) +
                                " floats, expected " + std::to_string(spec_.action.dim()));
  noise_[static_cast<std::size_t>(actor)].act(obs, action);
}

void QXplore::observe(int actor, const TransitionView& t) {
  check_actor(actor, "observe");
  episodes_[static_cast<std::size_t>(actor)].observe(t.reward, t.terminated, t.truncated);
  intrinsic_->observe(t.next_obs);
}

std::vector<std::string> QXplore::eval_policies() const {
  if (config_.single_policy) return {};
  return {"qx"};
}

void QXplore::eval_act(int policy, std::span<const float> obs, std::span<float> action) {
  if (config_.single_policy || policy != 0)
    throw std::out_of_range(std::string(kComponentId) + ": no evaluation policy " + std::to_string(policy));
  qx_->act(obs, ActMode::greedy, action);
}

// ---- batches and training -----------------------------------------------------------

void QXplore::make_batch(std::span<ReplayBuffer* const> streams, Batch& batch) {
  const std::size_t needed = static_cast<std::size_t>(num_actors());
  if (streams.size() < needed)
    throw std::invalid_argument(std::string(kComponentId) + ": needs " + std::to_string(needed) +
                                " replay streams, got " + std::to_string(streams.size()));
  for (std::size_t i = 0; i < needed; ++i)
    if (streams[i] == nullptr) throw std::invalid_argument(std::string(kComponentId) + ": a replay stream is null");
  rx_.resize(batch.size());  // grows once, then reused
  if (config_.single_policy) make_single_policy_batch(streams, batch);
  else make_two_policy_batches(streams, batch);
}

void QXplore::make_two_policy_batches(std::span<ReplayBuffer* const> streams, Batch& batch) {
  // Q's batch: R_Q from Q's stream, the rest from Qx's; Qx's batch the other way round
  sample_mixed(*streams[0], *streams[1], config_.ratio_q, sample_rng_, batch);
  if (qx_batch_.size() != batch.size() || qx_batch_.obs_dim() != batch.obs_dim() ||
      qx_batch_.act_dim() != batch.act_dim())
    qx_batch_.resize(batch.size(), batch.obs_dim(), batch.act_dim());
  sample_mixed(*streams[1], *streams[0], config_.ratio_qx, sample_rng_, qx_batch_);

  // r_x from Q's current networks (before Q's update, as in Algorithm 1), in place of r
  intrinsic_->compute(qx_batch_, rx_);
  rx_stats_.add(rx_);
  const float scale = static_cast<float>(config_.rx_scale);
  auto reward = qx_batch_.reward();
  for (std::size_t i = 0; i < reward.size(); ++i) reward[i] = scale * rx_[i];

  // the ablations' networks learn (nothing to do for the learner's TD error)
  intrinsic_->train(batch, qx_batch_);
  qx_batch_ready_ = true;
}

void QXplore::make_single_policy_batch(std::span<ReplayBuffer* const> streams, Batch& batch) {
  sample_uniform(*streams[0], sample_rng_, batch);
  // r_x from V before its step, then V learns the extrinsic reward, then r is shaped
  intrinsic_->compute(batch, rx_);
  rx_stats_.add(rx_);
  intrinsic_->train(batch, batch);
  const float scale = static_cast<float>(config_.rx_scale);
  auto reward = batch.reward();
  for (std::size_t i = 0; i < reward.size(); ++i) reward[i] += scale * rx_[i];
}

void QXplore::update(std::span<ReplayBuffer* const> streams) {
  (void)streams;
  if (!qx_ || !qx_batch_ready_) return;
  qx_->update(qx_batch_);
  qx_batch_ready_ = false;
  ++qx_updates_;
}

// ---- reports and checkpoints --------------------------------------------------------

void QXplore::report(Metrics& out) {
  out.add("rx_mean", rx_stats_.mean());
  out.add("rx_std", rx_stats_.stddev());
  out.add("rx_max", rx_stats_.max());
  rx_stats_.reset();
  for (int a = 0; a < num_actors(); ++a) {
    const std::string prefix = std::string(kActorNames[a]) + "/";
    const EpisodeStats& e = episodes_[static_cast<std::size_t>(a)];
    out.add(prefix + "episodes", static_cast<double>(e.episodes()));
    out.add(prefix + "terminated", static_cast<double>(e.terminated()));
    out.add(prefix + "return", e.recent_return());
    ActionNoise& n = noise_[static_cast<std::size_t>(a)];
    if (n.uses_epsilon()) out.add(prefix + "epsilon", n.epsilon_at(n.steps()));
    out.add(prefix + "random_fraction", n.take_random_fraction());
  }
  intrinsic_->report(out);
  if (qx_) {
    Metrics qx_metrics;
    qx_->report(qx_metrics);
    for (const auto& [name, value] : qx_metrics.values()) out.add("qx/" + name, value);
  }
}

std::string QXplore::layout() const {
  std::string s = config_.single_policy ? "single_policy" : "two_policy";
  s += std::string("/") + reward_name(config_.reward);
  if (spec_.action.is_discrete()) s += "/discrete";
  else s += config_.noise.noise == Noise::gaussian ? "/gaussian" : "/uniform";
  return s;
}

void QXplore::save(ArchiveWriter& out) const {
  out.put_string("layout", layout());
  for (int a = 0; a < num_actors(); ++a) {
    noise_[static_cast<std::size_t>(a)].save(out, "noise" + std::to_string(a));
    episodes_[static_cast<std::size_t>(a)].save(out, "episodes" + std::to_string(a));
  }
  out.put_rng("sample_rng", sample_rng_);
  rx_stats_.save(out, "rx");
  out.put_u64("qx_updates", qx_updates_);
  ArchiveWriter intrinsic_out = out.scope("intrinsic");
  intrinsic_->save(intrinsic_out);
  if (qx_) {
    ArchiveWriter qx_out = out.scope("qx");
    qx_->save(qx_out);
  }
}

void QXplore::load(const ArchiveReader& in) {
  const std::string stored = in.get_string("layout");
  if (stored != layout())
    throw ArchiveError(std::string(kComponentId) + ": checkpoint was written by an explorer of layout \"" + stored +
                       "\", this one is \"" + layout() + "\"");
  for (int a = 0; a < num_actors(); ++a) {
    noise_[static_cast<std::size_t>(a)].load(in, "noise" + std::to_string(a));
    episodes_[static_cast<std::size_t>(a)].load(in, "episodes" + std::to_string(a));
  }
  in.get_rng("sample_rng", sample_rng_);
  rx_stats_.load(in, "rx");
  qx_updates_ = in.get_u64("qx_updates");
  intrinsic_->load(in.scope("intrinsic"));
  if (qx_) qx_->load(in.scope("qx"));
  qx_batch_ready_ = false;
}

}  // namespace xplore::qxplore
