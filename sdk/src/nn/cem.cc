// SPDX-License-Identifier: MIT
// The cross-entropy method over tanh-squashed Gaussians, many problems per call.
#include "xplore/nn/cem.h"

#include "xplore/nn/mlp.h"
#include "xplore/nn/parallel.h"

#include "cem_blocks.h"
#include "elites.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace xplore::nn {
namespace {

template <typename T>
void grow(std::vector<T>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}

// the normals' blocks: kBlock draws, 2 kBlock normals (cem_blocks.h)
constexpr std::size_t kBlock = 64;

// groups per part of the work between scoring calls (1024 candidates of 64 samples)
constexpr std::size_t kGroupsPerPart = 16;

// Block `block` (kBlock pairs) of n standard normals from the ceil(n/2) draws of `rng`
// that start `skip` draws ahead, without drawing them (blocks are independent; the caller
// discards the draws after): the cosine normals to z[0, pairs), the sine ones to
// z[pairs, n)
void normals_block(const detail::CemBlocks& sampling, const Rng& rng, std::uint64_t skip, std::size_t n,
                   std::size_t block, float* z) {
  const std::size_t pairs = (n + 1) / 2;
  const std::size_t i = block * kBlock;
  const std::size_t len = std::min(kBlock, pairs - i);
  std::uint64_t bits[kBlock];
  for (std::size_t j = 0; j < len; ++j) bits[j] = rng.peek_u64(skip + i + j);
  const std::size_t sines = std::min(len, n - pairs - std::min(n - pairs, i));
  sampling.normals(bits, len, z + i, z + pairs + i, sines);
}

}  // namespace

struct Cem::Impl {
  int action_dim_ = 0;
  CemConfig config_;
  std::vector<float> mean_, std_, noise_, raw_, cand_, scores_, best_score_;
  std::vector<float> tiles_;  // per thread: sample_group's tile
  std::vector<std::vector<int>> orders_;  // per thread: the elites of a part's groups
  std::vector<int> part_orders_;          // maximize_critic: each part's own elites
  std::vector<std::size_t> part_heads_;   // merge_elites: the next of each part's elites
  int threads_ = 1;

  // with a score function, or (score null) over a critic's forward_grouped parts
  void maximize(int groups, Rng& rng, const CemScoreFn* score, Mlp* critic, const float* group_x, float* out);
  // rows [r0, r1) of this iteration's candidates sampled around their groups' Gaussians
  // and squashed, with `worker`'s tile
  void sample_rows(std::size_t r0, std::size_t r1, const float* noise, int worker);
  // a part's own elites, best first (indices in its group), its NaN scores made -inf
  void rank_part(std::size_t r0, std::size_t r1, int* order);
  // group g's elites from its parts' (p0 .. p1 - 1) own
  void merge_elites(std::size_t g, std::span<const int> starts, std::size_t p0, std::size_t p1, int* order);
  // group g after iteration `it`, its elites (indices, best first) known: the best so far
  // into out, and the Gaussian refitted to the elites unless it is the last iteration
  void update_group(std::size_t g, int it, bool last, const int* order, float* out);
};

Cem::Cem() = default;
XPLORE_PIMPL_MEMBERS_DEFAULT(Cem);

int Cem::action_dim() const { return impl_->action_dim_; }
const CemConfig& Cem::config() const { return impl_->config_; }

Cem::Cem(int action_dim, CemConfig config) {
  if (action_dim <= 0)
    throw std::invalid_argument("Cem: action_dim must be positive, got " +
                                std::to_string(action_dim));
  if (config.samples <= 0 || config.elites <= 0 || config.elites > config.samples)
    throw std::invalid_argument("Cem: expected 1 <= elites <= samples, got elites " +
                                std::to_string(config.elites) + " and samples " +
                                std::to_string(config.samples));
  if (config.iterations <= 0)
    throw std::invalid_argument("Cem: iterations must be positive, got " +
                                std::to_string(config.iterations));
  if (!(config.init_std > 0.0f) || !(config.min_std >= 0.0f))
    throw std::invalid_argument("Cem: init_std must be positive and min_std non-negative");
  impl_->action_dim_ = action_dim;
  impl_->config_ = config;
}

