// SPDX-License-Identifier: MIT
// The trainer loop as DESIGN.md draws it, with exact checkpoints.
#include "trainer.h"

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>

namespace fs = std::filesystem;

namespace xplore::kernel {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kCheckpointsKept = 2;

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

fs::path checkpoint_dir(const fs::path& run_dir) { return run_dir / "checkpoints"; }

std::vector<fs::path> checkpoints_newest_first(const fs::path& run_dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(checkpoint_dir(run_dir), ec))
    if (e.path().extension() == ".ckpt") files.push_back(e.path());
  std::sort(files.rbegin(), files.rend());  // names hold zero-padded steps
  return files;
}

// This process's resident memory in MiB (from /proc/self/statm), NaN where unknown.
double resident_mib() {
  std::ifstream statm("/proc/self/statm");
  long total = 0, resident = 0;
  if (!(statm >> total >> resident)) return std::nan("");
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1 << 20);
}

std::vector<std::uint8_t> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

Trainer::Trainer(Experiment& x, RunStore& store) : x_(x), store_(store) {
  const auto& spec = x_.spec;
  const std::size_t obs_dim = spec.observation.dim(), act_dim = spec.action.dim();
  tty_ = ::isatty(STDOUT_FILENO);
  recent_returns_.reserve(kRecentReturns);
  actors_.resize(x_.actor_envs.size());
  for (std::size_t i = 0; i < actors_.size(); ++i) {
    auto& a = actors_[i];
    a.env = x_.actor_envs[i].get();
    a.stream = x_.streams[i].get();
    a.obs.resize(obs_dim);
    a.next_obs.resize(obs_dim);
    a.action.resize(act_dim);
    a.measures.resize(spec.episode_measures.size());
    streams_.push_back(a.stream);
    reset_actor(i);
  }
  measure_values_.resize(spec.episode_measures.size());
  warmup_rng_ = x_.root.derive("warmup");
  batch_.resize(static_cast<std::size_t>(x_.trainer.batch_size), obs_dim, act_dim);
  next_checkpoint_ = x_.trainer.checkpoint_every;
}

// What is not finite in a step's result ("reward inf", "observation[3] nan"), or "".
static std::string non_finite(float reward, std::span<const float> obs) {
  char text[64];
  if (!std::isfinite(reward)) {
    std::snprintf(text, sizeof text, "reward %g", static_cast<double>(reward));
    return text;
  }
  for (std::size_t k = 0; k < obs.size(); ++k)
    if (!std::isfinite(obs[k])) {
      std::snprintf(text, sizeof text, "observation[%zu] %g", k, static_cast<double>(obs[k]));
      return text;
    }
  return "";
}

// Every training episode gets its own seed from (actor, episode number), so an episode
// is the same whether or not the run was interrupted before it.
void Trainer::reset_actor(std::size_t i) {
  auto& a = actors_[i];
  Rng seed = x_.root.derive("env").derive(static_cast<std::uint64_t>(i)).derive(a.episode_index);
  try {
    a.env->reset(seed.next_u64(), a.obs);
  } catch (const std::exception& e) {
    throw ComponentError(describe(x_.env_ref) + ": reset failed at step " + std::to_string(step_) + ": " + e.what());
  }
  if (const std::string bad = non_finite(0.0f, a.obs); !bad.empty())
    throw ComponentError(describe(x_.env_ref) + " (actor " + std::to_string(i) + "): reset gave a non-finite " + bad +
                         " at step " + std::to_string(step_));
  ++a.episode_index;
  a.episode_return = 0;
  a.episode_steps = 0;
}

