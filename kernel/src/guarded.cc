// SPDX-License-Identifier: MIT
// Guards around learners and explorers: exceptions named, outputs and batches checked.
// Nothing here allocates unless a fault is being reported.
#include "guarded.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <utility>

namespace xplore::kernel {
namespace {

// "at step N"
std::string at(const RunClock& clock) { return "at step " + std::to_string(clock.step); }

// Runs `call`; an exception from it becomes a ComponentError naming who made the call fail.
template <typename Call>
decltype(auto) guarded(const std::string& who, const char* what, const RunClock& clock, Call&& call) {
  try {
    return call();
  } catch (const ComponentError&) {
    throw;  // already named (a guarded learner inside a guarded explorer)
  } catch (const std::exception& e) {
    throw ComponentError(who + ": " + what + " failed " + at(clock) + ": " + e.what());
  } catch (...) {
    throw ComponentError(who + ": " + what + " failed " + at(clock) + " (an exception that is not a std::exception)");
  }
}

// Whether any value is NaN or infinite (its exponent bits all ones). No early exit, so the
// compiler vectorises it: the scalar loop that looked for the first one, with a branch per
// float, was 2.9% of a DeepSea DDQN run (perf record), scanning every batch.
static bool any_non_finite(std::span<const float> values) {
  std::uint32_t bad = 0;
  for (const float x : values) {
    std::uint32_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    bad |= static_cast<std::uint32_t>((bits & 0x7f800000u) == 0x7f800000u);
  }
  return bad != 0;
}

// The first non-finite value of `values`, as "NAME[i] VALUE"; empty when all are finite.
std::string first_non_finite(std::span<const float> values, const char* name) {
  if (!any_non_finite(values)) return {};
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i])) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s[%zu] %g", name, i, static_cast<double>(values[i]));
      return buf;
    }
  return {};
}

void check_finite(std::span<const float> values, const char* name, const std::string& who, const char* what,
                  const RunClock& clock) {
  if (const auto bad = first_non_finite(values, name); !bad.empty())
    throw ComponentError(who + ": " + what + " gave a non-finite " + bad + " " + at(clock));
}

// A reported metric that is infinite, or NaN after updates, means the learner computed it
// from (or trained into) a value that is not finite since the last report. NaN is the
// components' word for "no value" (a loss with no update since the last report, shown as
// an empty cell), so it is allowed after fewer than two updates: one update may leave a
// delayed loss (TD3's actor, every policy_delay updates) without a value.
void check_metrics(const Metrics& m, std::size_t from, std::int64_t updates, const std::string& who,
                   const RunClock& clock) {
  for (std::size_t i = from; i < m.values().size(); ++i) {
    const auto& [name, value] = m.values()[i];
    if (std::isinf(value) || (std::isnan(value) && updates >= 2)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%g", value);
      throw ComponentError(who + ": reported a non-finite " + name + " (" + buf + ") " + at(clock) + " after " +
                           std::to_string(updates) + " updates since the previous evaluation");
    }
  }
}

}  // namespace

std::string non_finite_in(const Batch& b) {
  const std::size_t n = b.size();
  std::string bad = first_non_finite({b.reward().data(), n}, "reward");
  if (bad.empty()) bad = first_non_finite({b.obs_data(), n * b.obs_dim()}, "obs");
  if (bad.empty()) bad = first_non_finite({b.action_data(), n * b.act_dim()}, "action");
  if (bad.empty()) bad = first_non_finite({b.next_obs_data(), n * b.obs_dim()}, "next_obs");
  if (bad.empty()) bad = first_non_finite({b.terminated().data(), n}, "terminated");
  return bad;
}

// ---- learner -----------------------------------------------------------------------

GuardedLearner::GuardedLearner(std::shared_ptr<Learner> inner, std::string who, const RunClock& clock)
    : inner_(std::move(inner)), who_(std::move(who)), batch_maker_("the explorer"), clock_(clock) {}

void GuardedLearner::act(std::span<const float> obs, ActMode mode, std::span<float> action) {
  guarded(who_, "act", clock_, [&] { inner_->act(obs, mode, action); });
  check_finite(action, "action", who_, "act", clock_);
}

void GuardedLearner::update(const Batch& batch) {
  if (const auto bad = non_finite_in(batch); !bad.empty())
    throw ComponentError(batch_maker_ + ": make_batch gave a batch with a non-finite " + bad + " " + at(clock_) +
                         "; it was stopped before " + who_ + " trained on it");
  guarded(who_, "update", clock_, [&] { inner_->update(batch); });
  ++updates_since_report_;
}

void GuardedLearner::td_error(const Batch& batch, std::span<float> out) {
  guarded(who_, "td_error", clock_, [&] { inner_->td_error(batch, out); });
  check_finite(out.first(std::min(out.size(), batch.size())), "td_error", who_, "td_error", clock_);
}

void GuardedLearner::report(Metrics& out) {
  const std::size_t from = out.values().size();
  guarded(who_, "report", clock_, [&] { inner_->report(out); });
  const std::int64_t updates = std::exchange(updates_since_report_, 0);
  check_metrics(out, from, updates, who_, clock_);
}

void GuardedLearner::save(ArchiveWriter& out) const { guarded(who_, "save", clock_, [&] { inner_->save(out); }); }

void GuardedLearner::load(const ArchiveReader& in) { guarded(who_, "load", clock_, [&] { inner_->load(in); }); }

// ---- explorer ----------------------------------------------------------------------

GuardedExplorer::GuardedExplorer(std::shared_ptr<Explorer> inner, std::string who, const RunClock& clock)
    : inner_(std::move(inner)), who_(std::move(who)), clock_(clock) {}

int GuardedExplorer::num_actors() const {
  return guarded(who_, "num_actors", clock_, [&] { return inner_->num_actors(); });
}

std::string GuardedExplorer::actor_name(int actor) const {
  return guarded(who_, "actor_name", clock_, [&] { return inner_->actor_name(actor); });
}

void GuardedExplorer::act(int actor, std::span<const float> obs, std::span<float> action) {
  guarded(who_, "act", clock_, [&] { inner_->act(actor, obs, action); });
  check_finite(action, "action", who_, "act", clock_);
}

void GuardedExplorer::observe(int actor, const TransitionView& t) {
  guarded(who_, "observe", clock_, [&] { inner_->observe(actor, t); });
}

void GuardedExplorer::make_batch(std::span<ReplayBuffer* const> streams, Batch& batch) {
  guarded(who_, "make_batch", clock_, [&] { inner_->make_batch(streams, batch); });
}

void GuardedExplorer::update(std::span<ReplayBuffer* const> streams) {
  guarded(who_, "update", clock_, [&] { inner_->update(streams); });
}

std::vector<std::string> GuardedExplorer::eval_policies() const {
  return guarded(who_, "eval_policies", clock_, [&] { return inner_->eval_policies(); });
}

void GuardedExplorer::eval_act(int policy, std::span<const float> obs, std::span<float> action) {
  guarded(who_, "eval_act", clock_, [&] { inner_->eval_act(policy, obs, action); });
  check_finite(action, "action", who_, "eval_act", clock_);
}

void GuardedExplorer::report(Metrics& out) { guarded(who_, "report", clock_, [&] { inner_->report(out); }); }

void GuardedExplorer::save(ArchiveWriter& out) const { guarded(who_, "save", clock_, [&] { inner_->save(out); }); }

void GuardedExplorer::load(const ArchiveReader& in) { guarded(who_, "load", clock_, [&] { inner_->load(in); }); }

}  // namespace xplore::kernel
