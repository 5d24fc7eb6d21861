// SPDX-License-Identifier: MIT
// Rendering a run's policy: restore from a checkpoint, play evaluation episodes, draw
// every n-th step into a VideoWriter (those of them it wants: a strip wants few).
#include "render.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <stdexcept>

#include "trainer.h"
#include "value_trace.h"
#include "video_writer.h"
#include "xplore/archive.h"

namespace fs = std::filesystem;

namespace xplore::kernel {
namespace {

using Policy = std::function<void(std::span<const float>, std::span<float>)>;

Policy choose_policy(Experiment& x, const std::string& name, Rng& random) {
  if (name == "learner")
    return [&x](std::span<const float> obs, std::span<float> a) { x.learner->act(obs, ActMode::greedy, a); };
  if (name == "random")
    return [&x, &random](std::span<const float>, std::span<float> a) { x.spec.action.sample(random, a); };
  const auto names = x.explorer->eval_policies();
  std::string known = "learner, random";
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (names[k] == name)
      return [&x, k](std::span<const float> obs, std::span<float> a) { x.explorer->eval_act(static_cast<int>(k), obs, a); };
    known += ", " + names[k];
  }
  throw std::invalid_argument("unknown policy '" + name + "' (this run has: " + known + ")");
}

void restore(Experiment& x, const fs::path& checkpoint) {
  std::ifstream in(checkpoint, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read checkpoint " + checkpoint.string());
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    const auto archive = ArchiveReader::parse(bytes);
    x.learner->load(archive.scope("learner"));
    x.explorer->load(archive.scope("explorer"));
  } catch (const ArchiveError& e) {
    throw ArchiveError(checkpoint.string() + ": " + e.what());
  }
}

// The learner's values along the played steps, into `file` and one summary an episode
std::vector<EpisodeValues> trace_values(Experiment& x, const PlayedSteps& steps, bool greedy_is_played,
                                        ValuesCsv& file) {
  const double gamma = x.learner_params.get_real("gamma");
  const std::vector<double> returns = steps.returns_to_go(gamma);
  const std::vector<float> q = steps.values_of_actions(*x.learner);
  const std::vector<float> q_greedy = greedy_is_played ? q : steps.values_of_greedy_actions(*x.learner);
  file.write(steps, returns, q, q_greedy);
  std::vector<EpisodeValues> out;
  for (std::size_t i = 0, first = 0; i < steps.size(); ++i) {
    if (i == first) out.push_back({q[i], q_greedy[i], returns[i], 0, 0, 0});
    EpisodeValues& v = out.back();
    v.q_mean += q[i];
    v.q_greedy_mean += q_greedy[i];
    v.return_mean += returns[i];
    if (i + 1 == steps.size() || steps.episode(i + 1) != steps.episode(i)) {
      const double n = static_cast<double>(i + 1 - first);
      v.q_mean /= n;
      v.q_greedy_mean /= n;
      v.return_mean /= n;
      first = i + 1;
    }
  }
  return out;
}

}  // namespace

RenderSummary render_episodes(Experiment& x, const std::optional<fs::path>& checkpoint, const RenderOptions& o) {
  if (o.episodes < 1 || o.every < 1 || o.max_steps < 0)
    throw std::invalid_argument("--episodes and --every must be at least 1, --steps at least 0");
  if (o.output.empty() && o.values.empty()) throw std::invalid_argument("nothing to write: give -o, --values or both");
  std::optional<VideoWriter> video;
  if (!o.output.empty()) video.emplace(o.output, o.fps, o.strip_frames);
  std::optional<ValuesCsv> values_csv;
  if (!o.values.empty()) {
    if (!x.learner_params.has("gamma"))
      throw std::invalid_argument("--values: learner " + x.manifest.learner.id +
                                  " has no 'gamma' parameter, and the discounted return needs one");
    values_csv.emplace(o.values);
  }
  if (checkpoint) restore(x, *checkpoint);
  Rng random = x.root.derive("render");
  const Policy policy = choose_policy(x, o.policy, random);
  Env& env = *x.eval_env;
  const auto& spec = x.spec;
  std::vector<float> obs(spec.observation.dim()), next(spec.observation.dim()), action(spec.action.dim());
  const int limit = o.max_steps > 0 ? std::min(o.max_steps, spec.max_episode_steps) : spec.max_episode_steps;
  RenderSummary s;
  PlayedSteps played(spec.observation.dim(), spec.action.dim());
  Frame frame;
  long position = 0, drawn = -1;  // frames the episodes offer so far, and the last one drawn
  auto draw_at = [&](long at) {
    if (!env.render(o.width, o.height, frame))
      throw std::runtime_error("env " + x.manifest.env.id + " does not render");
    video->add(frame, at);
    drawn = at;
  };
  auto draw = [&] {
    if (video && video->wants(position)) draw_at(position);
    ++position;
  };
  for (int e = 0; e < o.episodes; ++e) {
    env.reset(evaluation_seed(x.root, e), obs);
    draw();
    double ret = 0;
    float success = std::nanf("");
    for (int t = 0; t < limit; ++t) {
      policy(obs, action);
      const StepResult r = env.step(action, next);
      if (values_csv) played.add(e, obs, action, r.reward);
      obs.swap(next);
      ret += r.reward;
      if (!std::isnan(r.is_success)) success = r.is_success;
      if ((t + 1) % o.every == 0) draw();
      if (r.terminated || r.truncated) break;
    }
    s.returns.push_back(ret);
    s.success.push_back(success);
    s.measures.emplace_back(spec.episode_measures.size(), std::nan(""));
    env.measure_episode(s.measures.back());
  }
  if (video) {
    // a strip ends on the last state, whichever frames it wanted on the way
    if (drawn != position - 1) draw_at(position - 1);
    s.frames = video->frames();
    s.width = frame.width;
    s.height = frame.height;
    s.bytes = video->finish();
  }
  if (values_csv) s.values = trace_values(x, played, o.policy == "learner", *values_csv);
  return s;
}

}  // namespace xplore::kernel