void Trainer::act_and_store(std::size_t i) {
  auto& a = actors_[i];
  const auto& spec = x_.spec;
  if (step_ <= x_.trainer.warmup_steps) spec.action.sample(warmup_rng_, a.action);
  else x_.explorer->act(static_cast<int>(i), a.obs, a.action);
  StepResult r;
  try {
    r = a.env->step(a.action, a.next_obs);
  } catch (const std::exception& e) {
    throw ComponentError(describe(x_.env_ref) + ": step failed at step " + std::to_string(step_) + ": " + e.what());
  }
  if (a.env->spec().observation.dim() != spec.observation.dim())
    throw ComponentError(describe(x_.env_ref) + ": the observation size changed from " +
                         std::to_string(spec.observation.dim()) + " to " +
                         std::to_string(a.env->spec().observation.dim()) + " at step " + std::to_string(step_));
  if (const std::string bad = non_finite(r.reward, a.next_obs); !bad.empty()) {
    const std::string what = describe(x_.env_ref) + " (actor " + std::to_string(i) + "): non-finite " + bad +
                             " at step " + std::to_string(step_);
    if (!x_.trainer.skip_nan_episodes)
      throw ComponentError(what + " (trainer.on_nan = \"stop\"; \"skip-episode\" drops such episodes and goes on)");
    ++skipped_episodes_;
    store_.log("skipped an episode: " + what);
    std::fprintf(stderr, "warning: skipped an episode: %s\n", what.c_str());
    reset_actor(i);  // the transition is not stored; the next episode has its own seed
    return;
  }
  ++a.episode_steps;
  if (a.episode_steps >= spec.max_episode_steps) r.truncated = true;  // the kernel's time limit
  a.stream->add(a.obs, a.action, r.reward, a.next_obs, r.terminated);
  x_.explorer->observe(static_cast<int>(i), TransitionView{a.obs, a.action, r.reward, a.next_obs, r.terminated, r.truncated});
  a.episode_return += r.reward;
  if (r.terminated || r.truncated) {
    ++env_episodes_;
    if (i == 0) {
      ++episodes_;
      // the last kRecentReturns, in a vector reserved for them: a deque allocated a
      // block every 64 episodes (found by training_loop_test once it drove this loop)
      if (recent_returns_.size() == kRecentReturns) recent_returns_.erase(recent_returns_.begin());
      recent_returns_.push_back(a.episode_return);
    }
    record_measures(i);
    reset_actor(i);
  } else {
    std::swap(a.obs, a.next_obs);
  }
}

std::string Trainer::read_measures(Env& env, const std::string& who, std::vector<double>& out) {
  if (out.empty()) return "";
  std::fill(out.begin(), out.end(), std::nan(""));
  try {
    env.measure_episode(out);
  } catch (const std::exception& e) {
    throw ComponentError(describe(x_.env_ref) + " (" + who + "): measure_episode failed at step " +
                         std::to_string(step_) + ": " + e.what());
  }
  const auto& names = x_.spec.episode_measures;
  for (std::size_t k = 0; k < out.size(); ++k)
    if (!std::isfinite(out[k])) {
      char value[32];
      std::snprintf(value, sizeof value, "%g", out[k]);
      return "episode measure " + names[k] + " " + value;
    }
  return "";
}

void Trainer::record_measures(std::size_t i) {
  if (measure_values_.empty()) return;  // the env measures nothing: nothing to do at each episode's end
  auto& a = actors_[i];
  const std::string who = "actor " + std::to_string(i);
  if (const std::string bad = read_measures(*a.env, who, measure_values_); !bad.empty()) {
    const std::string what = describe(x_.env_ref) + " (" + who + "): non-finite " + bad + " at step " + std::to_string(step_);
    if (!x_.trainer.skip_nan_episodes)
      throw ComponentError(what + " (trainer.on_nan = \"stop\"; \"skip-episode\" leaves such episodes out of the measures)");
    store_.log("left an episode out of the measures: " + what);
    return;
  }
  for (std::size_t k = 0; k < measure_values_.size(); ++k) a.measures[k].add(measure_values_[k]);
}

