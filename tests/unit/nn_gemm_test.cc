// SPDX-License-Identifier: MIT
// The SDK's matrix-product path (sdk/src/nn/gemm.h) against a double-precision reference
// over every transpose, edge shapes and k blocks, its epilogues, and its thread pool: every
// part runs once, errors come back, and results are bit-identical at any thread count. The
// tests named Gemm run on the path of the instruction set in use (CTest runs them again
// under XPLORE_ISA=baseline); those named GemmPaths run every path this CPU supports, and
// check that the AVX-512 and AVX2 kernels give the same bits.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "../sdk/src/nn/gemm.h"
#include "../sdk/src/nn/parallel.h"
#include "xplore/rng.h"

namespace {

using xplore::nn::detail::Epilogue;
using xplore::nn::detail::Index;
namespace d = xplore::nn::detail;

std::vector<float> random_values(std::size_t n, std::uint64_t seed) {
  xplore::Rng rng(seed);
  std::vector<float> v(n);
  for (float& x : v) x = rng.uniform(-1.0f, 1.0f);
  return v;
}

// A row-major problem with padded leading dimensions, so strides are exercised too.
struct Problem {
  Index m, n, k;
  bool ta, tb;
  Index lda, ldb, ldc;
  std::vector<float> a, b, c;

  Problem(Index m_, Index n_, Index k_, bool ta_, bool tb_, std::uint64_t seed)
      : m(m_), n(n_), k(k_), ta(ta_), tb(tb_) {
    lda = (ta ? m : k) + 3;
    ldb = (tb ? k : n) + 2;
    ldc = n + 5;
    a = random_values(static_cast<std::size_t>((ta ? k : m) * lda), seed);
    b = random_values(static_cast<std::size_t>((tb ? n : k) * ldb), seed + 1);
    c = random_values(static_cast<std::size_t>(m * ldc), seed + 2);
  }
  float op_a(Index i, Index kk) const { return ta ? a[kk * lda + i] : a[i * lda + kk]; }
  float op_b(Index kk, Index j) const { return tb ? b[j * ldb + kk] : b[kk * ldb + j]; }

