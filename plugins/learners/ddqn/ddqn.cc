// SPDX-License-Identifier: MIT
// ddqn-v1: the learner (greedy acting, double-DQN targets, Huber steps, target copies,
// TD errors, checkpoints).
#include "ddqn.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace xplore::ddqn {
namespace {

const ChoiceNames<OptimizerKind> kOptimizerNames = {{"rmsprop", OptimizerKind::rmsprop}, {"adam", OptimizerKind::adam}};
const char* optimizer_name(OptimizerKind k) { return choice_name(kOptimizerNames, k); }

// Rejects spaces the learner cannot drive, saying what it found.
void check_spec(const EnvSpec& spec) {
  const std::string where = std::string(kComponentId) + ": ";
  if (!spec.action.is_discrete())
    throw std::invalid_argument(where + "needs a Discrete action space, but the env's action space is " +
                                spec.action.describe() + "; use a continuous-action learner (td3_cem) for it");
  if (spec.action.n() < 1) throw std::invalid_argument(where + "the action space has no choices");
  if (!spec.observation.is_box() || spec.observation.dim() == 0)
    throw std::invalid_argument(where + "needs a Box observation space with at least one dimension, got " +
                                spec.observation.describe());
  const auto& image = spec.observation_shape;
  if (!image.empty()) {
    std::size_t product = 1;
    for (std::size_t d : image) product *= d;
    if (image.size() != 3 || product != spec.observation.dim())
      throw std::invalid_argument(where + "an image observation shape must be (height, width, channels) and "
                                  "multiply to the observation's " + std::to_string(spec.observation.dim()) +
                                  " floats");
  }
}

// The image shape of the observation as ints; empty for a plain vector.
std::vector<int> image_shape(const EnvSpec& spec) {
  return std::vector<int>(spec.observation_shape.begin(), spec.observation_shape.end());
}

// Index of the largest of n values; the lowest index wins a tie.
int argmax(const float* q, int n) {
  int best = 0;
  for (int k = 1; k < n; ++k)
    if (q[k] > q[best]) best = k;
  return best;
}

}  // namespace

// ---- parameters ---------------------------------------------------------------------

const ConfigSchema<Config>& config_schema() {
  static const ConfigSchema<Config> schema = [] {
    ConfigSchema<Config> s;
    s.add("hidden", &Config::hidden, "units in each hidden layer of the shared trunk (Dopamine's dense layer has 512)")
        .range(1, 8192);
    s.add("layers", &Config::layers, "hidden ReLU layers of the shared trunk").range(1, 16);
    s.add("head_hidden", &Config::head_hidden,
          "units of one ReLU layer inside each head (value, advantage or Q); 0: linear heads")
        .range(0, 8192);
    s.add("dueling", &Config::dueling, "dueling head Q = V + A - mean(A); false: one linear head gives Q directly");
    s.add("conv_filters", &Config::conv_filters,
          "image observations only (the env gives an observation shape): filters of the ReLU convolution "
          "in front of the trunk (MinAtar's DQN has 16)")
        .range(1, 1024);
    s.add("conv_kernel", &Config::conv_kernel,
          "image observations only: the convolution's kernel is conv_kernel x conv_kernel "
          "pixels, 'valid' padding (no pixel outside the image)")
        .range(1, 64);
    s.add("conv_stride", &Config::conv_stride, "image observations only: pixels between neighbouring kernel positions")
        .range(1, 64);
    s.add("double", &Config::double_q,
          "double DQN target: the online network picks a', the target network scores it; "
          "false: max over the target network");
    s.add("gamma", &Config::gamma, "discount factor").range(0.0, 1.0);
    s.add("lr", &Config::lr, "learning rate of the optimiser").range(1e-9, 1.0);
    s.add_choice("optimizer", &Config::optimizer, kOptimizerNames,
                 "\"rmsprop\" (Dopamine's, centred by default) or \"adam\"");
    s.add("rmsprop_decay", &Config::rmsprop_decay, "RMSProp moving-average factor of squared gradients")
        .range(0.0, 1.0);
    s.add("rmsprop_eps", &Config::rmsprop_eps, "RMSProp epsilon, added to the root of the (centred) second moment")
        .range(0.0, 1.0);
    s.add("rmsprop_centered", &Config::rmsprop_centered,
          "centred RMSProp: divide by the gradient's variance, not its raw second moment");
    s.add("adam_eps", &Config::adam_eps, "Adam epsilon").range(0.0, 1.0);
    s.add("target_update", &Config::target_update,
          "update() calls between copies of the online network into the target (Dopamine's 8000 env steps "
          "at one update every 4 steps)")
        .range(1, 1e12);
    s.add("huber_delta", &Config::huber_delta,
          "Huber loss threshold: quadratic within +-delta of the target, linear beyond")
        .range(1e-6, 1e6);
    s.add("grad_clip", &Config::grad_clip,
          "clip the gradient's global L2 norm to this value before each step; 0: no clipping")
        .range(0.0, 1e6);
    return s;
  }();
  return schema;
}