// Greedy episodes on the eval env with fixed seeds (the same at every evaluation, so
// curves compare like with like). Never touches training statistics.
EvalResult Trainer::evaluate(const std::function<void(std::span<const float>, std::span<float>)>& policy) {
  Env& env = *x_.eval_env;
  const auto& spec = x_.spec;
  std::vector<float> obs(spec.observation.dim()), action(spec.action.dim());
  double sum = 0, sum_sq = 0, successes = 0, success_known = 0;
  std::vector<double> measures(spec.episode_measures.size()), measure_sums(measures.size(), 0.0);
  std::int64_t skipped = 0;
  const auto n = x_.trainer.eval_episodes;
  for (std::int64_t k = 0; k < n; ++k) {
    double ret = 0;
    float success = std::nanf("");
    std::string bad;
    try {
      env.reset(evaluation_seed(x_.root, k), obs);
      bad = non_finite(0.0f, obs);
      for (int t = 0; t < spec.max_episode_steps && bad.empty(); ++t) {
        policy(obs, action);
        const StepResult r = env.step(action, obs);
        bad = non_finite(r.reward, obs);
        ret += r.reward;
        if (!std::isnan(r.is_success)) success = r.is_success;
        if (r.terminated || r.truncated) break;
      }
      if (bad.empty()) bad = read_measures(env, "evaluation", measures);
    } catch (const ComponentError&) {
      throw;
    } catch (const std::exception& e) {
      throw ComponentError(describe(x_.env_ref) + " (evaluation): failed at step " + std::to_string(step_) + ": " + e.what());
    }
    if (!bad.empty()) {
      const std::string what = describe(x_.env_ref) + " (evaluation episode " + std::to_string(k) + "): non-finite " +
                               bad + " at step " + std::to_string(step_);
      if (!x_.trainer.skip_nan_episodes) throw ComponentError(what + " (trainer.on_nan = \"stop\")");
      store_.log("skipped an evaluation episode: " + what);
      ++skipped;
      continue;  // not counted
    }
    sum += ret;
    sum_sq += ret * ret;
    for (std::size_t m = 0; m < measures.size(); ++m) measure_sums[m] += measures[m];
    if (!std::isnan(success)) {
      successes += success;
      success_known += 1;
    }
  }
  EvalResult e;
  const double counted = static_cast<double>(n) - static_cast<double>(skipped);
  e.mean_return = counted > 0 ? sum / counted : std::nan("");
  e.std_return = counted > 0 ? std::sqrt(std::max(0.0, sum_sq / counted - e.mean_return * e.mean_return)) : std::nan("");
  e.success_rate = success_known > 0 ? successes / success_known : std::nan("");
  for (double m : measure_sums) e.measures.push_back(counted > 0 ? m / counted : std::nan(""));
  return e;
}

