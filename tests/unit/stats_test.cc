// SPDX-License-Identifier: MIT
// RunningMeanStd: batch merges against a two-pass mean and variance, normalisation, checkpoints.
#include "xplore/stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "xplore/archive.h"
#include "xplore/rng.h"

namespace xplore {
namespace {

TEST(RunningMeanStd, UnevenBatchesMatchTwoPass) {
  constexpr std::size_t kDim = 4, kRows = 1000;
  Rng rng(7);
  std::vector<float> data(kDim * kRows);
  // different scales and offsets per dimension, far from zero mean
  for (std::size_t r = 0; r < kRows; ++r)
    for (std::size_t i = 0; i < kDim; ++i)
      data[r * kDim + i] = 100.0f * static_cast<float>(i) + (1.0f + i) * rng.normal();

  RunningMeanStd stats(kDim);
  const std::size_t batches[] = {1, 7, 250, 3, 1, 500, 238};
  std::size_t start = 0;
  for (std::size_t rows : batches) {
    stats.update(data.data() + start * kDim, rows);
    start += rows;
  }
  ASSERT_EQ(start, kRows);
  EXPECT_EQ(stats.count(), static_cast<double>(kRows));

  for (std::size_t i = 0; i < kDim; ++i) {
    double mean = 0.0;
    for (std::size_t r = 0; r < kRows; ++r) mean += data[r * kDim + i];
    mean /= kRows;
    double var = 0.0;
    for (std::size_t r = 0; r < kRows; ++r) {
      const double d = data[r * kDim + i] - mean;
      var += d * d;
    }
    var /= kRows;
    EXPECT_NEAR(stats.mean()[i], mean, 1e-9 * (1.0 + std::abs(mean))) << "dim " << i;
    EXPECT_NEAR(stats.var()[i], var, 1e-9 * var) << "dim " << i;
    EXPECT_NEAR(stats.stddev(i), std::sqrt(var), 1e-9 * std::sqrt(var));
  }
}

TEST(RunningMeanStd, OneSampleAtATime) {
  RunningMeanStd stats(2);
  EXPECT_EQ(stats.var()[0], 0.0);
  const float a[2] = {1.0f, -2.0f}, b[2] = {3.0f, 2.0f}, c[2] = {5.0f, 0.0f};
  stats.update(std::span<const float>(a, 2));
  EXPECT_EQ(stats.mean()[0], 1.0);
  EXPECT_EQ(stats.var()[0], 0.0);
  stats.update(std::span<const float>(b, 2));
  stats.update(std::span<const float>(c, 2));
  EXPECT_DOUBLE_EQ(stats.mean()[0], 3.0);
  EXPECT_DOUBLE_EQ(stats.mean()[1], 0.0);
  EXPECT_DOUBLE_EQ(stats.var()[0], 8.0 / 3.0);
  EXPECT_DOUBLE_EQ(stats.var()[1], 8.0 / 3.0);
  stats.update(a, 0);  // an empty batch changes nothing
  EXPECT_EQ(stats.count(), 3.0);
}

TEST(RunningMeanStd, NormalizeStandardisesAndClips) {
  RunningMeanStd stats(2);
  const float rows[4] = {0.0f, 10.0f, 2.0f, 30.0f};  // means 1, 20; stds 1, 10
  stats.update(rows, 2);
  std::vector<float> x = {2.0f, 25.0f, 1.0f, 1000.0f};  // two rows
  stats.normalize(x, 5.0f);
  EXPECT_NEAR(x[0], 1.0f, 1e-6);
  EXPECT_NEAR(x[1], 0.5f, 1e-6);
  EXPECT_NEAR(x[2], 0.0f, 1e-6);
  EXPECT_EQ(x[3], 5.0f);
  std::vector<float> odd(3);
  EXPECT_THROW(stats.normalize(odd, 5.0f), std::invalid_argument);
}

TEST(RunningMeanStd, SaveLoadRoundTrip) {
  RunningMeanStd stats(3);
  Rng rng(3);
  std::vector<float> x(30);
  for (float& v : x) v = rng.normal();
  stats.update(x.data(), 10);

  ArchiveWriter writer;
  stats.save(writer, "obs_rms");
  RunningMeanStd loaded(3);
  loaded.load(ArchiveReader::parse(writer.serialize()), "obs_rms");
  EXPECT_EQ(loaded.count(), stats.count());
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(loaded.mean()[i], stats.mean()[i]);
    EXPECT_EQ(loaded.var()[i], stats.var()[i]);
  }
  // and both keep going identically
  stats.update(x.data(), 3);
  loaded.update(x.data(), 3);
  EXPECT_EQ(loaded.var()[2], stats.var()[2]);

  RunningMeanStd other(4);
  EXPECT_THROW(other.load(ArchiveReader::from(writer), "obs_rms"), ArchiveError);
}

}  // namespace
}  // namespace xplore