std::unique_ptr<Learner> make_learner(const Params& params, const LearnerContext& ctx) {
  return std::make_unique<Ddqn>(config_from_params(params), ctx);
}

// ---- optimiser ----------------------------------------------------------------------

BlockOptimizer::BlockOptimizer(std::size_t num_params, const Config& c) : kind_(c.optimizer) {
  if (kind_ == OptimizerKind::adam) {
    adam_ = nn::Adam(num_params, nn::AdamConfig{.lr = c.lr, .eps = c.adam_eps});
  } else {
    rmsprop_ = nn::RmsProp(num_params, nn::RmsPropConfig{.lr = c.lr,
                                                         .decay = c.rmsprop_decay,
                                                         .eps = c.rmsprop_eps,
                                                         .centered = c.rmsprop_centered});
  }
}

void BlockOptimizer::step(std::span<float> params, std::span<const float> grads) {
  if (kind_ == OptimizerKind::adam) adam_.step(params, grads);
  else rmsprop_.step(params, grads);
}

void BlockOptimizer::save(ArchiveWriter& out, std::string_view name) const {
  if (kind_ == OptimizerKind::adam) adam_.save(out, name);
  else rmsprop_.save(out, name);
}

void BlockOptimizer::load(const ArchiveReader& in, std::string_view name) {
  if (kind_ == OptimizerKind::adam) adam_.load(in, name);
  else rmsprop_.load(in, name);
}

// ---- construction -------------------------------------------------------------------

Ddqn::Ddqn(const Config& config, const LearnerContext& ctx) : config_(config) {
  check_spec(ctx.spec);
  obs_dim_ = static_cast<int>(ctx.spec.observation.dim());
  num_actions_ = static_cast<int>(ctx.spec.action.n());

  const QNetworkShape shape{.obs_dim = obs_dim_,
                            .actions = num_actions_,
                            .hidden = config_.hidden,
                            .layers = config_.layers,
                            .head_hidden = config_.head_hidden,
                            .dueling = config_.dueling,
                            .image_shape = image_shape(ctx.spec),
                            .conv_filters = config_.conv_filters,
                            .conv_kernel = config_.conv_kernel,
                            .conv_stride = config_.conv_stride};
  const int height = shape.image_shape.empty() ? 0 : shape.image_shape[0];
  const int width = shape.image_shape.empty() ? 0 : shape.image_shape[1];
  if (!shape.image_shape.empty() && (config_.conv_kernel > height || config_.conv_kernel > width))
    throw std::invalid_argument(std::string(kComponentId) + ": conv_kernel " + std::to_string(config_.conv_kernel) +
                                " does not fit in the " + std::to_string(height) + "x" + std::to_string(width) +
                                " observation image");
  online_ = QNetwork(shape);
  online_.init(ctx.rng.derive("init"));
  target_ = QNetwork(shape);
  target_.copy_from(online_);
  online_.set_threads(std::max(1, ctx.threads));
  target_.set_threads(std::max(1, ctx.threads));
  for (int i = 0; i < online_.num_groups(); ++i) optimizers_.emplace_back(online_.group_params(i).size(), config_);
}

// ---- acting -------------------------------------------------------------------------

