// SPDX-License-Identifier: MIT
// Unit tests of the ddqn-v1 learner: registration, the dueling network and its gradient,
// double-DQN targets and TD errors, target copies, learning on toy problems, checkpoints,
// determinism, rejection of Box actions and allocation-free updates; and the conv trunk on
// image-shaped observations (MinAtar's 10x10xC).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "ddqn.h"
#include "q_network.h"
#include "xplore/plugin.h"

extern "C" const xplore::PluginDescriptor* xplore_plugin_descriptor();

// ---- allocation counting (glibc: the executable's malloc wins over libc's) ------------

#include "support/count_allocations.h"
#ifdef XPLORE_COUNT_ALLOCS
#define DDQN_COUNT_ALLOCS 1
#endif

namespace xplore::ddqn {
namespace {

// ---- helpers ------------------------------------------------------------------------

struct Setting {
  std::string key;
  ParamValue value;
};

constexpr int kObs = 4;
constexpr int kActions = 3;

EnvSpec discrete_spec(int obs_dim = kObs, int actions = kActions) {
  EnvSpec spec;
  spec.observation = Space::box(static_cast<std::size_t>(obs_dim), -1.0f, 1.0f);
  spec.action = Space::discrete(actions);
  spec.max_episode_steps = 100;
  return spec;
}

Params resolve(const std::vector<Setting>& settings) {
  Params given;
  for (const auto& s : settings) given.set(s.key, s.value);
  return apply_schema(make_schema(), given);
}

// Small networks keep the tests fast; settings override these.
std::vector<Setting> small(std::vector<Setting> extra = {}) {
  std::vector<Setting> s{{"hidden", std::int64_t{16}}, {"layers", std::int64_t{2}}};
  for (auto& e : extra) {
    auto it = std::find_if(s.begin(), s.end(), [&](const Setting& x) { return x.key == e.key; });
    if (it != s.end()) it->value = e.value;
    else s.push_back(e);
  }
  return s;
}

std::unique_ptr<Ddqn> make(const std::vector<Setting>& settings, std::uint64_t seed,
                           const EnvSpec& spec = discrete_spec()) {
  LearnerContext ctx{spec, Rng(seed).derive("learner"), 1, "learner"};
  auto learner = make_learner(resolve(settings), ctx);
  return std::unique_ptr<Ddqn>(static_cast<Ddqn*>(learner.release()));
}

// A batch of random transitions with valid action indices.
Batch random_batch(int rows, std::uint64_t seed, float terminal_fraction = 0.25f, int obs_dim = kObs,
                   int actions = kActions) {
  Rng rng(seed);
  Batch b(static_cast<std::size_t>(rows), static_cast<std::size_t>(obs_dim), 1);
  for (int r = 0; r < rows; ++r) {
    for (float& x : b.obs(r)) x = rng.uniform(-1.0f, 1.0f);
    for (float& x : b.next_obs(r)) x = rng.uniform(-1.0f, 1.0f);
    b.action(r)[0] = static_cast<float>(rng.integer(actions));
    b.reward()[r] = rng.uniform(-1.0f, 1.0f);
    b.terminated()[r] = rng.uniform() < terminal_fraction ? 1.0f : 0.0f;
  }
  return b;
}

std::vector<std::uint8_t> snapshot(const Learner& l) {
  ArchiveWriter w;
  l.save(w);
  return w.serialize();
}

float act_once(Learner& l, std::span<const float> obs, ActMode mode = ActMode::greedy) {
  float a[1];
  l.act(obs, mode, a);
  return a[0];
}

double report_value(Learner& l, const std::string& name) {
  Metrics m;
  l.report(m);
  for (const auto& [k, v] : m.values())
    if (k == name) return v;
  ADD_FAILURE() << "no metric " << name;
  return 0;
}

// Q(s, .) of one observation through a copy of a network.
std::vector<float> q_of(const QNetwork& net, std::span<const float> obs) {
  QNetwork copy = net;
  const auto q = copy.forward(obs.data(), 1);
  return {q.begin(), q.end()};
}

std::vector<float> all_params(const QNetwork& net) {
  std::vector<float> p;
  for (int i = 0; i < net.num_groups(); ++i) p.insert(p.end(), net.group_params(i).begin(), net.group_params(i).end());
  return p;
}

// A MinAtar-like spec: a Box of height * width * channels floats in [0, 1] with its image
// shape, and 6 actions.
EnvSpec image_spec(int height = 10, int width = 10, int channels = 4, int actions = 6) {
  EnvSpec spec;
  spec.observation = Space::box(static_cast<std::size_t>(height * width * channels), 0.0f, 1.0f);
  spec.observation_shape = {static_cast<std::size_t>(height), static_cast<std::size_t>(width),
                            static_cast<std::size_t>(channels)};
  spec.action = Space::discrete(actions);
  spec.max_episode_steps = 100;
  return spec;
}

// Random sparse binary images (about one pixel in eight of each channel lit), like MinAtar's.
Batch image_batch(int rows, std::uint64_t seed, int obs_dim = 400, int actions = 6) {
  Rng rng(seed);
  Batch b(static_cast<std::size_t>(rows), static_cast<std::size_t>(obs_dim), 1);
  for (int r = 0; r < rows; ++r) {
    for (float& x : b.obs(r)) x = rng.uniform() < 0.125f ? 1.0f : 0.0f;
    for (float& x : b.next_obs(r)) x = rng.uniform() < 0.125f ? 1.0f : 0.0f;
    b.action(r)[0] = static_cast<float>(rng.integer(actions));
    b.reward()[r] = rng.uniform(-1.0f, 1.0f);
    b.terminated()[r] = rng.uniform() < 0.25f ? 1.0f : 0.0f;
  }
  return b;
}

// ---- registration and parameters ----------------------------------------------------

TEST(DdqnPlugin, RegistersOneLearnerWithDocumentedSchema) {
  const PluginDescriptor* d = xplore_plugin_descriptor();
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->abi_version, kAbiVersion);
  EXPECT_STREQ(d->plugin_name, "ddqn");
  const auto& entries = d->components()->entries();
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].id, "ddqn-v1");
  EXPECT_EQ(entries[0].kind, ComponentKind::learner);
  ASSERT_TRUE(entries[0].make_learner);
  for (const char* key : {"hidden", "layers", "head_hidden", "dueling", "conv_filters", "conv_kernel", "conv_stride",
                          "double", "gamma", "lr", "optimizer", "rmsprop_decay", "rmsprop_eps", "rmsprop_centered",
                          "adam_eps", "target_update", "huber_delta", "grad_clip"}) {
    const ParamSpec* spec = entries[0].schema.find(key);
    ASSERT_NE(spec, nullptr) << key;
    EXPECT_FALSE(spec->doc.empty()) << key;
  }
  EXPECT_EQ(entries[0].schema.specs().size(), 18u);
  LearnerContext ctx{discrete_spec(), Rng(1), 1, "learner"};
  auto learner = entries[0].make_learner(apply_schema(entries[0].schema, Params{}), ctx);
  ASSERT_NE(learner, nullptr);
}

