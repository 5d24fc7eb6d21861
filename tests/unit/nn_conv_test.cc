// SPDX-License-Identifier: MIT
// Conv2d: forward against a naive double-precision loop, backward against finite
// differences (weights, bias, input), independence from buffer addresses, checkpoints, no
// heap allocation once warm (or reserved), and a tiny conv net that learns with Adam.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "support/count_allocations.h"
#include "xplore/archive.h"
#include "xplore/nn/conv.h"
#include "xplore/nn/mlp.h"
#include "xplore/nn/optim.h"
#include "xplore/rng.h"

namespace xplore::nn {
namespace {

double activate(Activation a, double x) {
  switch (a) {
    case Activation::identity:
      return x;
    case Activation::relu:
      return x > 0.0 ? x : 0.0;
    case Activation::tanh:
      return std::tanh(x);
    case Activation::sigmoid:
      return 1.0 / (1.0 + std::exp(-x));
  }
  return x;
}

// the convolution as its definition, in double, straight from the parameter buffer:
// y[n, oy, ox, f] = act(b[f] + sum W[f, ky, kx, c] x[n, oy s + ky, ox s + kx, c])
std::vector<double> reference_forward(const ConvShape& s, Activation act, std::span<const float> params,
                                      const std::vector<double>& x, int rows) {
  const int oh = s.out_height(), ow = s.out_width();
  const std::size_t bias = static_cast<std::size_t>(s.filters) * s.patch_dim();
  std::vector<double> y(static_cast<std::size_t>(rows) * s.output_dim());
  for (int n = 0; n < rows; ++n)
    for (int oy = 0; oy < oh; ++oy)
      for (int ox = 0; ox < ow; ++ox)
        for (int f = 0; f < s.filters; ++f) {
          double sum = params[bias + f];
          for (int ky = 0; ky < s.kernel; ++ky)
            for (int kx = 0; kx < s.kernel; ++kx)
              for (int c = 0; c < s.channels; ++c) {
                const double w = params[((static_cast<std::size_t>(f) * s.kernel + ky) * s.kernel + kx) * s.channels + c];
                const int iy = oy * s.stride + ky, ix = ox * s.stride + kx;
                sum += w * x[((static_cast<std::size_t>(n) * s.height + iy) * s.width + ix) * s.channels + c];
              }
          y[((static_cast<std::size_t>(n) * oh + oy) * ow + ox) * s.filters + f] = activate(act, sum);
        }
  return y;
}

double weighted_sum(const std::vector<double>& y, const std::vector<float>& c) {
  double s = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) s += y[i] * c[i];
  return s;
}

std::vector<float> random_vector(std::size_t n, Rng& rng, float scale = 1.0f) {
  std::vector<float> v(n);
  for (float& x : v) x = scale * rng.uniform(-1.0f, 1.0f);
  return v;
}

const char* name(Activation a) {
  switch (a) {
    case Activation::identity:
      return "identity";
    case Activation::relu:
      return "relu";
    case Activation::tanh:
      return "tanh";
    case Activation::sigmoid:
      return "sigmoid";
  }
  return "?";
}

// shapes with stride 1, 2 and 3, kernels from 1x1 to the whole image, non-square images,
// and strides that leave the last row or column unread
const ConvShape kShapes[] = {
    {10, 10, 4, 16, 3, 1},  // MinAtar
    {7, 9, 3, 5, 3, 2},     {8, 8, 2, 4, 4, 2}, {5, 6, 1, 3, 5, 1}, {6, 5, 7, 2, 1, 1},
    {9, 9, 3, 4, 3, 3},     {10, 10, 2, 3, 3, 2}, {4, 4, 1, 1, 2, 1},
};

TEST(Conv2d, ShapeAndLayout) {
  const ConvShape minatar{10, 10, 4, 16, 3, 1};
  EXPECT_EQ(minatar.out_height(), 8);
  EXPECT_EQ(minatar.out_width(), 8);
  EXPECT_EQ(minatar.output_dim(), 8 * 8 * 16);
  EXPECT_EQ(minatar.input_dim(), 400);
  EXPECT_EQ((ConvShape{7, 9, 3, 5, 3, 2}.out_height()), 3);
  EXPECT_EQ((ConvShape{7, 9, 3, 5, 3, 2}.out_width()), 4);
  EXPECT_EQ(describe(minatar), "10x10x4 -> 16 3x3/1");

  // a 3x3 single-channel image, one 2x2 filter [1 2; 3 4], bias 0.5
  Conv2d conv({3, 3, 1, 1, 2, 1});
  EXPECT_EQ(conv.num_params(), 5u);
  const float w[4] = {1, 2, 3, 4};
  std::copy_n(w, 4, conv.weight().begin());
  conv.bias()[0] = 0.5f;
  EXPECT_EQ(conv.params()[4], 0.5f);  // the bias right after the weights
  const float x[9] = {1, 0, 0,  //
                      0, 1, 0,  //
                      0, 0, 2};
  const auto y = conv.forward(x, 1);
  ASSERT_EQ(y.size(), 4u);
  EXPECT_FLOAT_EQ(y[0], 1 * 1 + 4 * 1 + 0.5f);  // top left window
  EXPECT_FLOAT_EQ(y[1], 3 * 1 + 0.5f);          // top right: x(1,1) under w(1,0)
  EXPECT_FLOAT_EQ(y[2], 2 * 1 + 0.5f);          // bottom left: x(1,1) under w(0,1)
  EXPECT_FLOAT_EQ(y[3], 1 * 1 + 4 * 2 + 0.5f);  // bottom right
}

TEST(Conv2d, RejectsBadShapes) {
  EXPECT_THROW(Conv2d({0, 10, 4, 16, 3, 1}), std::invalid_argument);
  EXPECT_THROW(Conv2d({10, 10, 4, 0, 3, 1}), std::invalid_argument);
  EXPECT_THROW(Conv2d({10, 10, 4, 16, 3, 0}), std::invalid_argument);
  EXPECT_THROW(Conv2d({10, 2, 4, 16, 3, 1}), std::invalid_argument);  // kernel wider than the image
  Conv2d conv({4, 4, 1, 1, 2, 1});
  EXPECT_THROW(conv.backward(nullptr), std::logic_error);  // no forward yet
}

TEST(Conv2d, InitIsDeterministicAndBounded) {
  const ConvShape s{10, 10, 4, 16, 3, 1};
  Conv2d a(s), b(s), c(s);
  Rng r1(42), r2(42), r3(43);
  a.init(r1);
  b.init(r2);
  c.init(r3);
  EXPECT_TRUE(std::equal(a.params().begin(), a.params().end(), b.params().begin()));
  EXPECT_FALSE(std::equal(a.params().begin(), a.params().end(), c.params().begin()));
  const float bound = 1.0f / std::sqrt(36.0f);
  float widest = 0.0f;
  for (float w : a.params()) {
    EXPECT_LE(std::abs(w), bound);
    widest = std::max(widest, std::abs(w));
  }
  EXPECT_GT(widest, 0.9f * bound);  // fills the range
}

TEST(Conv2d, ForwardMatchesNaiveLoops) {
  for (const ConvShape& s : kShapes) {
    for (Activation act : {Activation::identity, Activation::relu}) {
      for (int rows : {1, 3, 5}) {
        SCOPED_TRACE(describe(s) + " " + name(act) + " rows " + std::to_string(rows));
        Conv2d conv(s, act);
        Rng rng(7 + rows);
        conv.init(rng);
        const std::vector<float> x = random_vector(static_cast<std::size_t>(rows) * s.input_dim(), rng, 2.0f);
        const auto y = conv.forward(x.data(), rows);
        const auto ref = reference_forward(s, act, conv.params(), std::vector<double>(x.begin(), x.end()), rows);
        ASSERT_EQ(y.size(), ref.size());
        for (std::size_t i = 0; i < ref.size(); ++i) ASSERT_NEAR(y[i], ref[i], 1e-5 * (1.0 + std::abs(ref[i]))) << i;
      }
    }
  }
}

// L = sum c * y; dL/dparams and dL/dx against central differences of the double reference
TEST(Conv2d, BackwardMatchesFiniteDifferences) {
  const ConvShape shapes[] = {{5, 6, 2, 3, 3, 1}, {7, 7, 3, 2, 3, 2}, {4, 5, 1, 2, 2, 1}, {6, 6, 2, 2, 1, 2}};
  constexpr int kRows = 2;
  for (const ConvShape& s : shapes) {
    for (Activation act : {Activation::identity, Activation::relu, Activation::tanh, Activation::sigmoid}) {
      SCOPED_TRACE(describe(s) + " " + name(act));
      Conv2d conv(s, act);
      Rng rng(31 + static_cast<int>(act));
      conv.init(rng);
      const std::vector<float> x = random_vector(static_cast<std::size_t>(kRows) * s.input_dim(), rng, 2.0f);
      const std::vector<float> c = random_vector(static_cast<std::size_t>(kRows) * s.output_dim(), rng);
      const std::vector<double> xd(x.begin(), x.end());
      conv.forward(x.data(), kRows);
      conv.zero_grad();
      std::vector<float> dx(x.size(), 123.0f);  // backward overwrites, not adds
      conv.backward(c.data(), dx.data());

      constexpr double kStep = 1e-3;
      for (std::size_t i = 0; i < conv.num_params(); ++i) {
        const float saved = conv.params()[i];
        conv.params()[i] = saved + static_cast<float>(kStep);
        const double up = weighted_sum(reference_forward(s, act, conv.params(), xd, kRows), c);
        conv.params()[i] = saved - static_cast<float>(kStep);
        const double down = weighted_sum(reference_forward(s, act, conv.params(), xd, kRows), c);
        conv.params()[i] = saved;
        const double h = static_cast<double>(saved + static_cast<float>(kStep)) -
                         static_cast<double>(saved - static_cast<float>(kStep));
        const double numeric = (up - down) / h;
        ASSERT_NEAR(conv.grads()[i], numeric, 2e-4 + 2e-3 * std::abs(numeric)) << "param " << i;
      }
      for (std::size_t i = 0; i < x.size(); ++i) {
        std::vector<double> xp = xd, xm = xd;
        xp[i] += kStep;
        xm[i] -= kStep;
        const double numeric = (weighted_sum(reference_forward(s, act, conv.params(), xp, kRows), c) -
                                weighted_sum(reference_forward(s, act, conv.params(), xm, kRows), c)) /
                               (2 * kStep);
        ASSERT_NEAR(dx[i], numeric, 2e-4 + 2e-3 * std::abs(numeric)) << "input " << i;
      }
    }
  }
}

// A second backward adds its gradient to the first. With arbitrary floats the result need
// not be twice the first: a pass may sum its terms onto the running gradient (the bias
// sums do), which rounds differently from adding its own total, some ulps off with the
// data (1 to 11 seen; the inputs differ between -O1 and -O3 builds, as the float Rng's
// arithmetic contracts to FMA only at -O2). Here every input and dy is a multiple of 2^-8
// in [-1, 1] and the activation is the identity (delta = dy): every product is a multiple
// of 2^-16 and every partial sum (64 pixels, twice) below 2^7, so all of them are exact in
// float, in any order of summation, and the result must be twice the first to the bit.
TEST(Conv2d, BackwardAccumulatesAndZeroGradClears) {
  Conv2d conv({6, 6, 2, 3, 3, 1}, Activation::identity);
  Rng rng(3);
  conv.init(rng);
  auto dyadic_vector = [&rng](std::size_t n) {
    std::vector<float> v(n);
    for (float& x : v) x = std::round(rng.uniform(-1.0f, 1.0f) * 256.0f) / 256.0f;
    return v;
  };
  const std::vector<float> x = dyadic_vector(4 * 72), dy = dyadic_vector(4 * 48);
  conv.forward(x.data(), 4);
  conv.zero_grad();
  conv.backward(dy.data());
  const std::vector<float> once(conv.grads().begin(), conv.grads().end());
  ASSERT_TRUE(std::any_of(once.begin(), once.end(), [](float g) { return g != 0.0f; }));
  conv.backward(dy.data());
  for (std::size_t i = 0; i < once.size(); ++i) EXPECT_EQ(conv.grads()[i], 2.0f * once[i]) << "param " << i;
  conv.zero_grad();
  for (float g : conv.grads()) EXPECT_EQ(g, 0.0f);
}

// forward output, parameter gradients and input gradients are bit-identical wherever the
// caller's buffers start
TEST(Conv2d, ResultsDoNotDependOnBufferAddresses) {
  const ConvShape s{10, 10, 4, 16, 3, 1};
  constexpr int kRows = 7;
  Rng rng(12);
  Conv2d conv(s, Activation::relu);
  conv.init(rng);
  const std::vector<float> x = random_vector(kRows * 400, rng), dy = random_vector(kRows * 1024, rng);
  auto run = [&](const float* xin, const float* dyin, float* dx) {
    const auto y = conv.forward(xin, kRows);
    std::vector<float> out(y.begin(), y.end());
    conv.zero_grad();
    conv.backward(dyin, dx);
    out.insert(out.end(), conv.grads().begin(), conv.grads().end());
    return out;
  };
  std::vector<float> dx_base(x.size());
  const std::vector<float> base = run(x.data(), dy.data(), dx_base.data());
  std::vector<float> xbuf(x.size() + 16), dybuf(dy.size() + 16), dxbuf(x.size() + 16);
  for (int shift = 1; shift < 16; ++shift) {
    std::copy(x.begin(), x.end(), xbuf.begin() + shift);
    std::copy(dy.begin(), dy.end(), dybuf.begin() + shift);
    const std::vector<float> got = run(xbuf.data() + shift, dybuf.data() + shift, dxbuf.data() + shift);
    EXPECT_EQ(got, base) << "shift " << shift;
    EXPECT_TRUE(std::equal(dx_base.begin(), dx_base.end(), dxbuf.begin() + shift)) << "shift " << shift;
  }
}

TEST(Conv2d, CopyAndSoftUpdate) {
  const ConvShape s{5, 5, 2, 3, 3, 1};
  Conv2d a(s), b(s);
  Rng r1(1), r2(2);
  a.init(r1);
  b.init(r2);
  const std::vector<float> pa(a.params().begin(), a.params().end());
  const std::vector<float> pb(b.params().begin(), b.params().end());
  a.soft_update_from(b, 0.25f);
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_NEAR(a.params()[i], 0.75f * pa[i] + 0.25f * pb[i], 1e-7f);
  Conv2d c(s);
  c.copy_from(b);
  EXPECT_TRUE(std::equal(c.params().begin(), c.params().end(), pb.begin()));
  Conv2d other({5, 5, 2, 3, 3, 2});
  EXPECT_THROW(other.copy_from(a), std::invalid_argument);
  EXPECT_THROW(other.soft_update_from(a, 0.5f), std::invalid_argument);
}

// a few Adam steps of L = 0.5 |y - t|^2 on a fixed batch
void train_steps(Conv2d& conv, Adam& adam, const std::vector<float>& x, const std::vector<float>& t, int rows,
                 int steps) {
  std::vector<float> dy(t.size());
  for (int k = 0; k < steps; ++k) {
    const auto y = conv.forward(x.data(), rows);
    for (std::size_t i = 0; i < t.size(); ++i) dy[i] = y[i] - t[i];
    conv.zero_grad();
    conv.backward(dy.data());
    adam.step(conv.params(), conv.grads());
  }
}

TEST(Conv2d, SaveLoadRoundTripContinuesIdentically) {
  const ConvShape s{10, 10, 4, 16, 3, 1};
  constexpr int kRows = 8;
  Rng rng(9);
  const std::vector<float> x = random_vector(kRows * 400, rng), t = random_vector(kRows * 1024, rng);
  Conv2d conv(s, Activation::relu);
  conv.init(rng);
  Adam adam(conv.num_params(), AdamConfig{});
  train_steps(conv, adam, x, t, kRows, 5);

  ArchiveWriter writer;
  conv.save(writer, "conv");
  adam.save(writer, "conv_adam");
  const ArchiveReader reader = ArchiveReader::parse(writer.serialize());

  Conv2d loaded(s, Activation::relu);
  Rng other(77);
  loaded.init(other);
  Adam loaded_adam(loaded.num_params(), AdamConfig{});
  loaded.load(reader, "conv");
  loaded_adam.load(reader, "conv_adam");
  EXPECT_TRUE(std::equal(conv.params().begin(), conv.params().end(), loaded.params().begin()));
  EXPECT_THROW(loaded.backward(t.data()), std::logic_error);  // load forgets the last forward

  const auto y1 = conv.forward(x.data(), kRows);
  const std::vector<float> out1(y1.begin(), y1.end());
  const auto y2 = loaded.forward(x.data(), kRows);
  EXPECT_TRUE(std::equal(out1.begin(), out1.end(), y2.begin()));
  train_steps(conv, adam, x, t, kRows, 5);
  train_steps(loaded, loaded_adam, x, t, kRows, 5);
  EXPECT_TRUE(std::equal(conv.params().begin(), conv.params().end(), loaded.params().begin()));
}

TEST(Conv2d, LoadRejectsAnotherShapeWithBothShapesInTheMessage) {
  Conv2d conv({10, 10, 4, 16, 3, 1}, Activation::relu);
  ArchiveWriter writer;
  conv.save(writer, "conv");
  const ArchiveReader reader = ArchiveReader::from(writer);
  Conv2d other({10, 10, 4, 8, 3, 1}, Activation::relu);
  try {
    other.load(reader, "conv");
    FAIL() << "expected an ArchiveError";
  } catch (const ArchiveError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("10x10x4 -> 16 3x3/1"), std::string::npos) << what;
    EXPECT_NE(what.find("10x10x4 -> 8 3x3/1"), std::string::npos) << what;
    EXPECT_NE(what.find("conv"), std::string::npos) << what;
  }
  Conv2d other_activation({10, 10, 4, 16, 3, 1}, Activation::tanh);
  EXPECT_THROW(other_activation.load(reader, "conv"), ArchiveError);
  EXPECT_THROW(conv.load(reader, "trunk"), ArchiveError);
}