void Ddqn::act(std::span<const float> obs, ActMode mode, std::span<float> action) {
  (void)mode;  // behaviour is the greedy policy; explorers add epsilon
  if (obs.size() != static_cast<std::size_t>(obs_dim_) || action.size() != 1)
    throw std::invalid_argument(std::string(kComponentId) + ": act expects an observation of " +
                                std::to_string(obs_dim_) + " floats and an action of 1 float, got " +
                                std::to_string(obs.size()) + " and " + std::to_string(action.size()));
  const auto q = online_.forward(obs.data(), 1);
  action[0] = static_cast<float>(argmax(q.data(), num_actions_));
}

// ---- targets ------------------------------------------------------------------------

void Ddqn::check_batch(const Batch& batch, const char* what) const {
  if (batch.obs_dim() != static_cast<std::size_t>(obs_dim_) || batch.act_dim() != 1)
    throw std::invalid_argument(std::string(kComponentId) + ": " + what + " expects a batch with obs_dim " +
                                std::to_string(obs_dim_) + " and act_dim 1, got " + std::to_string(batch.obs_dim()) +
                                " and " + std::to_string(batch.act_dim()));
}

void Ddqn::reserve_rows(int rows) {
  // resize never shrinks capacity, so a warm learner allocates nothing here
  const auto n = static_cast<std::size_t>(rows);
  actions_.resize(n);
  next_best_.resize(n);
  y_.resize(n);
  dq_.resize(n * static_cast<std::size_t>(num_actions_));
}

void Ddqn::read_actions(const Batch& batch, const char* what) {
  const int rows = static_cast<int>(batch.size());
  const float* a = batch.action_data();
  for (int r = 0; r < rows; ++r) {
    const float x = a[r];
    if (!(x >= 0.0f && x < static_cast<float>(num_actions_)) || std::floor(x) != x)
      throw std::invalid_argument(std::string(kComponentId) + ": " + what + " found action " + std::to_string(x) +
                                  " in row " + std::to_string(r) + "; expected an index in 0 .. " +
                                  std::to_string(num_actions_ - 1));
    actions_[static_cast<std::size_t>(r)] = static_cast<int>(x);
  }
}

void Ddqn::compute_targets(const Batch& batch) {
  const int rows = static_cast<int>(batch.size());
  const int n = num_actions_;

  // double DQN: the online network chooses the next action
  if (config_.double_q) {
    const auto q_online = online_.forward(batch.next_obs_data(), rows);
    for (int r = 0; r < rows; ++r) next_best_[r] = argmax(q_online.data() + static_cast<std::size_t>(r) * n, n);
  }
  // the target network scores it (or, plain DQN, takes its own max)
  const auto q_target = target_.forward(batch.next_obs_data(), rows);
  const auto reward = batch.reward();
  const auto terminated = batch.terminated();
  for (int r = 0; r < rows; ++r) {
    const float* q = q_target.data() + static_cast<std::size_t>(r) * n;
    const float next = q[config_.double_q ? next_best_[r] : argmax(q, n)];
    y_[r] = reward[r] + config_.gamma * (1.0f - terminated[r]) * next;
  }
}

// ---- training -----------------------------------------------------------------------

void Ddqn::update(const Batch& batch) {
  check_batch(batch, "update");
  const int rows = static_cast<int>(batch.size());
  if (rows == 0) return;
  reserve_rows(rows);
  read_actions(batch, "update");

  // targets first (they run the online network on s'), then the online forward on s that
  // backward goes through
  compute_targets(batch);
  online_.zero_grad();
  const int n = num_actions_;
  const auto q = online_.forward(batch.obs_data(), rows);

  // Huber loss on the taken actions' Q, averaged over the batch, and its gradient
  const float k = config_.huber_delta;
  const float inv_rows = 1.0f / static_cast<float>(rows);
  std::fill(dq_.begin(), dq_.begin() + static_cast<std::ptrdiff_t>(rows) * n, 0.0f);
  double loss = 0, q_sum = 0;
  for (int r = 0; r < rows; ++r) {
    const std::size_t at = static_cast<std::size_t>(r) * n + actions_[r];
    const float d = q[at] - y_[r];
    const float abs_d = std::abs(d);
    loss += abs_d <= k ? 0.5 * static_cast<double>(d) * d : static_cast<double>(k) * (abs_d - 0.5 * k);
    q_sum += q[at];
    dq_[at] = std::clamp(d, -k, k) * inv_rows;
  }
  online_.backward(dq_.data());

  // optional clipping of the global gradient norm, then one step per parameter group
  if (config_.grad_clip > 0.0f) {
    double sq = 0;
    for (int i = 0; i < online_.num_groups(); ++i)
      for (float g : online_.group_grads(i)) sq += static_cast<double>(g) * g;
    const double norm = std::sqrt(sq);
    if (norm > config_.grad_clip) {
      const auto scale = static_cast<float>(config_.grad_clip / norm);
      for (int i = 0; i < online_.num_groups(); ++i)
        for (float& g : online_.group_grads(i)) g *= scale;
    }
  }
  for (int i = 0; i < online_.num_groups(); ++i)
    optimizers_[static_cast<std::size_t>(i)].step(online_.group_params(i), online_.group_grads(i));

  loss_.add(loss / rows);
  q_mean_.add(q_sum / rows);
  ++updates_;

  // periodic hard target update, counted in update() calls
  if (updates_ % static_cast<std::uint64_t>(config_.target_update) == 0) target_.copy_from(online_);
}