TEST(DdqnPlugin, DefaultsFollowDopamine) {
  const Config c = config_from_params(resolve({}));
  EXPECT_EQ(c.hidden, 512);
  EXPECT_EQ(c.layers, 1);
  EXPECT_EQ(c.head_hidden, 0);
  EXPECT_TRUE(c.dueling);
  EXPECT_TRUE(c.double_q);
  EXPECT_FLOAT_EQ(c.gamma, 0.99f);
  EXPECT_FLOAT_EQ(c.lr, 2.5e-4f);
  EXPECT_EQ(c.optimizer, OptimizerKind::rmsprop);
  EXPECT_FLOAT_EQ(c.rmsprop_decay, 0.95f);
  EXPECT_FLOAT_EQ(c.rmsprop_eps, 1e-5f);
  EXPECT_TRUE(c.rmsprop_centered);
  EXPECT_EQ(c.target_update, 2000);  // Dopamine's 8000 env steps at one update per 4
  EXPECT_FLOAT_EQ(c.huber_delta, 1.0f);
  EXPECT_EQ(c.grad_clip, 0.0f);
  // MinAtar's DQN convolution: 16 filters of 3x3, stride 1
  EXPECT_EQ(c.conv_filters, 16);
  EXPECT_EQ(c.conv_kernel, 3);
  EXPECT_EQ(c.conv_stride, 1);
}

TEST(DdqnPlugin, BoundsAndChoicesAreEnforced) {
  EXPECT_THROW(resolve({{"gamma", 1.5}}), ParamError);
  EXPECT_THROW(resolve({{"lr", 0.0}}), ParamError);
  EXPECT_THROW(resolve({{"target_update", std::int64_t{0}}}), ParamError);
  EXPECT_THROW(resolve({{"huber_delta", 0.0}}), ParamError);
  EXPECT_THROW(resolve({{"optimizer", std::string("sgd")}}), ParamError);
  EXPECT_THROW(resolve({{"layers", std::int64_t{0}}}), ParamError);
  EXPECT_THROW(resolve({{"conv_filters", std::int64_t{0}}}), ParamError);
  EXPECT_THROW(resolve({{"conv_kernel", std::int64_t{0}}}), ParamError);
  EXPECT_THROW(resolve({{"conv_stride", std::int64_t{0}}}), ParamError);
  EXPECT_NO_THROW(resolve({{"optimizer", std::string("adam")}, {"dueling", false}, {"double", false}}));
}

TEST(DdqnPlugin, RejectsBoxActionsWithAClearMessage) {
  EnvSpec spec;
  spec.observation = Space::box(3, -1.0f, 1.0f);
  spec.action = Space::box(1, -2.0f, 2.0f);
  try {
    make({}, 1, spec);
    FAIL() << "a Box action space was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("ddqn-v1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("Discrete"), std::string::npos) << msg;
    EXPECT_NE(msg.find("Box"), std::string::npos) << msg;
  }
}

// ---- the network --------------------------------------------------------------------

