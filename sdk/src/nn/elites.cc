// SPDX-License-Identifier: MIT
// CEM's elite selection: insertion one group at a time, or eight groups at once with AVX2.
#include "elites.h"

#include <climits>
#include <limits>

#include "xplore/nn/isa.h"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace xplore::nn::detail {
namespace {

// One group, kept by insertion as the samples go past: most fall below the last elite at
// one comparison
void elites_of_group(const float* s, std::size_t samples, std::size_t k, int* order) {
  std::size_t kept = 0;
  for (std::size_t i = 0; i < samples; ++i) {
    if (kept == k && !(s[i] > s[order[kept - 1]])) continue;
    std::size_t at = kept < k ? kept++ : kept - 1;
    for (; at > 0 && s[i] > s[order[at - 1]]; --at) order[at] = order[at - 1];
    order[at] = static_cast<int>(i);
  }
}

#if defined(__x86_64__)
// Eight groups, one in each lane: every sample goes down the K best so far and swaps places
// with each one it beats (a higher score, or an equal one at a lower index; the empty places
// hold -inf at index INT_MAX, which every sample beats), so the lanes stay sorted. Branch
// free: one group's insertion mispredicted about a third of its samples' branches, 8% of
// the quickstart's QXplore in perf record.
template <int K>
[[gnu::target("avx2")]] void elites_of_8_groups_avx2(const float* s, std::size_t samples, int* order) {
  const __m256i lane_offsets =
      _mm256_mullo_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), _mm256_set1_epi32(static_cast<int>(samples)));
  __m256 best[K];
  __m256i index[K];
  for (int e = 0; e < K; ++e) {
    best[e] = _mm256_set1_ps(-std::numeric_limits<float>::infinity());
    index[e] = _mm256_set1_epi32(INT_MAX);
  }
  for (std::size_t i = 0; i < samples; ++i) {
    __m256 x = _mm256_i32gather_ps(s + i, lane_offsets, 4);
    __m256i xi = _mm256_set1_epi32(static_cast<int>(i));
    for (int e = 0; e < K; ++e) {
      const __m256 lower_index = _mm256_castsi256_ps(_mm256_cmpgt_epi32(index[e], xi));
      const __m256 beats = _mm256_or_ps(_mm256_cmp_ps(x, best[e], _CMP_GT_OQ),
                                        _mm256_and_ps(_mm256_cmp_ps(x, best[e], _CMP_EQ_OQ), lower_index));
      const __m256 kept = _mm256_blendv_ps(best[e], x, beats);
      x = _mm256_blendv_ps(x, best[e], beats);
      best[e] = kept;
      const __m256 index_e = _mm256_castsi256_ps(index[e]), xi_f = _mm256_castsi256_ps(xi);
      index[e] = _mm256_castps_si256(_mm256_blendv_ps(index_e, xi_f, beats));
      xi = _mm256_castps_si256(_mm256_blendv_ps(xi_f, index_e, beats));
    }
  }
  alignas(32) int lanes[K][8];
  for (int e = 0; e < K; ++e) _mm256_store_si256(reinterpret_cast<__m256i*>(lanes[e]), index[e]);
  for (int g = 0; g < 8; ++g)
    for (int e = 0; e < K; ++e) order[g * K + e] = lanes[e][g];
}

using EightGroups = void (*)(const float*, std::size_t, int*);
constexpr int kMaxLaneK = 8;
constexpr EightGroups kEightGroups[kMaxLaneK + 1] = {
    nullptr,
    elites_of_8_groups_avx2<1>,
    elites_of_8_groups_avx2<2>,
    elites_of_8_groups_avx2<3>,
    elites_of_8_groups_avx2<4>,
    elites_of_8_groups_avx2<5>,
    elites_of_8_groups_avx2<6>,
    elites_of_8_groups_avx2<7>,
    elites_of_8_groups_avx2<8>};
#endif

}  // namespace

void elites_of_groups(const float* scores, std::size_t groups, std::size_t samples, std::size_t k, int* order) {
  std::size_t g = 0;
#if defined(__x86_64__)
  if (k >= 1 && k <= kMaxLaneK && active_isa() != Isa::baseline) {
    const EightGroups eight = kEightGroups[k];
    for (; g + 8 <= groups; g += 8) eight(scores + g * samples, samples, order + g * k);
  }
#endif
  for (; g < groups; ++g) elites_of_group(scores + g * samples, samples, k, order + g * k);
}

}  // namespace xplore::nn::detail
