// The trainer loop as DESIGN.md draws it.
#include "trainer.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>

namespace xplore::kernel {
namespace {

using Clock = std::chrono::steady_clock;

// One behaviour actor: its env, the observation it holds and its episode bookkeeping.
struct Actor {
  Env* env = nullptr;
  ReplayBuffer* stream = nullptr;
  std::vector<float> obs, next_obs, action;
  double episode_return = 0;
  int episode_steps = 0;
};

void random_action(const Space& s, Rng& rng, std::span<float> out) {
  if (s.is_discrete()) {
    out[0] = static_cast<float>(rng.integer(s.n()));
    return;
  }
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = rng.uniform(s.low()[i], s.high()[i]);
}

std::string env_failure(const Experiment& x, const char* what, std::int64_t step, const std::exception& e) {
  return describe(x.env_ref) + ": " + what + " failed at step " + std::to_string(step) + ": " + e.what();
}

// Greedy episodes on the eval env with fixed seeds (the same at every evaluation, so
// curves compare like with like). Never touches training statistics.
EvalResult evaluate(Experiment& x, const std::function<void(std::span<const float>, std::span<float>)>& policy) {
  Env& env = *x.eval_env;
  const auto& spec = x.spec;
  std::vector<float> obs(spec.observation.dim()), action(spec.action.dim());
  const Rng seeds = x.root.derive("eval");
  double sum = 0, sum_sq = 0, successes = 0, success_known = 0;
  const auto n = x.trainer.eval_episodes;
  for (std::int64_t k = 0; k < n; ++k) {
    Rng episode_seed = seeds.derive(static_cast<std::uint64_t>(k));
    env.reset(episode_seed.next_u64(), obs);
    double ret = 0;
    float success = std::nanf("");
    for (int t = 0; t < spec.max_episode_steps; ++t) {
      policy(obs, action);
      const StepResult r = env.step(action, obs);
      ret += r.reward;
      if (!std::isnan(r.is_success)) success = r.is_success;
      if (r.terminated || r.truncated) break;
    }
    sum += ret;
    sum_sq += ret * ret;
    if (!std::isnan(success)) {
      successes += success;
      success_known += 1;
    }
  }
  EvalResult e;
  e.mean_return = sum / static_cast<double>(n);
  e.std_return = std::sqrt(std::max(0.0, sum_sq / static_cast<double>(n) - e.mean_return * e.mean_return));
  e.success_rate = success_known > 0 ? successes / success_known : std::nan("");
  return e;
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

}  // namespace

TrainSummary train(Experiment& x, RunStore& store) {
  const auto& tr = x.trainer;
  const auto& spec = x.spec;
  const std::size_t obs_dim = spec.observation.dim(), act_dim = spec.action.dim();
  const bool tty = ::isatty(STDOUT_FILENO);

  std::vector<Actor> actors(x.actor_envs.size());
  std::vector<ReplayBuffer*> streams;
  for (std::size_t i = 0; i < actors.size(); ++i) {
    auto& a = actors[i];
    a.env = x.actor_envs[i].get();
    a.stream = x.streams[i].get();
    a.obs.resize(obs_dim);
    a.next_obs.resize(obs_dim);
    a.action.resize(act_dim);
    streams.push_back(a.stream);
    Rng env_seed = x.root.derive("env").derive(static_cast<std::uint64_t>(i));
    try {
      a.env->reset(env_seed.next_u64(), a.obs);
    } catch (const std::exception& e) {
      throw ComponentError(env_failure(x, "reset", 0, e));
    }
  }
  Rng warmup_rng = x.root.derive("warmup");
  Batch batch(static_cast<std::size_t>(tr.batch_size), obs_dim, act_dim);

  std::int64_t episodes = 0;
  std::deque<double> recent_returns;  // actor 0's last training episodes
  const auto start = Clock::now();
  auto last_progress = start;
  std::int64_t last_progress_step = 0;
  double rate = 0;
  std::string last_eval = "-";
  TrainSummary summary;

  const auto policies = x.explorer->eval_policies();
  auto run_evaluation = [&](std::int64_t step) {
    std::vector<std::pair<std::string, double>> row;
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    row.emplace_back("step", static_cast<double>(step));
    row.emplace_back("env_steps", static_cast<double>(step * static_cast<std::int64_t>(actors.size())));
    row.emplace_back("episodes", static_cast<double>(episodes));
    row.emplace_back("wall_time_s", wall);
    row.emplace_back("steps_per_s", wall > 0 ? static_cast<double>(step) / wall : 0.0);
    double train_return = std::nan("");
    if (!recent_returns.empty()) {
      train_return = 0;
      for (double r : recent_returns) train_return += r;
      train_return /= static_cast<double>(recent_returns.size());
    }
    row.emplace_back("train_return", train_return);
    summary.final_eval.clear();
    EvalResult main = evaluate(x, [&](auto obs, auto act) { x.learner->act(obs, ActMode::greedy, act); });
    summary.final_eval.emplace_back("learner", main);
    row.emplace_back("eval_return", main.mean_return);
    row.emplace_back("eval_return_std", main.std_return);
    row.emplace_back("eval_success", main.success_rate);
    for (int p = 0; p < static_cast<int>(policies.size()); ++p) {
      EvalResult e = evaluate(x, [&](auto obs, auto act) { x.explorer->eval_act(p, obs, act); });
      summary.final_eval.emplace_back(policies[p], e);
      row.emplace_back(policies[p] + "/eval_return", e.mean_return);
      row.emplace_back(policies[p] + "/eval_success", e.success_rate);
    }
    Metrics m;
    x.learner->report(m);
    for (const auto& [k, v] : m.values()) row.emplace_back("learner/" + k, v);
    m.clear();
    x.explorer->report(m);
    for (const auto& [k, v] : m.values()) row.emplace_back("explorer/" + k, v);
    store.append_metrics(row);

    char line[256];
    std::snprintf(line, sizeof line, "eval  step %lld  return %.1f +/- %.1f", static_cast<long long>(step),
                  main.mean_return, main.std_return);
    std::string text = line;
    if (!std::isnan(main.success_rate)) text += "  success " + std::to_string(static_cast<int>(main.success_rate * 100 + 0.5)) + "%";
    for (std::size_t p = 0; p < policies.size(); ++p) {
      std::snprintf(line, sizeof line, "  %s %.1f", policies[p].c_str(), summary.final_eval[p + 1].second.mean_return);
      text += line;
    }
    std::snprintf(line, sizeof line, "%.1f", main.mean_return);
    last_eval = line;
    store.log(text);
    if (tty) std::printf("\r\033[K");
    std::printf("%s\n", text.c_str());
    std::fflush(stdout);
  };

  for (std::int64_t step = 1; step <= tr.total_steps; ++step) {
    // each actor acts once; its transition goes to its own stream
    for (std::size_t i = 0; i < actors.size(); ++i) {
      auto& a = actors[i];
      if (step <= tr.warmup_steps) random_action(spec.action, warmup_rng, a.action);
      else x.explorer->act(static_cast<int>(i), a.obs, a.action);
      StepResult r;
      try {
        r = a.env->step(a.action, a.next_obs);
      } catch (const std::exception& e) {
        throw ComponentError(env_failure(x, "step", step, e));
      }
      ++a.episode_steps;
      if (a.episode_steps >= spec.max_episode_steps) r.truncated = true;  // the kernel's time limit
      a.stream->add(a.obs, a.action, r.reward, a.next_obs, r.terminated);
      x.explorer->observe(static_cast<int>(i), TransitionView{a.obs, a.action, r.reward, a.next_obs, r.terminated, r.truncated});
      a.episode_return += r.reward;
      if (r.terminated || r.truncated) {
        if (i == 0) {
          ++episodes;
          recent_returns.push_back(a.episode_return);
          if (recent_returns.size() > 10) recent_returns.pop_front();
        }
        a.episode_return = 0;
        a.episode_steps = 0;
        try {
          a.env->reset(std::nullopt, a.obs);
        } catch (const std::exception& e) {
          throw ComponentError(env_failure(x, "reset", step, e));
        }
      } else {
        std::swap(a.obs, a.next_obs);
      }
    }

    // after warm-up, every train_every iterations
    if (step > tr.warmup_steps && step % tr.train_every == 0) {
      for (std::int64_t u = 0; u < tr.updates_per_train; ++u) {
        x.explorer->make_batch(streams, batch);
        x.learner->update(batch);
        x.explorer->update(streams);
      }
    }

    if (step % tr.eval_every == 0 || step == tr.total_steps) run_evaluation(step);

    if (tr.progress) {
      const auto now = Clock::now();
      const double since = std::chrono::duration<double>(now - last_progress).count();
      if (since >= (tty ? 0.5 : 10.0)) {
        rate = static_cast<double>(step - last_progress_step) / since;
        last_progress = now;
        last_progress_step = step;
        const double eta = rate > 0 ? static_cast<double>(tr.total_steps - step) / rate : NAN;
        if (tty) {
          std::printf("\r\033[K[%lld/%lld] %.0f steps/s  ETA %s  last eval %s", static_cast<long long>(step),
                      static_cast<long long>(tr.total_steps), rate, format_duration(eta).c_str(), last_eval.c_str());
        } else {
          std::printf("progress  step %lld/%lld  %.0f steps/s  ETA %s  last eval %s\n", static_cast<long long>(step),
                      static_cast<long long>(tr.total_steps), rate, format_duration(eta).c_str(), last_eval.c_str());
        }
        std::fflush(stdout);
      }
    }
  }
  summary.steps = tr.total_steps;
  summary.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

}  // namespace xplore::kernel