// The shape of a dense network (no convolution).
QNetworkShape dense_shape(int obs_dim, int actions, int hidden, int layers, int head_hidden, bool dueling) {
  QNetworkShape s;
  s.obs_dim = obs_dim;
  s.actions = actions;
  s.hidden = hidden;
  s.layers = layers;
  s.head_hidden = head_hidden;
  s.dueling = dueling;
  return s;
}

TEST(QNetwork, DuelingCombinesValueAndCentredAdvantage) {
  QNetwork net(dense_shape(3, 4, 8, 2, 5, true));
  net.init(Rng(3));
  ASSERT_EQ(net.num_blocks(), 3);
  EXPECT_STREQ(net.block_name(1), "value");
  EXPECT_EQ(net.block(1).output_dim(), 1);
  EXPECT_EQ(net.block(2).output_dim(), 4);
  const float obs[6] = {0.1f, -0.4f, 0.7f, -0.9f, 0.2f, 0.5f};
  const auto q_span = net.forward(obs, 2);
  const std::vector<float> q(q_span.begin(), q_span.end());
  for (int r = 0; r < 2; ++r) {
    nn::Mlp trunk = net.block(0), value = net.block(1), advantage = net.block(2);
    const auto h = trunk.forward(obs + 3 * r, 1);
    const std::vector<float> hv(h.begin(), h.end());
    const float v = value.forward(hv.data(), 1)[0];
    const auto a = advantage.forward(hv.data(), 1);
    float mean = 0;
    for (int k = 0; k < 4; ++k) mean += a[k] / 4.0f;
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(q[4 * r + k], v + a[k] - mean, 1e-5f) << "row " << r << " action " << k;
  }
}

TEST(QNetwork, PlainHeadHasTwoBlocks) {
  QNetwork net(dense_shape(3, 4, 8, 1, 0, false));
  EXPECT_EQ(net.num_blocks(), 2);
  EXPECT_STREQ(net.block_name(1), "q");
  EXPECT_EQ(net.block(1).sizes(), (std::vector<int>{8, 4}));
  EXPECT_EQ(net.num_params(), (3u * 8 + 8) + (8u * 4 + 4));
}

// L = sum_rk c_rk Q_rk; checks dL/dparams of every group against central differences
void check_gradient(bool dueling, bool image) {
  SCOPED_TRACE(std::string(dueling ? "dueling" : "plain") + (image ? ", conv trunk" : ""));
  const int rows = 3, actions = 3;
  QNetworkShape shape = dense_shape(2, actions, 6, 2, 4, dueling);
  if (image) {
    // a 5x4x2 image through 3 filters of 2x2 at stride 1 (4x3 output pixels)
    shape.obs_dim = 40;
    shape.image_shape = {5, 4, 2};
    shape.conv_filters = 3;
    shape.conv_kernel = 2;
  }
  QNetwork net(shape);
  net.init(Rng(11));
  EXPECT_EQ(net.has_conv(), image);
  Rng rng(4);
  std::vector<float> obs(static_cast<std::size_t>(rows) * shape.obs_dim), c(rows * actions);
  for (float& x : obs) x = rng.uniform(-1.0f, 1.0f);
  for (float& x : c) x = rng.uniform(-1.0f, 1.0f);
  auto loss = [&](QNetwork& n) {
    const auto q = n.forward(obs.data(), rows);
    double l = 0;
    for (int i = 0; i < rows * actions; ++i) l += static_cast<double>(c[i]) * q[i];
    return l;
  };
  net.zero_grad();
  loss(net);
  net.backward(c.data());
  for (int g = 0; g < net.num_groups(); ++g) {
    SCOPED_TRACE(net.group_name(g));
    const std::vector<float> analytic(net.group_grads(g).begin(), net.group_grads(g).end());
    double max_abs = 0;
    for (float x : analytic) max_abs = std::max(max_abs, static_cast<double>(std::abs(x)));
    EXPECT_GT(max_abs, 1e-3) << "group " << g << " got no gradient";
    for (std::size_t i = 0; i < analytic.size(); ++i) {
      QNetwork plus = net, minus = net;
      const float h = 1e-3f;
      plus.group_params(g)[i] += h;
      minus.group_params(g)[i] -= h;
      const double numeric = (loss(plus) - loss(minus)) / (2.0 * h);
      EXPECT_NEAR(analytic[i], numeric, 1e-3 + 1e-2 * std::abs(numeric)) << "group " << g << " param " << i;
    }
  }
}

TEST(QNetwork, BackwardMatchesFiniteDifferences) {
  check_gradient(true, false);
  check_gradient(false, false);
}

TEST(QNetwork, BackwardThroughTheConvTrunkMatchesFiniteDifferences) {
  check_gradient(true, true);
  check_gradient(false, true);
}

// ---- acting -------------------------------------------------------------------------

