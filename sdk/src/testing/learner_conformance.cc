// SPDX-License-Identifier: MIT
// The Learner conformance suite: valid actions, finite updates, the TD error's formula,
// determinism, save/load.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "xplore/testing/conformance.h"

namespace xplore::testing {

// The case registry lives beside the suite so that linking a program that adds cases
// (from the static conformance library) also links this suite's instantiation.
std::vector<LearnerCase>& learner_store() {
  static std::vector<LearnerCase> v;
  return v;
}
void add_learner_case(LearnerCase c) { learner_store().push_back(std::move(c)); }
const std::vector<LearnerCase>& learner_cases() { return learner_store(); }

namespace {

constexpr std::size_t kBatch = 32;

class LearnerConformance : public ::testing::TestWithParam<LearnerCase> {
 protected:
  const EnvSpec& spec() const { return GetParam().spec; }

  Batch random_batch(std::uint64_t seed) const {
    Batch b(kBatch, spec().observation.dim(), spec().action.dim());
    Rng rng(seed);
    fill_random_batch(spec(), rng, b);
    return b;
  }

  // Actions (greedy and behaviour) for a fixed set of observations, flattened.
  std::vector<float> actions(Learner& l) const {
    Batch probe = random_batch(99);
    std::vector<float> out, a(spec().action.dim());
    for (std::size_t i = 0; i < 8; ++i) {
      l.act(probe.obs(i), ActMode::greedy, a);
      out.insert(out.end(), a.begin(), a.end());
      l.act(probe.obs(i), ActMode::behaviour, a);
      out.insert(out.end(), a.begin(), a.end());
    }
    return out;
  }

  std::vector<float> td(Learner& l) const {
    Batch probe = random_batch(77);
    std::vector<float> out(probe.size());
    l.td_error(probe, out);
    return out;
  }

  static void train(Learner& l, const std::vector<Batch>& batches) {
    for (const auto& b : batches) l.update(b);
  }

  std::vector<Batch> batches(std::uint64_t first_seed, int n) const {
    std::vector<Batch> v;
    for (int i = 0; i < n; ++i) v.push_back(random_batch(first_seed + i));
    return v;
  }
};

TEST_P(LearnerConformance, actions_inside_action_space) {
  auto l = GetParam().make(1);
  train(*l, batches(10, 5));
  Batch probe = random_batch(3);
  std::vector<float> a(spec().action.dim());
  for (std::size_t i = 0; i < probe.size(); ++i) {
    for (ActMode mode : {ActMode::greedy, ActMode::behaviour}) {
      l->act(probe.obs(i), mode, a);
      ASSERT_TRUE(spec().action.contains(a)) << "action outside " << spec().action.describe();
    }
  }
}

TEST_P(LearnerConformance, updates_and_td_errors_finite_on_random_batches) {
  auto l = GetParam().make(2);
  for (const auto& b : batches(20, 20)) {
    l->update(b);
    std::vector<float> delta(b.size());
    l->td_error(b, delta);
    for (float d : delta) ASSERT_TRUE(std::isfinite(d)) << "td_error not finite";
  }
  Metrics m;
  l->report(m);
  for (const auto& [name, value] : m.values()) EXPECT_TRUE(std::isfinite(value)) << "metric " << name;
}

// td_error keeps learner.h's formula at terminal transitions, delta = Q(s, a) - r: one
// more reward lowers delta by exactly that, and the next state is never bootstrapped from
// (`xplore render --values` reads Q(s, a) this way from any learner)
TEST_P(LearnerConformance, td_error_at_terminal_transitions_is_q_minus_reward) {
  auto l = GetParam().make(3);
  train(*l, batches(50, 5));
  Batch terminal = random_batch(51);
  std::fill(terminal.terminated().begin(), terminal.terminated().end(), 1.0f);
  std::vector<float> delta(terminal.size()), shifted(terminal.size());
  l->td_error(terminal, delta);
  Batch other = terminal;
  Rng rng(52);
  for (std::size_t i = 0; i < other.size(); ++i) {
    other.reward()[i] += 1.0f;
    spec().observation.sample(rng, other.next_obs(i));
  }
  l->td_error(other, shifted);
  for (std::size_t i = 0; i < terminal.size(); ++i)
    EXPECT_NEAR(delta[i] - shifted[i], 1.0f, 1e-4f * (1.0f + std::abs(delta[i])))
        << "row " << i << ": at a terminal transition, a reward higher by 1 and another next state moved delta from "
        << delta[i] << " to " << shifted[i] << " (expected Q(s, a) - r, lower by exactly 1)";
}

// update learns from its batches: ten updates change the learner's TD errors on a probe
// batch, and ten on other batches change them otherwise (an update that does nothing, or
// that ignores its batch, fails)
TEST_P(LearnerConformance, update_learns_from_its_batches) {
  auto untrained = GetParam().make(9);
  auto trained = GetParam().make(9);
  auto trained_otherwise = GetParam().make(9);
  train(*trained, batches(80, 10));
  train(*trained_otherwise, batches(180, 10));
  const auto before = td(*untrained);
  const auto after = td(*trained);
  EXPECT_NE(before, after) << "10 updates left every TD error as it was: update learned nothing";
  EXPECT_NE(after, td(*trained_otherwise)) << "training on other batches gave the same TD errors: update ignores its batch";
}

TEST_P(LearnerConformance, deterministic_for_a_seed) {
  auto a = GetParam().make(5);
  auto b = GetParam().make(5);
  const auto data = batches(30, 6);
  train(*a, data);
  train(*b, data);
  EXPECT_EQ(actions(*a), actions(*b));
  EXPECT_EQ(td(*a), td(*b));
}

TEST_P(LearnerConformance, another_seed_changes_the_networks) {
  auto a = GetParam().make(5);
  auto b = GetParam().make(6);
  EXPECT_NE(td(*a), td(*b)) << "seeds 5 and 6 gave identical td errors";
}

TEST_P(LearnerConformance, save_then_load_round_trip) {
  auto original = GetParam().make(7);
  train(*original, batches(40, 5));
  ArchiveWriter w;
  original->save(w);
  const auto bytes = w.serialize();

  auto restored = GetParam().make(8);  // another seed: everything must come from the archive
  restored->load(ArchiveReader::parse(bytes));
  EXPECT_EQ(actions(*original), actions(*restored)) << "actions differ right after load";
  EXPECT_EQ(td(*original), td(*restored)) << "td errors differ right after load";

  const auto more = batches(60, 4);
  train(*original, more);
  train(*restored, more);
  EXPECT_EQ(actions(*original), actions(*restored)) << "actions differ after further training";
  EXPECT_EQ(td(*original), td(*restored)) << "td errors differ after further training";
}

}  // namespace

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(LearnerConformance);
INSTANTIATE_TEST_SUITE_P(Learner, LearnerConformance, ::testing::ValuesIn(learner_cases()), [](const auto& info) { return test_name(info.param.name, info.index); });

}  // namespace xplore::testing