void Cem::set_threads(int threads) {
  if (threads < 1)
    throw std::invalid_argument("Cem::set_threads: expected at least 1 thread, got " + std::to_string(threads));
  impl_->threads_ = threads;
}

void Cem::maximize(int groups, Rng& rng, const CemScoreFn& score, float* out) {
  impl_->maximize(groups, rng, &score, nullptr, nullptr, out);
}

void Cem::maximize_critic(int groups, Rng& rng, Mlp& critic, const float* group_x, float* out) {
  if (critic.output_dim() != 1 || critic.input_dim() < impl_->action_dim_)
    throw std::invalid_argument("Cem::maximize_critic: expected a critic of (state + " +
                                std::to_string(impl_->action_dim_) + " action) inputs and 1 output, got " +
                                std::to_string(critic.input_dim()) + " inputs and " +
                                std::to_string(critic.output_dim()) + " outputs");
  impl_->maximize(groups, rng, nullptr, &critic, group_x, out);
}

void Cem::Impl::sample_rows(std::size_t r0, std::size_t r1, const float* noise, int worker) {
  const std::size_t dim = static_cast<std::size_t>(action_dim_);
  const std::size_t samples = static_cast<std::size_t>(config_.samples);
  float* tile = tiles_.data() + static_cast<std::size_t>(worker) * 2 * (kBlock + dim);
  const detail::CemBlocks& sampling = detail::active_cem_blocks();
  for (std::size_t r = r0; r < r1;) {
    const std::size_t g = r / samples, end = std::min(r1, (g + 1) * samples);
    const std::size_t v = r * dim;
    sampling.sample_group(mean_.data() + g * dim, std_.data() + g * dim, dim, noise + v, (end - r) * dim, tile,
                          raw_.data() + v, cand_.data() + v);
    r = end;
  }
}