TEST(Ddqn, ActsGreedilyOnTheOnlineNetwork) {
  auto l = make(small(), 3);
  for (int k = 0; k < 5; ++k) l->update(random_batch(16, 50 + k));
  Rng rng(9);
  const Space space = discrete_spec().action;
  for (int k = 0; k < 50; ++k) {
    std::vector<float> obs(kObs);
    for (float& x : obs) x = rng.uniform(-1.0f, 1.0f);
    const auto q = q_of(l->online(), obs);
    const float a = act_once(*l, obs);
    const float a_span[1] = {a};
    ASSERT_TRUE(space.contains(a_span)) << a;
    EXPECT_EQ(a, static_cast<float>(std::max_element(q.begin(), q.end()) - q.begin()));
    EXPECT_EQ(act_once(*l, obs, ActMode::behaviour), a);  // behaviour is greedy; explorers add epsilon
  }
}

TEST(Ddqn, RejectsWrongSizesAndBadActions) {
  auto l = make(small(), 1);
  std::vector<float> obs(kObs + 1), action(1);
  EXPECT_THROW(l->act(obs, ActMode::greedy, action), std::invalid_argument);
  Batch wrong(4, kObs + 1, 1);
  EXPECT_THROW(l->update(wrong), std::invalid_argument);
  Batch right = random_batch(4, 1);
  std::vector<float> too_short(3);
  EXPECT_THROW(l->td_error(right, too_short), std::invalid_argument);
  for (float bad : {3.0f, -1.0f, 0.5f, std::nanf("")}) {
    Batch b = random_batch(4, 2);
    b.action(2)[0] = bad;
    try {
      l->update(b);
      FAIL() << "action " << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("row 2"), std::string::npos) << e.what();
    }
  }
}

// ---- targets and TD errors ----------------------------------------------------------

// Recomputes delta = Q(s, a) - (r + gamma (1 - done) Q'(s', a')) from copies of the networks.
void expect_td_by_hand(Ddqn& l, const Batch& batch, float gamma, bool double_q) {
  const int n = static_cast<int>(batch.size());
  std::vector<float> delta(n);
  l.td_error(batch, delta);
  int picks_differ = 0;
  for (int r = 0; r < n; ++r) {
    const auto q = q_of(l.online(), batch.obs(r));
    const auto q_next_online = q_of(l.online(), batch.next_obs(r));
    const auto q_next_target = q_of(l.target(), batch.next_obs(r));
    const auto online_pick = std::max_element(q_next_online.begin(), q_next_online.end()) - q_next_online.begin();
    const auto target_pick = std::max_element(q_next_target.begin(), q_next_target.end()) - q_next_target.begin();
    picks_differ += online_pick != target_pick;
    const float next = q_next_target[double_q ? online_pick : target_pick];
    const float y = batch.reward()[r] + gamma * (1.0f - batch.terminated()[r]) * next;
    const float expected = q[static_cast<std::size_t>(batch.action(r)[0])] - y;
    EXPECT_NEAR(delta[r], expected, 1e-5f * (1.0f + std::abs(expected))) << "row " << r;
  }
  // the check only means something where the two networks disagree on a'
  EXPECT_GT(picks_differ, 0);
}

TEST(Ddqn, TdErrorUsesTheDoubleDqnTarget) {
  for (bool double_q : {true, false}) {
    SCOPED_TRACE(double_q ? "double" : "plain max");
    // a target that lags far behind: it stays at the initial network
    auto l = make(small({{"double", double_q}, {"gamma", 0.9}, {"lr", 1e-2}, {"optimizer", std::string("adam")},
                         {"target_update", std::int64_t{1000}}}),
                  21);
    for (int k = 0; k < 30; ++k) l->update(random_batch(32, 400 + k));
    EXPECT_NE(all_params(l->online()), all_params(l->target()));
    expect_td_by_hand(*l, random_batch(64, 77, 0.3f), 0.9f, double_q);
  }
}

TEST(Ddqn, TdErrorWithoutBootstrapIsQMinusReward) {
  auto l = make(small({{"gamma", 0.0}}), 2);
  const Batch batch = random_batch(8, 5);
  std::vector<float> delta(8);
  l->td_error(batch, delta);
  for (int r = 0; r < 8; ++r) {
    const auto q = q_of(l->online(), batch.obs(r));
    EXPECT_NEAR(delta[r], q[static_cast<std::size_t>(batch.action(r)[0])] - batch.reward()[r], 1e-6f);
  }
}

TEST(Ddqn, TargetIsCopiedEveryTargetUpdateCalls) {
  auto l = make(small({{"target_update", std::int64_t{3}}, {"optimizer", std::string("adam")}}), 4);
  const auto initial = all_params(l->target());
  EXPECT_EQ(initial, all_params(l->online()));  // the target starts as a copy
  l->update(random_batch(8, 1));
  l->update(random_batch(8, 2));
  EXPECT_EQ(all_params(l->target()), initial);
  EXPECT_NE(all_params(l->online()), initial);
  l->update(random_batch(8, 3));
  EXPECT_EQ(all_params(l->target()), all_params(l->online()));
  const auto copied = all_params(l->target());
  l->update(random_batch(8, 4));
  EXPECT_EQ(all_params(l->target()), copied);
  EXPECT_EQ(l->num_updates(), 4u);
}

// ---- learning -----------------------------------------------------------------------