void Trainer::evaluate_and_record(bool with_eval) {
  const auto policies = x_.explorer->eval_policies();
  std::vector<std::pair<std::string, double>> row;
  const double wall = wall_before_ + std::chrono::duration<double>(Clock::now() - start_).count();
  row.emplace_back("step", static_cast<double>(step_));
  row.emplace_back("env_steps", static_cast<double>(step_ * static_cast<std::int64_t>(actors_.size())));
  row.emplace_back("episodes", static_cast<double>(episodes_));
  row.emplace_back("env_episodes", static_cast<double>(env_episodes_));
  row.emplace_back("wall_time_s", wall);
  row.emplace_back("steps_per_s", wall > 0 ? static_cast<double>(step_) / wall : 0.0);
  double train_return = std::nan("");
  if (!recent_returns_.empty()) {
    train_return = 0;
    for (double r : recent_returns_) train_return += r;
    train_return /= static_cast<double>(recent_returns_.size());
  }
  row.emplace_back("train_return", train_return);
  // the env's episode measures of each actor's training episodes since the last row:
  // env/x_max with one actor, env/q_actor/x_max, env/qx_actor/x_max with several
  const auto& measure_names = x_.spec.episode_measures;
  for (std::size_t i = 0; i < actors_.size(); ++i) {
    const std::string prefix =
        actors_.size() == 1 ? "env/" : "env/" + x_.explorer->actor_name(static_cast<int>(i)) + "/";
    for (std::size_t k = 0; k < measure_names.size(); ++k) {
      row.emplace_back(prefix + measure_names[k], actors_[i].measures[k].mean_or_nan());
      actors_[i].measures[k].reset();
    }
  }
  summary_.final_eval.clear();
  // without evaluation the row keeps the same columns, empty (NaN) where they would be
  const EvalResult none{std::nan(""), std::nan(""), std::nan(""), std::vector<double>(measure_names.size(), std::nan(""))};
  const EvalResult main =
      with_eval ? evaluate([&](auto obs, auto act) { x_.learner->act(obs, ActMode::greedy, act); }) : none;
  if (with_eval) summary_.final_eval.emplace_back("learner", main);
  row.emplace_back("eval_return", main.mean_return);
  row.emplace_back("eval_return_std", main.std_return);
  row.emplace_back("eval_success", main.success_rate);
  for (std::size_t k = 0; k < measure_names.size(); ++k) row.emplace_back("eval_" + measure_names[k], main.measures[k]);
  for (int p = 0; p < static_cast<int>(policies.size()); ++p) {
    const EvalResult e =
        with_eval ? evaluate([&](auto obs, auto act) { x_.explorer->eval_act(p, obs, act); }) : none;
    if (with_eval) summary_.final_eval.emplace_back(policies[p], e);
    row.emplace_back(policies[p] + "/eval_return", e.mean_return);
    row.emplace_back(policies[p] + "/eval_success", e.success_rate);
    for (std::size_t k = 0; k < measure_names.size(); ++k)
      row.emplace_back(policies[p] + "/eval_" + measure_names[k], e.measures[k]);
  }
  Metrics m;
  x_.learner->report(m);
  for (const auto& [k, v] : m.values()) row.emplace_back("learner/" + k, v);
  m.clear();
  x_.explorer->report(m);
  for (const auto& [k, v] : m.values()) row.emplace_back("explorer/" + k, v);
  store_.append_metrics(row);

  char line[256];
  if (!with_eval) {
    std::snprintf(line, sizeof line, "end  step %lld  train return %.1f  (no evaluation: trainer.eval_every = 0)",
                  static_cast<long long>(step_), train_return);
    store_.log(line);
    if (tty_) std::printf("\r\033[K");
    std::printf("%s\n", line);
    std::fflush(stdout);
    return;
  }
  std::snprintf(line, sizeof line, "eval  step %lld  return %.1f +/- %.1f", static_cast<long long>(step_),
                main.mean_return, main.std_return);
  std::string text = line;
  if (!std::isnan(main.success_rate))
    text += "  success " + std::to_string(static_cast<int>(main.success_rate * 100 + 0.5)) + "%";
  for (std::size_t p = 0; p < policies.size(); ++p) {
    std::snprintf(line, sizeof line, "  %s %.1f", policies[p].c_str(), summary_.final_eval[p + 1].second.mean_return);
    text += line;
  }
  std::snprintf(line, sizeof line, "%.1f", main.mean_return);
  last_eval_ = line;
  store_.log(text);
  // resident memory at every evaluation: a long run's log shows whether it grows
  std::snprintf(line, sizeof line, "memory  step %lld  resident %.1f MiB", static_cast<long long>(step_), resident_mib());
  store_.log(line);
  if (tty_) std::printf("\r\033[K");
  std::printf("%s\n", text.c_str());
  std::fflush(stdout);
}

// A checkpoint is exact when every env can save its state, or when every actor has just
// started an episode (the next episodes' seeds follow from their numbers).
bool Trainer::can_checkpoint_now() const {
  for (const auto& a : actors_) {
    if (a.episode_steps == 0) continue;
    ArchiveWriter probe;
    if (!a.env->save_state(probe)) return false;
  }
  return true;
}

