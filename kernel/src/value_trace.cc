// SPDX-License-Identifier: MIT
// Value estimates along played episodes, from a learner's public interface alone.
#include "value_trace.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "xplore/batch.h"

namespace xplore::kernel {

void PlayedSteps::add(int episode, std::span<const float> obs, std::span<const float> action, float reward) {
  if (obs.size() != obs_dim_ || action.size() != act_dim_)
    throw std::invalid_argument("PlayedSteps::add: expected an observation of " + std::to_string(obs_dim_) +
                                " and an action of " + std::to_string(act_dim_) + " values");
  step_.push_back(!episode_.empty() && episode_.back() == episode ? step_.back() + 1 : 0);
  episode_.push_back(episode);
  obs_.insert(obs_.end(), obs.begin(), obs.end());
  action_.insert(action_.end(), action.begin(), action.end());
  reward_.push_back(reward);
}

std::vector<float> PlayedSteps::values(Learner& learner, const std::vector<float>& actions) const {
  const std::size_t n = size();
  std::vector<float> q(n);
  if (n == 0) return q;
  Batch batch(n, obs_dim_, act_dim_);
  std::copy(obs_.begin(), obs_.end(), batch.obs_data());
  std::copy(obs_.begin(), obs_.end(), batch.next_obs_data());  // never bootstrapped from
  std::copy(actions.begin(), actions.end(), batch.action_data());
  std::fill(batch.reward().begin(), batch.reward().end(), 0.0f);
  std::fill(batch.terminated().begin(), batch.terminated().end(), 1.0f);
  learner.td_error(batch, q);
  return q;
}

std::vector<float> PlayedSteps::values_of_actions(Learner& learner) const { return values(learner, action_); }

std::vector<float> PlayedSteps::values_of_greedy_actions(Learner& learner) const {
  std::vector<float> greedy(action_.size());
  for (std::size_t i = 0; i < size(); ++i)
    learner.act(std::span<const float>(obs_.data() + i * obs_dim_, obs_dim_), ActMode::greedy,
                std::span<float>(greedy.data() + i * act_dim_, act_dim_));
  return values(learner, greedy);
}

std::vector<double> PlayedSteps::returns_to_go(double gamma) const {
  std::vector<double> g(size());
  for (std::size_t i = size(); i-- > 0;) {
    const bool last = i + 1 == size() || episode_[i + 1] != episode_[i];
    g[i] = reward_[i] + (last ? 0.0 : gamma * g[i + 1]);
  }
  return g;
}

ValuesCsv::ValuesCsv(std::filesystem::path file) : file_(std::move(file)), partial_(file_.string() + ".partial") {
  std::error_code ec;
  if (file_.has_parent_path()) std::filesystem::create_directories(file_.parent_path(), ec);
  if (ec) throw std::runtime_error("--values: cannot write " + file_.string() + ": " + ec.message());
  out_ = std::fopen(partial_.c_str(), "w");
  if (!out_) throw std::runtime_error("--values: cannot write " + partial_.string() + ": " + std::strerror(errno));
}

ValuesCsv::~ValuesCsv() {
  if (!out_) return;
  std::fclose(out_);
  std::error_code ec;
  std::filesystem::remove(partial_, ec);
}

void ValuesCsv::write(const PlayedSteps& steps, std::span<const double> returns, std::span<const float> q_played,
                      std::span<const float> q_greedy) {
  const std::size_t n = steps.size();
  if (!out_) throw std::logic_error("ValuesCsv::write: already written");
  if (returns.size() != n || q_played.size() != n || q_greedy.size() != n)
    throw std::invalid_argument("ValuesCsv::write: one value per step expected in every column");
  std::fprintf(out_, "episode,step,reward,return_to_go,q_played,q_greedy\n");
  for (std::size_t i = 0; i < n; ++i)
    std::fprintf(out_, "%d,%d,%.9g,%.9g,%.9g,%.9g\n", steps.episode(i), steps.step(i), steps.reward(i), returns[i],
                 q_played[i], q_greedy[i]);
  const bool failed = std::ferror(out_) != 0;
  const bool closed = std::fclose(out_) == 0;
  out_ = nullptr;
  std::error_code ec;
  if (failed || !closed) {
    std::filesystem::remove(partial_, ec);
    throw std::runtime_error("--values: cannot write " + partial_.string() + " (disk full?)");
  }
  std::filesystem::rename(partial_, file_, ec);
  if (ec) throw std::runtime_error("--values: cannot rename " + partial_.string() + " to " + file_.string() + ": " + ec.message());
}

}  // namespace xplore::kernel