  // c per the epilogue, in double
  std::vector<double> reference(const Epilogue& e) const {
    std::vector<double> out(c.begin(), c.end());
    for (Index i = 0; i < m; ++i)
      for (Index j = 0; j < n; ++j) {
        double s = e.accumulate ? c[i * ldc + j] : 0.0;
        for (Index kk = 0; kk < k; ++kk) s += static_cast<double>(op_a(i, kk)) * op_b(kk, j);
        if (e.row_bias) s += e.row_bias[i];
        if (e.col_bias) s += e.col_bias[j];
        if (e.relu) s = std::max(s, 0.0);
        if (e.keep_positive && !(e.keep_positive[i * ldc + j] > 0.0f)) s = 0.0;
        out[i * ldc + j] = s;
      }
    return out;
  }
};

void expect_near(const std::vector<float>& got, const std::vector<double>& want, Index k, const char* what) {
  ASSERT_EQ(got.size(), want.size());
  const double tolerance = 1e-5 * (1.0 + std::sqrt(static_cast<double>(k)));
  for (std::size_t i = 0; i < got.size(); ++i)
    ASSERT_NEAR(got[i], want[i], tolerance * (1.0 + std::abs(want[i]))) << what << " at value " << i;
}

TEST(Gemm, MatchesReferenceForEveryTransposeAndEdgeShape) {
  std::vector<float> workspace;
  for (Index m : {1, 4, 5, 12, 13, 64, 257})
    for (Index n : {1, 3, 31, 33, 100})
      for (Index k : {1, 6, 256, 300})
        for (bool ta : {false, true})
          for (bool tb : {false, true}) {
            Problem p(m, n, k, ta, tb, static_cast<std::uint64_t>(m * 1000 + n * 10 + k));
            const auto want = p.reference(Epilogue{});
            d::gemm_add(m, n, k, p.a.data(), p.lda, ta, p.b.data(), p.ldb, tb, p.c.data(), p.ldc, workspace);
            SCOPED_TRACE(::testing::Message() << m << "x" << n << "x" << k << " ta " << ta << " tb " << tb);
            expect_near(p.c, want, k, "gemm_add");
          }
}

TEST(Gemm, OneRowProductsWithKeepMaskMatchTheReference) {
  // m = 1 through the kernel (not a matrix-vector case: a is strided), the one-row kernel's
  // masked stores over 200 columns
  Problem p(1, 200, 70, true, false, 21);
  const auto keep = random_values(p.c.size(), 8);
  const auto col_bias = random_values(200, 9);
  const Epilogue e{.accumulate = false, .col_bias = col_bias.data(), .relu = true, .keep_positive = keep.data()};
  const auto want = p.reference(e);
  std::vector<float> storage;
  d::gemm(p.m, p.a.data(), p.lda, p.ta, d::prepare_b(p.k, p.n, p.b.data(), p.ldb, false, storage), p.c.data(), p.ldc,
          e);
  expect_near(p.c, want, p.k, "one row");
}

TEST(Gemm, EpiloguesSetBiasAndReluOnceAcrossKBlocks) {
  // k = 300 spans two k blocks: biases must be added once and the ReLU and the mask
  // applied to the total
  for (bool accumulate : {false, true})
    for (bool relu : {false, true})
      for (bool ta : {false, true}) {
        Problem p(29, 45, 300, ta, true, 77);
        const auto row_bias = random_values(static_cast<std::size_t>(p.m), 5);
        const auto col_bias = random_values(static_cast<std::size_t>(p.n), 6);
        const auto keep = random_values(p.c.size(), 7);  // about half of it positive
        const Epilogue e{.accumulate = accumulate, .row_bias = row_bias.data(), .col_bias = col_bias.data(),
                         .relu = relu, .keep_positive = ta ? keep.data() : nullptr};
        const auto want = p.reference(e);
        std::vector<float> storage;
        const auto b = d::prepare_b(p.k, p.n, p.b.data(), p.ldb, p.tb, storage);
        d::gemm(p.m, p.a.data(), p.lda, p.ta, b, p.c.data(), p.ldc, e);
        SCOPED_TRACE(::testing::Message() << "accumulate " << accumulate << " relu " << relu << " ta " << ta);
        expect_near(p.c, want, p.k, "epilogue");
        if (relu) {
          bool clipped = false;
          for (double w : want) clipped = clipped || w == 0.0;
          EXPECT_TRUE(clipped) << "the ReLU case should clip something";
        }
      }
}

TEST(Gemm, NoProductsLeavesTheEpilogueAlone) {
  Problem p(7, 9, 0, false, false, 3);
  const auto col_bias = random_values(9, 4);
  const Epilogue e{.accumulate = true, .col_bias = col_bias.data(), .relu = true};
  const auto want = p.reference(e);
  std::vector<float> storage;
  d::gemm(p.m, p.a.data(), p.lda, false, d::prepare_b(0, p.n, p.b.data(), p.ldb, false, storage), p.c.data(), p.ldc, e);
  expect_near(p.c, want, 1, "k = 0");
}

TEST(Gemm, PreparedPanelsGiveTheSameBitsAsPackingOnTheFly) {
  Problem p(100, 70, 300, false, true, 9);
  std::vector<float> a_storage, b_storage;
  const auto b = d::prepare_b(p.k, p.n, p.b.data(), p.ldb, p.tb, b_storage);
  std::vector<float> direct = p.c, prepared = p.c;
  d::gemm(p.m, p.a.data(), p.lda, false, b, direct.data(), p.ldc, Epilogue{});
  d::gemm(d::prepare_a(p.m, p.k, p.a.data(), p.lda, false, a_storage), b, prepared.data(), p.ldc, Epilogue{});
  EXPECT_EQ(direct, prepared);
}

TEST(Gemm, APreparedBIsFoundAgainInItsStorage) {
  // what prepare_b returned, from the storage alone (a caller that keeps only that)
  for (bool tb : {false, true}) {
    Problem p(3, 70, 40, false, tb, 13);
    std::vector<float> storage;
    const auto made = d::prepare_b(p.k, p.n, p.b.data(), p.ldb, tb, storage);
    const auto found = d::prepared_b_in(storage, p.k, p.n, p.b.data(), p.ldb, tb);
    EXPECT_EQ(found.data, made.data) << "tb " << tb;
    EXPECT_EQ(found.ld, made.ld);
    EXPECT_EQ(found.transposed, made.transposed);
    EXPECT_EQ(found.k, made.k);
    EXPECT_EQ(found.n, made.n);
  }
}

TEST(Gemm, DotEpilogueSumsTheFinalRowsInOrderLikeAOneRowProduct) {
  // c = relu(a b + row_bias) feeds a one-output layer: dot_out[j] += sum_i w[i] c(i, j).
  // Folded into the stores, it must equal the separate 1 x m product over the stored c (to
  // the bit with one k block of the AVX-512 kernel, whose one-row product sums in the same
  // order), at any thread count, over k blocks and partial row blocks and panels, and with
  // c left unwritten when only the dot is wanted.
  for (Index m : {29, 256})
    for (Index k : {6, 300})
      for (bool store_c : {true, false}) {
        Problem p(m, 45, k, false, false, 31);
        const auto row_bias = random_values(static_cast<std::size_t>(m), 5);
        const auto w = random_values(static_cast<std::size_t>(m), 6);
        std::vector<float> storage, w_storage;
        const auto b = d::prepare_b(p.k, p.n, p.b.data(), p.ldb, false, storage);
        // the layer, then the one-output layer as a product of its own
        std::vector<float> c = p.c, want(static_cast<std::size_t>(p.n), 0.0f);
        d::gemm(p.m, p.a.data(), p.lda, false, b, c.data(), p.ldc,
                Epilogue{.accumulate = false, .row_bias = row_bias.data(), .relu = true});
        d::gemm(1, w.data(), m, false, d::prepare_b(m, p.n, c.data(), p.ldc, false, w_storage), want.data(), p.n,
                Epilogue{.accumulate = false});
        for (int threads : {1, 3}) {
          std::vector<float> folded = p.c, dot(static_cast<std::size_t>(p.n), 0.0f);
          d::gemm(p.m, p.a.data(), p.lda, false, b, folded.data(), p.ldc,
                  Epilogue{.accumulate = false, .row_bias = row_bias.data(), .relu = true, .dot_weights = w.data(),
                           .dot_out = dot.data(), .store_c = store_c},
                  threads);
          SCOPED_TRACE(::testing::Message() << m << " rows, k " << k << ", store_c " << store_c << ", " << threads
                                            << " threads");
          if (xplore::nn::active_isa() != xplore::nn::Isa::baseline) {
            EXPECT_EQ(dot, want);  // m <= 256: the separate product's k is one block
          }
          for (Index j = 0; j < p.n; ++j) {
            double s = 0;
            for (Index i = 0; i < m; ++i) s += static_cast<double>(w[i]) * c[i * p.ldc + j];
            ASSERT_NEAR(dot[j], s, 1e-4 * (1.0 + std::abs(s))) << "column " << j;
          }
          if (store_c) {
            EXPECT_EQ(folded, c);
          }
        }
      }
}

TEST(Gemm, ResultsAreBitIdenticalAtAnyThreadCount) {
  for (Index m : {1, 37, 300}) {
    Problem p(m, 130, 280, m % 2 == 1, true, 11);
    std::vector<float> storage;
    const auto b = d::prepare_b(p.k, p.n, p.b.data(), p.ldb, p.tb, storage);
    std::vector<float> one = p.c;
    d::gemm(p.m, p.a.data(), p.lda, p.ta, b, one.data(), p.ldc, Epilogue{.relu = true}, 1);
    for (int threads : {2, 3, 8}) {
      std::vector<float> many = p.c;
      d::gemm(p.m, p.a.data(), p.lda, p.ta, b, many.data(), p.ldc, Epilogue{.relu = true}, threads);
      EXPECT_EQ(one, many) << m << " rows at " << threads << " threads";
    }
  }
}

// The instruction sets this CPU supports, lowest first
std::vector<xplore::nn::Isa> supported_isas() {
  std::vector<xplore::nn::Isa> isas;
  for (auto isa : {xplore::nn::Isa::baseline, xplore::nn::Isa::avx2, xplore::nn::Isa::avx512})
    if (static_cast<int>(isa) <= static_cast<int>(xplore::nn::best_supported_isa())) isas.push_back(isa);
  return isas;
}

// One product through a path: op(a) op(b) with the epilogue, A prepared in panels or read
// in place, at `threads` threads
std::vector<float> product_on(const d::GemmPath& path, const Problem& p, const Epilogue& e, bool prepared_a,
                              int threads) {
  std::vector<float> c = p.c, a_storage, b_storage;
  const auto b = path.prepare_b(p.k, p.n, p.b.data(), p.ldb, p.tb, b_storage, threads);
  if (prepared_a)
    path.gemm_prepared(path.prepare_a(p.m, p.k, p.a.data(), p.lda, p.ta, a_storage), b, c.data(), p.ldc, e, threads);
  else
    path.gemm(p.m, p.a.data(), p.lda, p.ta, b, c.data(), p.ldc, e, threads);
  return c;
}

// The shapes of the path tests: every edge of the 12 x 32 and 6 x 16 tiles, both sides of
// a k block of 256, and the 32 rows of a 32-unit layer (five 6-row blocks and a 2-row one)
struct Shape {
  Index m, n, k;
};
std::vector<Shape> edge_shapes() {
  std::vector<Shape> shapes;
  for (Index m : {1, 2, 5, 6, 7, 12, 13, 25, 32, 250})
    for (Index n : {1, 7, 8, 9, 16, 17, 33, 70})
      for (Index k : {1, 9, 256, 300}) shapes.push_back({m, n, k});
  return shapes;
}

TEST(GemmPaths, EveryPathMatchesTheReference) {
  for (auto isa : supported_isas()) {
    const d::GemmPath& path = d::gemm_path(isa);
    for (const Shape& s : edge_shapes())
      for (bool ta : {false, true})
        for (bool tb : {false, true}) {
          Problem p(s.m, s.n, s.k, ta, tb, static_cast<std::uint64_t>(s.m * 7919 + s.n * 31 + s.k));
          const auto col_bias = random_values(static_cast<std::size_t>(s.n), 3);
          const Epilogue e{.accumulate = (s.m + s.n) % 2 == 0, .col_bias = col_bias.data(), .relu = tb};
          SCOPED_TRACE(::testing::Message() << xplore::nn::isa_name(isa) << " " << s.m << "x" << s.n << "x" << s.k
                                            << " ta " << ta << " tb " << tb);
          expect_near(product_on(path, p, e, ta != tb, 1), p.reference(e), s.k, "path");
        }
  }
}

TEST(GemmPaths, Avx512AndAvx2GiveTheSameBits) {
  if (xplore::nn::best_supported_isa() != xplore::nn::Isa::avx512)
    GTEST_SKIP() << "this CPU has no AVX-512 (best: "
                 << xplore::nn::isa_name(xplore::nn::best_supported_isa()) << "): nothing to compare the AVX2 kernel with";
  const d::GemmPath& wide = d::gemm_path(xplore::nn::Isa::avx512);
  const d::GemmPath& narrow = d::gemm_path(xplore::nn::Isa::avx2);
  for (const Shape& s : edge_shapes())
    for (bool ta : {false, true})
      for (bool tb : {false, true}) {
        Problem p(s.m, s.n, s.k, ta, tb, static_cast<std::uint64_t>(s.m * 131 + s.n * 17 + s.k));
        const auto row_bias = random_values(static_cast<std::size_t>(s.m), 4);
        const auto col_bias = random_values(static_cast<std::size_t>(s.n), 5);
        const auto keep = random_values(p.c.size(), 6);
        const auto w = random_values(static_cast<std::size_t>(s.m), 7);
        std::vector<float> dot_wide(static_cast<std::size_t>(s.n), 0.5f), dot_narrow = dot_wide;
        Epilogue e{.accumulate = ta, .row_bias = row_bias.data(), .col_bias = col_bias.data(), .relu = true,
                   .keep_positive = tb ? keep.data() : nullptr};
        SCOPED_TRACE(::testing::Message() << s.m << "x" << s.n << "x" << s.k << " ta " << ta << " tb " << tb);
        for (int threads : {1, 3}) {
          EXPECT_EQ(product_on(wide, p, e, false, threads), product_on(narrow, p, e, false, threads));
          EXPECT_EQ(product_on(wide, p, e, true, threads), product_on(narrow, p, e, true, threads));
        }
        Epilogue with_dot = e;
        with_dot.dot_weights = w.data();
        with_dot.dot_out = dot_wide.data();
        const auto c_wide = product_on(wide, p, with_dot, false, 1);
        with_dot.dot_out = dot_narrow.data();
        EXPECT_EQ(c_wide, product_on(narrow, p, with_dot, false, 1));
        EXPECT_EQ(dot_wide, dot_narrow);
      }
}

TEST(GemmPaths, ForcedIsaIsTheOneInUse) {
  // XPLORE_ISA, when CTest sets it, picks the path (else the best one the CPU has)
  const char* forced = std::getenv("XPLORE_ISA");
  const auto active = xplore::nn::active_isa();
  if (forced && *forced) EXPECT_EQ(xplore::nn::isa_name(active), forced);
  else EXPECT_EQ(active, xplore::nn::best_supported_isa());
  EXPECT_EQ(&d::active_gemm_path(), &d::gemm_path(active));
}

TEST(ParallelFor, RunsEveryPartOnceOnDistinctWorkers) {
  for (int threads : {1, 2, 4})
    for (int parts : {1, 3, 64}) {
      std::vector<std::atomic<int>> runs(static_cast<std::size_t>(parts));
      std::atomic<int> bad_worker{0};
      auto job = [&](int part, int worker) {
        runs[static_cast<std::size_t>(part)].fetch_add(1);
        if (worker < 0 || worker >= threads) bad_worker.fetch_add(1);
      };
      d::parallel_for(threads, parts, job);
      for (int p = 0; p < parts; ++p) EXPECT_EQ(runs[static_cast<std::size_t>(p)].load(), 1) << "part " << p;
      EXPECT_EQ(bad_worker.load(), 0);
    }
}

TEST(ParallelFor, AJobStartedInsideAPartRunsInline) {
  std::atomic<int> inner{0}, bad_worker{0};
  auto outer = [&](int, int) {
    auto job = [&](int, int worker) {
      inner.fetch_add(1);
      if (worker != 0) bad_worker.fetch_add(1);
    };
    d::parallel_for(2, 4, job);
  };
  d::parallel_for(2, 6, outer);
  EXPECT_EQ(inner.load(), 24);
  EXPECT_EQ(bad_worker.load(), 0);
}

TEST(ParallelFor, AnErrorInAPartReachesTheCallerAndThePoolGoesOn) {
  std::atomic<int> ran{0};
  auto failing = [&](int part, int) {
    ran.fetch_add(1);
    if (part == 5) throw std::runtime_error("part 5 failed");
  };
  EXPECT_THROW(d::parallel_for(2, 16, failing), std::runtime_error);
  EXPECT_EQ(ran.load(), 16) << "the other parts still run";
  std::atomic<int> after{0};
  auto counting = [&](int, int) { after.fetch_add(1); };
  d::parallel_for(2, 10, counting);
  EXPECT_EQ(after.load(), 10);
}

}  // namespace