TEST(Ddqn, QRegressesToTheRewardWithGammaZero) {
  for (const char* optimizer : {"rmsprop", "adam"}) {
    SCOPED_TRACE(optimizer);
    auto l = make(small({{"gamma", 0.0}, {"hidden", std::int64_t{64}}, {"optimizer", std::string(optimizer)},
                         {"lr", 1e-3}}),
                  4);
    // a fixed batch whose reward is a smooth function of state and action
    Batch batch = random_batch(64, 8);
    for (int r = 0; r < 64; ++r) {
      const float a = batch.action(r)[0];
      batch.reward()[r] = 0.5f * batch.obs(r)[0] * (a - 1.0f) + 0.3f * batch.obs(r)[1] - 0.2f * a;
    }
    l->update(batch);
    const double first = report_value(*l, "loss");
    for (int k = 0; k < 1500; ++k) l->update(batch);
    report_value(*l, "loss");
    for (int k = 0; k < 20; ++k) l->update(batch);
    const double last = report_value(*l, "loss");
    EXPECT_TRUE(std::isfinite(first) && std::isfinite(last));
    EXPECT_LT(last, 0.02 * first) << "first " << first << ", last " << last;
  }
}

// A two-step chain: from s0 action 1 leads to s1 (reward 0), action 0 ends with 0.1;
// from s1 action 0 ends with 1, action 1 ends with 0. The greedy path needs bootstrapping.
TEST(Ddqn, BootstrapsThroughATwoStepChain) {
  for (bool dueling : {true, false}) {
    SCOPED_TRACE(dueling ? "dueling" : "plain");
    const EnvSpec spec = discrete_spec(2, 2);
    auto l = make({{"hidden", std::int64_t{32}}, {"layers", std::int64_t{2}}, {"optimizer", std::string("adam")},
                   {"lr", 1e-3}, {"gamma", 0.9}, {"target_update", std::int64_t{50}}, {"dueling", dueling}},
                  6, spec);
    Rng rng(3);
    Batch b(32, 2, 1);
    const float s0[2] = {1.0f, 0.0f}, s1[2] = {0.0f, 1.0f};
    for (int k = 0; k < 1500; ++k) {
      for (int r = 0; r < 32; ++r) {
        const bool first = rng.uniform() < 0.5f;
        const int a = static_cast<int>(rng.integer(2));
        std::copy(first ? s0 : s1, (first ? s0 : s1) + 2, b.obs(r).begin());
        std::copy(s1, s1 + 2, b.next_obs(r).begin());
        b.action(r)[0] = static_cast<float>(a);
        if (first) {
          b.reward()[r] = a == 1 ? 0.0f : 0.1f;
          b.terminated()[r] = a == 1 ? 0.0f : 1.0f;
        } else {
          b.reward()[r] = a == 0 ? 1.0f : 0.0f;
          b.terminated()[r] = 1.0f;
        }
      }
      l->update(b);
    }
    EXPECT_EQ(act_once(*l, s0), 1.0f);
    EXPECT_EQ(act_once(*l, s1), 0.0f);
    const auto q0 = q_of(l->online(), s0);
    EXPECT_NEAR(q0[1], 0.9f, 0.05f);
    EXPECT_NEAR(q0[0], 0.1f, 0.05f);
  }
}

TEST(Ddqn, GradientClippingLimitsTheStep) {
  auto moved = [](float clip) {
    auto l = make(small({{"grad_clip", static_cast<double>(clip)}}), 8);
    const auto before = all_params(l->online());
    l->update(random_batch(16, 3));
    const auto after = all_params(l->online());
    double most = 0;
    for (std::size_t i = 0; i < before.size(); ++i) most = std::max(most, static_cast<double>(std::abs(after[i] - before[i])));
    return most;
  };
  // RMSProp's first step is about lr / sqrt(decay (1 - decay)) unless eps dominates a tiny gradient
  EXPECT_GT(moved(0.0f), 1e-4);
  EXPECT_LT(moved(1e-9f), 1e-6);
}

// ---- reports, checkpoints and determinism -------------------------------------------

TEST(Ddqn, ReportAveragesSinceTheLastReport) {
  auto l = make(small(), 1);
  Metrics empty;
  l->report(empty);
  ASSERT_EQ(empty.values().size(), 2u);
  for (const auto& [k, v] : empty.values()) EXPECT_TRUE(std::isnan(v)) << k << " before any update";
  const Batch batch = random_batch(8, 1);
  l->update(batch);
  l->update(batch);
  Metrics m;
  l->report(m);
  ASSERT_EQ(m.values().size(), 2u);
  EXPECT_EQ(m.values()[0].first, "loss");
  EXPECT_EQ(m.values()[1].first, "q_mean");
  for (const auto& [k, v] : m.values()) EXPECT_TRUE(std::isfinite(v)) << k;
  Metrics again;
  l->report(again);
  for (const auto& [k, v] : again.values()) EXPECT_TRUE(std::isnan(v)) << k << " should be empty after a report";
}

