// SPDX-License-Identifier: MIT
// The Explorer conformance suite: actors, batches, determinism and save/load.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "xplore/testing/conformance.h"

namespace xplore::testing {

// The case registry lives beside the suite so that linking a program that adds cases
// (from the static conformance library) also links this suite's instantiation.
std::vector<ExplorerCase>& explorer_store() {
  static std::vector<ExplorerCase> v;
  return v;
}
void add_explorer_case(ExplorerCase c) { explorer_store().push_back(std::move(c)); }
const std::vector<ExplorerCase>& explorer_cases() { return explorer_store(); }

namespace {

// A small world for an explorer: its actors' streams filled with random transitions,
// driven for a number of iterations the way the trainer drives it.
struct World {
  ExplorerRig rig;
  std::vector<std::unique_ptr<ReplayBuffer>> streams;
  std::vector<ReplayBuffer*> views;
  Batch batch;
  Rng data;
  // every transition added to a stream, as obs, action, next_obs, terminated
  std::vector<std::vector<float>> added;

  World(const ExplorerCase& c, std::uint64_t seed) : rig(c.make(seed)), data(seed + 1000) {
    const auto& spec = c.spec;
    const int actors = rig.explorer->num_actors();
    for (int i = 0; i < actors; ++i) {
      streams.push_back(std::make_unique<ReplayBuffer>(1000, spec.observation.dim(), spec.action.dim()));
      views.push_back(streams.back().get());
    }
    batch.resize(c.batch_size, spec.observation.dim(), spec.action.dim());
  }

  // Each actor acts on a random observation; the transition goes to its stream, then
  // the learner and explorer train. Returns everything observable, flattened.
  std::vector<float> drive(const EnvSpec& spec, int iterations) {
    std::vector<float> trace;
    Batch one(1, spec.observation.dim(), spec.action.dim());
    std::vector<float> action(spec.action.dim());
    for (int it = 0; it < iterations; ++it) {
      for (int a = 0; a < static_cast<int>(streams.size()); ++a) {
        fill_random_batch(spec, data, one);
        rig.explorer->act(a, one.obs(0), action);
        trace.insert(trace.end(), action.begin(), action.end());
        const bool term = one.terminated()[0] > 0.5f;
        streams[a]->add(one.obs(0), action, one.reward()[0], one.next_obs(0), term);
        added.push_back(row(one.obs(0), action, one.next_obs(0), term ? 1.0f : 0.0f));
        TransitionView t{one.obs(0), action, one.reward()[0], one.next_obs(0), term, false};
        rig.explorer->observe(a, t);
      }
      rig.explorer->make_batch(views, batch);
      trace.insert(trace.end(), batch.reward().begin(), batch.reward().end());
      trace.insert(trace.end(), batch.action_data(), batch.action_data() + batch.size() * batch.act_dim());
      rig.learner->update(batch);
      rig.explorer->update(views);
    }
    return trace;
  }