void Trainer::write_checkpoint() {
  ArchiveWriter w;
  auto k = w.scope("kernel");
  k.put_u64("step", static_cast<std::uint64_t>(step_));
  k.put_u64("episodes", static_cast<std::uint64_t>(episodes_));
  k.put_u64("env_episodes", static_cast<std::uint64_t>(env_episodes_));
  const std::vector<double> recent(recent_returns_.begin(), recent_returns_.end());
  k.put_doubles("recent_returns", recent);
  k.put_f64("wall_seconds", wall_before_ + std::chrono::duration<double>(Clock::now() - start_).count());
  k.put_rng("warmup_rng", warmup_rng_);
  for (std::size_t i = 0; i < actors_.size(); ++i) {
    const auto& a = actors_[i];
    auto s = w.scope("actor" + std::to_string(i));
    s.put_floats("obs", a.obs);
    s.put_f64("episode_return", a.episode_return);
    s.put_u64("episode_steps", static_cast<std::uint64_t>(a.episode_steps));
    s.put_u64("episode_index", a.episode_index);
    for (std::size_t m = 0; m < a.measures.size(); ++m) a.measures[m].save(s, "measure/" + x_.spec.episode_measures[m]);
    if (a.episode_steps > 0) {
      auto e = s.scope("env");
      a.env->save_state(e);
    }
    auto r = w.scope("stream" + std::to_string(i));
    a.stream->save(r);
  }
  auto l = w.scope("learner");
  x_.learner->save(l);
  auto e = w.scope("explorer");
  x_.explorer->save(e);

  char name[64];
  std::snprintf(name, sizeof name, "step-%012lld.ckpt", static_cast<long long>(step_));
  const auto t0 = Clock::now();
  const auto bytes = w.serialize();
  store_.write_file(std::string("checkpoints/") + name, std::string(bytes.begin(), bytes.end()));
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  // keep the newest few: an older one is the fallback when the newest is damaged
  const auto all = checkpoints_newest_first(store_.dir());
  for (std::size_t i = kCheckpointsKept; i < all.size(); ++i) fs::remove(all[i]);
  char line[160];
  std::snprintf(line, sizeof line, "checkpoint  step %lld  %.1f MiB in %.2f s", static_cast<long long>(step_),
                static_cast<double>(bytes.size()) / (1 << 20), seconds);
  store_.log(line);
}

void Trainer::restore(const fs::path& checkpoint) {
  const auto bytes = read_bytes(checkpoint);
  ArchiveReader in;
  try {
    in = ArchiveReader::parse(bytes);
  } catch (const ArchiveError& e) {
    throw ArchiveError(checkpoint.string() + ": " + e.what());
  }
  const auto k = in.scope("kernel");
  step_ = static_cast<std::int64_t>(k.get_u64("step"));
  episodes_ = static_cast<std::int64_t>(k.get_u64("episodes"));
  // checkpoints written before the column existed: one actor's count stands for all
  env_episodes_ = k.has("env_episodes") ? static_cast<std::int64_t>(k.get_u64("env_episodes")) : episodes_;
  const auto recent = k.get_double_vector("recent_returns");
  recent_returns_.assign(recent.begin(), recent.end());
  wall_before_ = k.get_f64("wall_seconds");
  k.get_rng("warmup_rng", warmup_rng_);
  for (std::size_t i = 0; i < actors_.size(); ++i) {
    auto& a = actors_[i];
    const auto s = in.scope("actor" + std::to_string(i));
    s.get_floats("obs", a.obs);
    a.episode_return = s.get_f64("episode_return");
    a.episode_steps = static_cast<std::int64_t>(s.get_u64("episode_steps"));
    a.episode_index = s.get_u64("episode_index");
    // a checkpoint of a build before the env measured anything: the averages start afresh
    for (std::size_t m = 0; m < a.measures.size(); ++m) {
      const std::string key = "measure/" + x_.spec.episode_measures[m];
      if (s.has(key + "/count")) a.measures[m].load(s, key);
      else a.measures[m].reset();
    }
    if (a.episode_steps > 0) {
      a.env->load_state(s.scope("env"));
    } else {
      // the episode had just begun: begin it again with its own seed
      --a.episode_index;
      reset_actor(i);
    }
    a.stream->load(in.scope("stream" + std::to_string(i)));
  }
  x_.learner->load(in.scope("learner"));
  x_.explorer->load(in.scope("explorer"));
  next_checkpoint_ = step_ + x_.trainer.checkpoint_every;
}