// Images of 6x6x2: one pixel of channel 0 is lit, anywhere in the left half (label -1) or
// the right half (label +1), and channel 1 holds noise. conv 4 3x3 -> ReLU -> dense 1.
TEST(Conv2d, TinyConvNetLearnsWhichHalfIsLitWithAdam) {
  const ConvShape s{6, 6, 2, 4, 3, 1};
  constexpr int kRows = 32;
  auto make_batch = [&](Rng& rng, std::vector<float>& x, std::vector<float>& label) {
    x.assign(static_cast<std::size_t>(kRows) * s.input_dim(), 0.0f);
    label.resize(kRows);
    for (int r = 0; r < kRows; ++r) {
      float* image = x.data() + static_cast<std::size_t>(r) * s.input_dim();
      for (int p = 0; p < 36; ++p) image[p * 2 + 1] = 0.3f * rng.uniform(-1.0f, 1.0f);
      const bool right = rng.uniform() < 0.5f;
      const int row = static_cast<int>(rng.integer(6)), col = static_cast<int>(rng.integer(3)) + (right ? 3 : 0);
      image[(row * 6 + col) * 2] = 1.0f;
      label[r] = right ? 1.0f : -1.0f;
    }
  };
  auto train = [&] {
    Conv2d conv(s, Activation::relu);
    Mlp head({s.output_dim(), 1}, Activation::relu);
    Rng rng(2024);
    conv.init(rng);
    head.init(rng);
    Adam conv_adam(conv.num_params(), AdamConfig{3e-3f}), head_adam(head.num_params(), AdamConfig{3e-3f});
    std::vector<float> x, label, dy(kRows), dfeat(static_cast<std::size_t>(kRows) * s.output_dim());
    double first = 0, last = 0;
    for (int step = 0; step < 600; ++step) {
      make_batch(rng, x, label);
      const auto feat = conv.forward(x.data(), kRows);
      const auto y = head.forward(feat.data(), kRows);
      double mse = 0;
      for (int r = 0; r < kRows; ++r) {
        const float e = y[r] - label[r];
        mse += static_cast<double>(e) * e / kRows;
        dy[r] = 2.0f * e / kRows;
      }
      if (step == 0) first = mse;
      last = mse;
      conv.zero_grad();
      head.zero_grad();
      head.backward(dy.data(), dfeat.data());
      conv.backward(dfeat.data());
      conv_adam.step(conv.params(), conv.grads());
      head_adam.step(head.params(), head.grads());
    }
    // held-out images: the sign of the output names the half
    Rng test_rng(99);
    int correct = 0;
    for (int k = 0; k < 4; ++k) {
      make_batch(test_rng, x, label);
      const auto feat = conv.forward(x.data(), kRows);
      const auto y = head.forward(feat.data(), kRows);
      for (int r = 0; r < kRows; ++r) correct += (y[r] > 0.0f) == (label[r] > 0.0f);
    }
    std::vector<float> params(conv.params().begin(), conv.params().end());
    return std::make_tuple(first, last, correct, params);
  };
  const auto [first, last, correct, params] = train();
  EXPECT_GT(first, 0.5);
  EXPECT_LT(last, 0.05) << "first " << first;
  EXPECT_EQ(correct, 4 * kRows);
  const auto [first2, last2, correct2, params2] = train();  // and deterministically so
  EXPECT_EQ(last, last2);
  EXPECT_EQ(params, params2);
}