TEST(Ddqn, SaveLoadRoundTripContinuesIdentically) {
  for (const char* optimizer : {"rmsprop", "adam"}) {
    for (bool dueling : {true, false}) {
      SCOPED_TRACE(std::string(optimizer) + (dueling ? " dueling" : " plain"));
      const auto settings = small({{"optimizer", std::string(optimizer)}, {"dueling", dueling},
                                   {"target_update", std::int64_t{4}}, {"grad_clip", 1.0}});
      auto a = make(settings, 11);
      for (int k = 0; k < 6; ++k) a->update(random_batch(32, 100 + k));
      const std::vector<float> obs{0.3f, -0.2f, 0.9f, 0.1f};

      // restore into a learner made from another seed, with half a report window pending
      auto b = make(settings, 999);
      ASSERT_NE(all_params(a->online()), all_params(b->online()));
      const auto bytes = snapshot(*a);
      b->load(ArchiveReader::parse(bytes));
      EXPECT_EQ(snapshot(*b), bytes);
      EXPECT_EQ(b->num_updates(), a->num_updates());

      // the same actions, TD errors, training and reports from here on (target copies included)
      for (int k = 0; k < 7; ++k) {
        const Batch batch = random_batch(32, 200 + k);
        a->update(batch);
        b->update(batch);
        std::vector<float> ta(32), tb(32);
        a->td_error(batch, ta);
        b->td_error(batch, tb);
        EXPECT_EQ(ta, tb);
        EXPECT_EQ(act_once(*a, obs), act_once(*b, obs));
      }
      EXPECT_EQ(snapshot(*a), snapshot(*b));
      EXPECT_EQ(report_value(*a, "loss"), report_value(*b, "loss"));
    }
  }
}

TEST(Ddqn, LoadRejectsAnotherOptimizerOrHead) {
  auto rmsprop = make(small(), 1);
  auto adam = make(small({{"optimizer", std::string("adam")}}), 1);
  auto plain = make(small({{"dueling", false}}), 1);
  EXPECT_THROW(adam->load(ArchiveReader::parse(snapshot(*rmsprop))), ArchiveError);
  try {
    plain->load(ArchiveReader::parse(snapshot(*rmsprop)));
    FAIL() << "a dueling checkpoint loaded into a plain head";
  } catch (const ArchiveError& e) {
    EXPECT_NE(std::string(e.what()).find("dueling"), std::string::npos) << e.what();
  }
  auto wider = make(small({{"hidden", std::int64_t{32}}}), 1);
  EXPECT_THROW(wider->load(ArchiveReader::parse(snapshot(*rmsprop))), ArchiveError);
}

TEST(Ddqn, SameSeedGivesIdenticalRunsAndAnotherSeedDiffers) {
  const auto settings = small({{"target_update", std::int64_t{2}}});
  auto a = make(settings, 5), b = make(settings, 5), c = make(settings, 6);
  const std::vector<float> obs{0.1f, 0.2f, 0.3f, 0.4f};
  for (int k = 0; k < 6; ++k) {
    const Batch batch = random_batch(16, 300 + k);
    a->update(batch);
    b->update(batch);
    c->update(batch);
    EXPECT_EQ(act_once(*a, obs), act_once(*b, obs));
  }
  EXPECT_EQ(snapshot(*a), snapshot(*b));
  EXPECT_NE(snapshot(*a), snapshot(*c));
}

// ---- the conv trunk on image observations -------------------------------------------

TEST(DdqnImage, AnImageShapeGivesAConvTrunkOfTheConfiguredShape) {
  auto l = make(small({{"hidden", std::int64_t{32}}, {"layers", std::int64_t{1}}}), 3, image_spec());
  const QNetwork& net = l->online();
  ASSERT_TRUE(net.has_conv());
  EXPECT_EQ(net.conv().shape(), (nn::ConvShape{10, 10, 4, 16, 3, 1}));
  EXPECT_EQ(net.conv().activation(), nn::Activation::relu);
  EXPECT_EQ(net.block(0).sizes(), (std::vector<int>{8 * 8 * 16, 32}));
  ASSERT_EQ(net.num_groups(), 4);
  EXPECT_STREQ(net.group_name(0), "conv");
  EXPECT_STREQ(net.group_name(1), "trunk");
  EXPECT_STREQ(net.group_name(3), "advantage");
  const std::size_t conv_params = 16 * 3 * 3 * 4 + 16;
  EXPECT_EQ(net.num_params(), conv_params + (1024u * 32 + 32) + (32u + 1) + (32u * 6 + 6));
  EXPECT_EQ(all_params(l->target()), all_params(net));  // the target starts as a copy

  // other settings, stride 2 on a 7x9 image
  auto wide = make(small({{"conv_filters", std::int64_t{5}}, {"conv_kernel", std::int64_t{3}},
                          {"conv_stride", std::int64_t{2}}, {"dueling", false}}),
                   3, image_spec(7, 9, 2, 4));
  EXPECT_EQ(wide->online().conv().shape(), (nn::ConvShape{7, 9, 2, 5, 3, 2}));
  EXPECT_EQ(wide->online().block(0).input_dim(), 3 * 4 * 5);

  // a plain vector keeps the dense network
  auto dense = make(small(), 3);
  EXPECT_FALSE(dense->online().has_conv());
  EXPECT_EQ(dense->online().num_groups(), dense->online().num_blocks());
}