void Cem::Impl::maximize(int groups, Rng& rng, const CemScoreFn* score, Mlp* critic, const float* group_x,
                         float* out) {
  if (groups < 0) throw std::invalid_argument("Cem::maximize: negative group count");
  if (groups == 0) return;
  const std::size_t dim = static_cast<std::size_t>(action_dim_);
  const std::size_t samples = static_cast<std::size_t>(config_.samples);
  const std::size_t rows = static_cast<std::size_t>(groups) * samples;
  const std::size_t values = rows * dim;
  const std::size_t pairs = (values + 1) / 2;

  grow(mean_, groups * dim);
  grow(std_, groups * dim);
  const std::size_t iterations = static_cast<std::size_t>(config_.iterations);
  grow(noise_, iterations * values);
  grow(raw_, values);
  grow(tiles_, static_cast<std::size_t>(threads_) * 2 * (kBlock + dim));
  grow(cand_, values);
  grow(scores_, rows);
  grow(best_score_, static_cast<std::size_t>(groups));
  if (orders_.size() < static_cast<std::size_t>(threads_)) orders_.resize(static_cast<std::size_t>(threads_));
  for (auto& order : orders_) grow(order, kGroupsPerPart * static_cast<std::size_t>(config_.elites));
  std::fill_n(mean_.begin(), groups * dim, 0.0f);
  std::fill_n(std_.begin(), groups * dim, config_.init_std);

  // The work between the scoring calls is shared among the threads, groups (and noise
  // blocks) apart: every value is a function of its own inputs (the noise of the stream's
  // draws by their place in it), so results never depend on the thread count.
  const int group_parts = static_cast<int>((static_cast<std::size_t>(groups) + kGroupsPerPart - 1) / kGroupsPerPart);
  const int threads = group_parts > 1 ? threads_ : 1;
  auto groups_of = [&](int part) {
    const std::size_t g0 = static_cast<std::size_t>(part) * kGroupsPerPart;
    return std::pair{g0, std::min<std::size_t>(static_cast<std::size_t>(groups), g0 + kGroupsPerPart)};
  };
  // Every iteration's noise at once, shared among all the threads even for one group (the
  // noise is the largest part of a small problem's work between its scoring calls):
  // iteration `it` takes the `pairs` draws after the earlier iterations' ones, as if they
  // were drawn iteration by iteration.
  const detail::CemBlocks& sampling = detail::active_cem_blocks();
  const std::size_t blocks = (pairs + kBlock - 1) / kBlock;
  auto normals = [&](int part, int) {
    const std::size_t it = static_cast<std::size_t>(part) / blocks, block = static_cast<std::size_t>(part) % blocks;
    normals_block(sampling, rng, it * pairs, values, block, noise_.data() + it * values);
  };
  parallel_for(threads_, static_cast<int>(iterations * blocks), normals);
  rng.discard(iterations * pairs);

  // Over a critic the rows go a part at a time, each sampled and scored by one thread (the
  // critic's weights made ready once per call). Where every part lies within one group
  // and a group spans several (one chunk's slices: acting on one state), each part also
  // ranks its own candidates, so that only merging its elites with the others' is left.
  const int group_dim = critic ? critic->input_dim() - action_dim_ : 0;
  const std::span<const int> starts =
      critic ? critic->begin_grouped_parts(threads_, groups, group_dim, config_.samples) : std::span<const int>();
  const std::size_t parts = critic ? starts.size() - 1 : 0;
  bool ranked_in_parts = critic && parts > static_cast<std::size_t>(groups);
  for (std::size_t p = 0; p < parts && ranked_in_parts; ++p)
    ranked_in_parts = static_cast<std::size_t>(starts[p]) / samples == static_cast<std::size_t>(starts[p + 1] - 1) / samples;
  const std::size_t elites = static_cast<std::size_t>(config_.elites);
  if (ranked_in_parts) {
    grow(part_orders_, parts * elites);
    grow(part_heads_, parts);
  }

  for (int it = 0; it < config_.iterations; ++it) {
    const bool last = it + 1 == config_.iterations;

    // sample pre-squash values around each group's Gaussian, squash into [-1, 1], and score
    const float* noise = noise_.data() + static_cast<std::size_t>(it) * values;
    if (critic) {
      auto sample_and_score = [&](int part, int worker) {
        const std::size_t p = static_cast<std::size_t>(part), r0 = static_cast<std::size_t>(starts[p]),
                          r1 = static_cast<std::size_t>(starts[p + 1]);
        sample_rows(r0, r1, noise, worker);
        float* s = scores_.data() + r0;
        critic->forward_grouped_part(worker, group_x, group_dim, cand_.data(), config_.samples, starts[p],
                                     starts[p + 1] - starts[p], s);
        if (ranked_in_parts) rank_part(r0, r1, part_orders_.data() + p * elites);
      };
      parallel_for(threads_, static_cast<int>(parts), sample_and_score);
    } else {
      auto sample = [&](int part, int worker) {
        const auto [g0, g1] = groups_of(part);
        sample_rows(g0 * samples, g1 * samples, noise, worker);
      };
      parallel_for(threads, group_parts, sample);
      // one scoring call for every group's candidates
      (*score)(cand_.data(), static_cast<int>(rows), scores_.data());
    }

    if (ranked_in_parts) {
      // each group's elites from its parts' own, then its best and its Gaussian
      int* order = orders_[0].data();
      for (std::size_t p0 = 0, g = 0; p0 < parts; ++g) {
        std::size_t p1 = p0;
        while (p1 < parts && static_cast<std::size_t>(starts[p1]) < (g + 1) * samples) ++p1;
        merge_elites(g, starts, p0, p1, order);
        update_group(g, it, last, order, out);
        p0 = p1;
      }
      continue;
    }
    // each group's elites (a NaN score counts as -inf), then its best and its Gaussian
    auto select = [&](int part, int worker) {
      const auto [g0, g1] = groups_of(part);
      float* s = scores_.data() + g0 * samples;
      for (std::size_t i = 0; i < (g1 - g0) * samples; ++i)
        if (std::isnan(s[i])) s[i] = -std::numeric_limits<float>::infinity();
      int* order = orders_[static_cast<std::size_t>(worker)].data();
      detail::elites_of_groups(s, g1 - g0, samples, elites, order);
      for (std::size_t g = g0; g < g1; ++g) update_group(g, it, last, order + (g - g0) * elites, out);
    };
    parallel_for(threads, group_parts, select);
  }
}