#if defined(XPLORE_COUNT_ALLOCS)
TEST(Conv2d, WarmForwardBackwardAndOptimisersAllocateNothing) {
  const ConvShape s{10, 10, 4, 16, 3, 1};
  constexpr int kBatch = 32;
  Rng rng(5);
  const std::vector<float> x = random_vector(kBatch * 400, rng), dy = random_vector(kBatch * 1024, rng);
  std::vector<float> dx(x.size());
  for (bool reserved : {false, true}) {
    SCOPED_TRACE(reserved ? "reserved" : "warmed by a first pass");
    Conv2d conv(s, Activation::relu);
    conv.init(rng);
    Adam adam(conv.num_params(), AdamConfig{});
    RmsProp rms(conv.num_params(), RmsPropConfig{});
    auto work = [&](int rows) {
      conv.forward(x.data(), rows);
      conv.zero_grad();
      conv.backward(dy.data(), dx.data());
      conv.backward(dy.data());
      adam.step(conv.params(), conv.grads());
      rms.step(conv.params(), conv.grads());
    };
    if (reserved) {
      conv.reserve(kBatch);
      adam.step(conv.params(), conv.grads());  // the optimisers allocate nothing anyway
    } else {
      work(kBatch);
    }
    g_allocs = 0;
    g_counting = true;
    work(kBatch);
    work(1);
    work(kBatch / 2 + 3);  // smaller batches reuse the buffers
    g_counting = false;
    EXPECT_EQ(g_allocs.load(), 0);
  }
}
#endif

}  // namespace
}  // namespace xplore::nn