TEST(DdqnImage, ActsAndGivesTdErrorsOfTheRightShape) {
  auto l = make(small(), 5, image_spec());
  const Batch batch = image_batch(16, 7);
  l->update(batch);
  std::vector<float> delta(16);
  l->td_error(batch, delta);
  for (int r = 0; r < 16; ++r) {
    EXPECT_TRUE(std::isfinite(delta[r])) << r;
    // the TD error by hand from copies of the networks (double DQN)
    const auto q = q_of(l->online(), batch.obs(r));
    ASSERT_EQ(q.size(), 6u);
    const auto q_next_online = q_of(l->online(), batch.next_obs(r));
    const auto q_next_target = q_of(l->target(), batch.next_obs(r));
    const auto pick = std::max_element(q_next_online.begin(), q_next_online.end()) - q_next_online.begin();
    const float y = batch.reward()[r] + 0.99f * (1.0f - batch.terminated()[r]) * q_next_target[pick];
    const float expected = q[static_cast<std::size_t>(batch.action(r)[0])] - y;
    EXPECT_NEAR(delta[r], expected, 1e-5f * (1.0f + std::abs(expected))) << r;
    const float a = act_once(*l, batch.obs(r));
    EXPECT_EQ(a, static_cast<float>(std::max_element(q.begin(), q.end()) - q.begin()));
  }
  std::vector<float> wrong(401), action(1);
  EXPECT_THROW(l->act(wrong, ActMode::greedy, action), std::invalid_argument);
}