void Cem::Impl::rank_part(std::size_t r0, std::size_t r1, int* order) {
  const std::size_t samples = static_cast<std::size_t>(config_.samples);
  float* s = scores_.data() + r0;
  for (std::size_t i = 0; i < r1 - r0; ++i)
    if (std::isnan(s[i])) s[i] = -std::numeric_limits<float>::infinity();
  const std::size_t k = std::min(static_cast<std::size_t>(config_.elites), r1 - r0);
  detail::elites_of_groups(s, 1, r1 - r0, k, order);
  const int offset = static_cast<int>(r0 % samples);  // from the part's rows to its group's
  for (std::size_t e = 0; e < k; ++e) order[e] += offset;
}

void Cem::Impl::merge_elites(std::size_t g, std::span<const int> starts, std::size_t p0, std::size_t p1, int* order) {
  const std::size_t samples = static_cast<std::size_t>(config_.samples);
  const std::size_t elites = static_cast<std::size_t>(config_.elites);
  const float* s = scores_.data() + g * samples;
  std::fill(part_heads_.begin() + static_cast<std::ptrdiff_t>(p0), part_heads_.begin() + static_cast<std::ptrdiff_t>(p1), 0);
  for (std::size_t e = 0; e < elites; ++e) {
    // the best head of the parts' lists, ties to the lower index: a stable sort's order
    std::size_t from = p1;
    int best = -1;
    for (std::size_t p = p0; p < p1; ++p) {
      const std::size_t len = static_cast<std::size_t>(starts[p + 1] - starts[p]);
      const std::size_t head = part_heads_[p];
      if (head == std::min(elites, len)) continue;
      const int i = part_orders_[p * elites + head];
      if (best < 0 || s[i] > s[best] || (s[i] == s[best] && i < best)) {
        best = i;
        from = p;
      }
    }
    order[e] = best;
    ++part_heads_[from];
  }
}

void Cem::Impl::update_group(std::size_t g, int it, bool last, const int* order, float* out) {
  const std::size_t dim = static_cast<std::size_t>(action_dim_);
  const std::size_t samples = static_cast<std::size_t>(config_.samples);
  const std::size_t elites = static_cast<std::size_t>(config_.elites);
  const float* s = scores_.data() + g * samples;

  // the best candidate over all iterations is the answer
  const int top = order[0];
  if (it == 0 || s[top] > best_score_[g]) {
    best_score_[g] = s[top];
    std::memcpy(out + g * dim, cand_.data() + (g * samples + top) * dim, dim * sizeof(float));
  }

  // refit the Gaussian to the elites' pre-squash values (not needed after the last)
  if (last) return;
  float* mean = mean_.data() + g * dim;
  float* stddev = std_.data() + g * dim;
  for (std::size_t d = 0; d < dim; ++d) {
    float sum = 0.0f;
    for (std::size_t e = 0; e < elites; ++e) sum += raw_[(g * samples + order[e]) * dim + d];
    const float m = sum / static_cast<float>(elites);
    float sq = 0.0f;
    for (std::size_t e = 0; e < elites; ++e) {
      const float diff = raw_[(g * samples + order[e]) * dim + d] - m;
      sq += diff * diff;
    }
    mean[d] = m;
    stddev[d] = std::max(std::sqrt(sq / static_cast<float>(elites)), config_.min_std);
  }
}

}  // namespace xplore::nn