  static std::vector<float> row(std::span<const float> obs, std::span<const float> action,
                                std::span<const float> next_obs, float terminated) {
    std::vector<float> r(obs.begin(), obs.end());
    r.insert(r.end(), action.begin(), action.end());
    r.insert(r.end(), next_obs.begin(), next_obs.end());
    r.push_back(terminated);
    return r;
  }
};

class ExplorerConformance : public ::testing::TestWithParam<ExplorerCase> {};

TEST_P(ExplorerConformance, actors_declared_and_actions_inside_space) {
  World w(GetParam(), 1);
  ASSERT_GE(w.rig.explorer->num_actors(), 1);
  EXPECT_EQ(check_actor_names(*w.rig.explorer), "") << "the actors' names make metric columns";
  const auto& spec = GetParam().spec;
  std::vector<float> action(spec.action.dim());
  Batch probe(20, spec.observation.dim(), spec.action.dim());
  Rng rng(4);
  fill_random_batch(spec, rng, probe);
  w.drive(spec, 5);
  for (int a = 0; a < w.rig.explorer->num_actors(); ++a)
    for (std::size_t i = 0; i < probe.size(); ++i) {
      w.rig.explorer->act(a, probe.obs(i), action);
      ASSERT_TRUE(spec.action.contains(action)) << "actor " << a << " gave an action outside "
                                                << spec.action.describe();
    }
  const auto policies = w.rig.explorer->eval_policies();
  for (int p = 0; p < static_cast<int>(policies.size()); ++p) {
    w.rig.explorer->eval_act(p, probe.obs(0), action);
    EXPECT_TRUE(spec.action.contains(action)) << "eval policy " << policies[p];
  }
}

TEST_P(ExplorerConformance, batches_full_and_rewards_finite) {
  World w(GetParam(), 2);
  w.drive(GetParam().spec, 10);
  for (float r : w.batch.reward()) ASSERT_TRUE(std::isfinite(r)) << "shaped reward not finite";
  for (float t : w.batch.terminated()) ASSERT_TRUE(t == 0.0f || t == 1.0f);
  Metrics m;
  w.rig.explorer->report(m);
  for (const auto& [name, value] : m.values()) EXPECT_TRUE(std::isfinite(value)) << "metric " << name;
}

// make_batch fills every row from the actors' streams: a batch that starts as NaN in every
// field must come back with each row's observation, action, next observation and
// termination those of a transition the streams hold, and a finite reward
TEST_P(ExplorerConformance, make_batch_writes_every_row_from_the_streams) {
  World w(GetParam(), 6);
  w.drive(GetParam().spec, 10);
  Batch& b = w.batch;
  const float nan = std::nanf("");
  const std::size_t obs = b.obs_dim(), act = b.act_dim();
  std::fill(b.obs_data(), b.obs_data() + b.size() * obs, nan);
  std::fill(b.action_data(), b.action_data() + b.size() * act, nan);
  std::fill(b.next_obs_data(), b.next_obs_data() + b.size() * obs, nan);
  std::fill(b.reward().begin(), b.reward().end(), nan);
  std::fill(b.terminated().begin(), b.terminated().end(), nan);
  w.rig.explorer->make_batch(w.views, b);
  for (std::size_t i = 0; i < b.size(); ++i) {
    ASSERT_TRUE(std::isfinite(b.reward()[i])) << "row " << i << ": reward not written (or not finite)";
    const auto r = World::row(b.obs(i), b.action(i), b.next_obs(i), b.terminated()[i]);
    const bool held = std::find(w.added.begin(), w.added.end(), r) != w.added.end();
    ASSERT_TRUE(held) << "row " << i << " of " << b.size()
                      << " is no transition of the streams (a field was left unwritten or changed)";
  }
}

TEST_P(ExplorerConformance, deterministic_for_a_seed) {
  World a(GetParam(), 3), b(GetParam(), 3);
  EXPECT_EQ(a.drive(GetParam().spec, 8), b.drive(GetParam().spec, 8));
}

TEST_P(ExplorerConformance, save_then_load_round_trip) {
  World original(GetParam(), 4);
  original.drive(GetParam().spec, 6);
  ArchiveWriter w;
  auto explorer_out = w.scope("explorer");
  auto learner_out = w.scope("learner");
  original.rig.explorer->save(explorer_out);
  original.rig.learner->save(learner_out);
  for (std::size_t i = 0; i < original.streams.size(); ++i) {
    auto stream_out = w.scope("stream" + std::to_string(i));
    original.streams[i]->save(stream_out);
  }
  const auto bytes = w.serialize();

  World restored(GetParam(), 5);  // another seed: the state must come from the archive
  const auto reader = ArchiveReader::parse(bytes);
  restored.rig.explorer->load(reader.scope("explorer"));
  restored.rig.learner->load(reader.scope("learner"));
  for (std::size_t i = 0; i < restored.streams.size(); ++i) restored.streams[i]->load(reader.scope("stream" + std::to_string(i)));
  restored.data = original.data;
  EXPECT_EQ(original.drive(GetParam().spec, 6), restored.drive(GetParam().spec, 6)) << "behaviour after load differs";
}

}  // namespace

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ExplorerConformance);
INSTANTIATE_TEST_SUITE_P(Explorer, ExplorerConformance, ::testing::ValuesIn(explorer_cases()), [](const auto& info) { return test_name(info.param.name, info.index); });

}  // namespace xplore::testing