void Ddqn::td_error(const Batch& batch, std::span<float> out) {
  check_batch(batch, "td_error");
  const int rows = static_cast<int>(batch.size());
  if (out.size() != batch.size())
    throw std::invalid_argument(std::string(kComponentId) + ": td_error needs an output of " + std::to_string(rows) +
                                " floats, got " + std::to_string(out.size()));
  if (rows == 0) return;
  reserve_rows(rows);
  read_actions(batch, "td_error");
  compute_targets(batch);
  const auto q = online_.forward(batch.obs_data(), rows);
  for (int r = 0; r < rows; ++r) out[r] = q[static_cast<std::size_t>(r) * num_actions_ + actions_[r]] - y_[r];
}

// ---- reporting and checkpoints ------------------------------------------------------

void Ddqn::report(Metrics& out) {
  out.add("loss", loss_.mean_or_nan());
  out.add("q_mean", q_mean_.mean_or_nan());
  loss_.reset();
  q_mean_.reset();
}

void Ddqn::save(ArchiveWriter& out) const {
  out.put_string("optimizer", optimizer_name(config_.optimizer));
  out.put_string("head", config_.dueling ? "dueling" : "plain");
  out.put_string("trunk", online_.has_conv() ? "conv" : "dense");
  online_.save(out, "online");
  target_.save(out, "target");
  for (int i = 0; i < online_.num_groups(); ++i)
    optimizers_[static_cast<std::size_t>(i)].save(out, std::string("optimizer_state/") + online_.group_name(i));
  out.put_u64("updates", updates_);
  loss_.save(out, "loss");
  q_mean_.save(out, "q_mean");
}

void Ddqn::load(const ArchiveReader& in) {
  const std::string optimizer = in.get_string("optimizer");
  if (optimizer != optimizer_name(config_.optimizer))
    throw ArchiveError(std::string(kComponentId) + ": checkpoint was saved with optimizer \"" + optimizer +
                       "\", this learner has optimizer \"" + optimizer_name(config_.optimizer) + "\"");
  const std::string head = in.get_string("head");
  const char* mine = config_.dueling ? "dueling" : "plain";
  if (head != mine)
    throw ArchiveError(std::string(kComponentId) + ": checkpoint was saved with a " + head +
                       " head, this learner has a " + mine + " head (dueling = " +
                       (config_.dueling ? "true" : "false") + ")");
  // checkpoints from before the convolution have no "trunk": they are dense
  const std::string trunk = in.has("trunk") ? in.get_string("trunk") : "dense";
  const char* my_trunk = online_.has_conv() ? "conv" : "dense";
  if (trunk != my_trunk)
    throw ArchiveError(std::string(kComponentId) + ": checkpoint was saved with a " + trunk +
                       " trunk, this learner has a " + my_trunk + " trunk (" +
                       (online_.has_conv() ? "the env gives an image observation shape"
                                           : "the env gives no image observation shape") +
                       ")");
  online_.load(in, "online");
  target_.load(in, "target");
  for (int i = 0; i < online_.num_groups(); ++i)
    optimizers_[static_cast<std::size_t>(i)].load(in, std::string("optimizer_state/") + online_.group_name(i));
  updates_ = in.get_u64("updates");
  loss_.load(in, "loss");
  q_mean_.load(in, "q_mean");
}

}  // namespace xplore::ddqn