TEST(DdqnImage, RejectsImageShapesThatDoNotFit) {
  EnvSpec spec = image_spec();
  spec.observation_shape = {10, 10, 3};  // 300 floats, the Box has 400
  EXPECT_THROW(make(small(), 1, spec), std::invalid_argument);
  spec.observation_shape = {20, 20};
  EXPECT_THROW(make(small(), 1, spec), std::invalid_argument);
  try {
    make(small({{"conv_kernel", std::int64_t{11}}}), 1, image_spec());
    FAIL() << "an 11x11 kernel was accepted on a 10x10 image";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("ddqn-v1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("conv_kernel"), std::string::npos) << msg;
  }
}

TEST(DdqnImage, FewStepsReduceTheLossOnAFixedBatch) {
  for (const char* optimizer : {"rmsprop", "adam"}) {
    SCOPED_TRACE(optimizer);
    // MinAtar's network (conv 16 3x3, dense 128) and a fixed batch; gamma 0 makes the
    // target the reward, so the loss can only fall by fitting it
    auto l = make({{"hidden", std::int64_t{128}}, {"gamma", 0.0}, {"optimizer", std::string(optimizer)},
                   {"lr", 1e-3}},
                  8, image_spec());
    Batch batch = image_batch(32, 9);
    for (int r = 0; r < 32; ++r) {
      // a reward that depends on the image and the action
      float lit = 0;
      for (int p = 0; p < 25; ++p) lit += batch.obs(r)[static_cast<std::size_t>(p * 4)];
      batch.reward()[r] = 0.3f * lit - 0.2f * batch.action(r)[0];
    }
    l->update(batch);
    const double first = report_value(*l, "loss");
    for (int k = 0; k < 60; ++k) l->update(batch);
    report_value(*l, "loss");
    l->update(batch);
    const double last = report_value(*l, "loss");
    EXPECT_TRUE(std::isfinite(first) && std::isfinite(last));
    EXPECT_LT(last, 0.2 * first) << "first " << first << ", last " << last;
    // the convolution learned too
    auto fresh = make({{"hidden", std::int64_t{128}}, {"gamma", 0.0}, {"optimizer", std::string(optimizer)}}, 8,
                      image_spec());
    EXPECT_NE(std::vector<float>(l->online().conv().params().begin(), l->online().conv().params().end()),
              std::vector<float>(fresh->online().conv().params().begin(), fresh->online().conv().params().end()));
  }
}

TEST(DdqnImage, SaveLoadRoundTripContinuesIdentically) {
  for (const char* optimizer : {"rmsprop", "adam"}) {
    for (bool dueling : {true, false}) {
      SCOPED_TRACE(std::string(optimizer) + (dueling ? " dueling" : " plain"));
      const auto settings = small({{"optimizer", std::string(optimizer)}, {"dueling", dueling},
                                   {"target_update", std::int64_t{3}}, {"grad_clip", 1.0}});
      auto a = make(settings, 11, image_spec());
      for (int k = 0; k < 4; ++k) a->update(image_batch(16, 100 + k));
      auto b = make(settings, 999, image_spec());
      ASSERT_NE(all_params(a->online()), all_params(b->online()));
      const auto bytes = snapshot(*a);
      b->load(ArchiveReader::parse(bytes));
      EXPECT_EQ(snapshot(*b), bytes);
      EXPECT_EQ(all_params(b->online()), all_params(a->online()));
      EXPECT_EQ(all_params(b->target()), all_params(a->target()));
      for (int k = 0; k < 4; ++k) {
        const Batch batch = image_batch(16, 200 + k);
        a->update(batch);
        b->update(batch);
        std::vector<float> ta(16), tb(16);
        a->td_error(batch, ta);
        b->td_error(batch, tb);
        EXPECT_EQ(ta, tb);
        EXPECT_EQ(act_once(*a, batch.obs(0)), act_once(*b, batch.obs(0)));
      }
      EXPECT_EQ(snapshot(*a), snapshot(*b));
    }
  }
}

TEST(DdqnImage, LoadRejectsTheOtherTrunkOrAnotherConvolution) {
  auto conv = make(small(), 1, image_spec());
  auto dense = make(small(), 1, discrete_spec(400, 6));
  try {
    dense->load(ArchiveReader::parse(snapshot(*conv)));
    FAIL() << "a conv checkpoint loaded into a dense learner";
  } catch (const ArchiveError& e) {
    EXPECT_NE(std::string(e.what()).find("conv trunk"), std::string::npos) << e.what();
  }
  EXPECT_THROW(conv->load(ArchiveReader::parse(snapshot(*dense))), ArchiveError);
  auto more_filters = make(small({{"conv_filters", std::int64_t{8}}}), 1, image_spec());
  try {
    more_filters->load(ArchiveReader::parse(snapshot(*conv)));
    FAIL() << "a 16-filter checkpoint loaded into an 8-filter learner";
  } catch (const ArchiveError& e) {
    EXPECT_NE(std::string(e.what()).find("10x10x4 -> 16 3x3/1"), std::string::npos) << e.what();
  }
}

// A dense checkpoint written before the conv trunk existed (no "trunk" entry) still loads.
TEST(DdqnImage, DenseCheckpointsWithoutATrunkEntryStillLoad) {
  auto a = make(small(), 2);
  a->update(random_batch(8, 1));
  ArchiveWriter w;
  a->save(w);
  const ArchiveReader full = ArchiveReader::from(w);
  ASSERT_EQ(full.get_string("trunk"), "dense");

  // the same checkpoint in the earlier layout: every entry but "trunk"
  ArchiveWriter stripped;
  stripped.put_string("optimizer", full.get_string("optimizer"));
  stripped.put_string("head", full.get_string("head"));
  a->online().save(stripped, "online");
  a->target().save(stripped, "target");
  for (int i = 0; i < a->online().num_groups(); ++i) {
    const std::string name = std::string("optimizer_state/") + a->online().group_name(i);
    const ArchiveReader r = full.scope(name);
    ArchiveWriter out = stripped.scope(name);
    for (const char* key : {"square_avg", "grad_avg", "momentum"}) out.put_floats(key, r.get_float_vector(key));
  }
  stripped.put_u64("updates", full.get_u64("updates"));
  for (const char* average : {"loss", "q_mean"}) {
    const ArchiveReader r = full.scope(average);
    ArchiveWriter out = stripped.scope(average);
    for (const char* key : {"sum", "sum_sq", "max"}) out.put_f64(key, r.get_f64(key));
    out.put_u64("count", r.get_u64("count"));
  }
  const ArchiveReader old = ArchiveReader::from(stripped);
  ASSERT_FALSE(old.has("trunk"));

  auto c = make(small(), 77);
  c->load(old);
  EXPECT_EQ(snapshot(*c), snapshot(*a));
  // and a conv learner refuses it
  auto conv = make(small({{"conv_kernel", std::int64_t{2}}}), 1, image_spec(2, 2, 1, kActions));
  EXPECT_THROW(conv->load(old), ArchiveError);
}

#ifdef DDQN_COUNT_ALLOCS
TEST(Ddqn, WarmUpdatesActsAndTdErrorsDoNotAllocate) {
  for (const char* optimizer : {"rmsprop", "adam"}) {
    for (bool dueling : {true, false}) {
     for (bool image : {false, true}) {
      SCOPED_TRACE(std::string(optimizer) + (dueling ? " dueling" : " plain") + (image ? " conv" : ""));
      auto l = make(small({{"optimizer", std::string(optimizer)}, {"dueling", dueling},
                           {"target_update", std::int64_t{1}}, {"grad_clip", 0.5}}),
                    1, image ? image_spec() : discrete_spec());
      const Batch batch = image ? image_batch(32, 3) : random_batch(32, 3);
      std::vector<float> delta(32), action(1);
      const std::vector<float> obs(batch.obs(5).begin(), batch.obs(5).end());
      // warm up every path once
      for (int k = 0; k < 2; ++k) {
        l->update(batch);
        l->td_error(batch, delta);
        l->act(obs, ActMode::greedy, action);
      }
      g_allocs = 0;
      g_counting = true;
      for (int k = 0; k < 3; ++k) {
        l->update(batch);
        l->td_error(batch, delta);
        l->act(obs, ActMode::greedy, action);
      }
      g_counting = false;
      EXPECT_EQ(g_allocs.load(), 0);
     }
    }
  }
}
#endif

}  // namespace
}  // namespace xplore::ddqn