void Trainer::print_progress() {
  const auto now = Clock::now();
  const double since = std::chrono::duration<double>(now - last_progress_).count();
  if (since < (tty_ ? 0.5 : 10.0)) return;
  const double rate = static_cast<double>(step_ - last_progress_step_) / since;
  last_progress_ = now;
  last_progress_step_ = step_;
  const double eta = rate > 0 ? static_cast<double>(x_.trainer.total_steps - step_) / rate : NAN;
  const auto total = static_cast<long long>(x_.trainer.total_steps);
  if (tty_)
    std::printf("\r\033[K[%lld/%lld] %.0f steps/s  ETA %s  last eval %s", static_cast<long long>(step_), total, rate,
                format_duration(eta).c_str(), last_eval_.c_str());
  else
    std::printf("progress  step %lld/%lld  %.0f steps/s  ETA %s  last eval %s\n", static_cast<long long>(step_), total,
                rate, format_duration(eta).c_str(), last_eval_.c_str());
  std::fflush(stdout);
}

TrainSummary Trainer::run() {
  try {
    return run_loop();
  } catch (const std::exception& e) {
    // the run's own log keeps the reason; checkpoints already written stay as they were
    store_.log(std::string("error: ") + e.what());
    throw;
  }
}

TrainSummary Trainer::run_loop() {
  const auto& tr = x_.trainer;
  start_ = last_progress_ = Clock::now();
  last_progress_step_ = step_;
  while (step_ < tr.total_steps) {
    ++step_;
    x_.clock->step = step_;
    // each actor acts once; its transition goes to its own stream
    for (std::size_t i = 0; i < actors_.size(); ++i) act_and_store(i);

    // after warm-up, every train_every iterations
    if (step_ > tr.warmup_steps && step_ % tr.train_every == 0) {
      for (std::int64_t u = 0; u < tr.updates_per_train; ++u) {
        x_.explorer->make_batch(streams_, batch_);
        x_.learner->update(batch_);
        x_.explorer->update(streams_);
      }
    }
    if (on_iteration_) on_iteration_(step_);

    if (tr.eval_every > 0 && (step_ % tr.eval_every == 0 || step_ == tr.total_steps)) evaluate_and_record();
    else if (tr.eval_every == 0 && step_ == tr.total_steps) evaluate_and_record(/*with_eval=*/false);
    // the last step is always checkpointed, so the final policy can be rendered or reloaded
    const bool due = step_ >= next_checkpoint_ || step_ == tr.total_steps;
    if (tr.checkpoint_every > 0 && due && can_checkpoint_now()) {
      write_checkpoint();
      // the checkpoint's buffers (a copy of every replay stream, twice) are free again:
      // hand their pages back, or glibc keeps the largest in the heap and a run's
      // resident memory grows with its replay at every checkpoint
      ::malloc_trim(0);
      next_checkpoint_ = step_ + tr.checkpoint_every;
    }
    if (tr.progress) print_progress();
  }
  if (skipped_episodes_ > 0)
    std::printf("skipped %lld episodes with non-finite observations or rewards (trainer.on_nan); see log.txt\n",
                static_cast<long long>(skipped_episodes_));
  summary_.steps = step_;
  summary_.wall_seconds = wall_before_ + std::chrono::duration<double>(Clock::now() - start_).count();
  return summary_;
}

std::optional<fs::path> latest_checkpoint(const fs::path& run_dir) {
  const auto all = checkpoints_newest_first(run_dir);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const auto& p = all[i];
    try {
      ArchiveReader::parse(read_bytes(p));
      return p;
    } catch (const ArchiveError& e) {
      std::fprintf(stderr, "warning: checkpoint %s is unreadable (%s); %s\n", p.c_str(), e.what(),
                   i + 1 < all.size() ? "trying the previous one" : "no older checkpoint is left");
    }
  }
  return std::nullopt;
}

std::uint64_t evaluation_seed(const Rng& root, std::int64_t k) {
  return root.derive("eval").derive(static_cast<std::uint64_t>(k)).next_u64();
}

std::int64_t checkpoint_step(const fs::path& checkpoint) {
  return static_cast<std::int64_t>(ArchiveReader::parse(read_bytes(checkpoint)).scope("kernel").get_u64("step"));
}

}  // namespace xplore::kernel
