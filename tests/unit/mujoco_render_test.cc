// SPDX-License-Identifier: MIT
// Offscreen rendering of the MuJoCo tasks (EGL, no display): a frame shows the scene, is
// the same for the same state in any instance, follows the cheetah, and marks a Fetch goal.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "envs/mujoco/fetch.h"
#include "envs/mujoco/half_cheetah.h"

namespace xplore::mujoco {
namespace {

std::string source_model_dir() {
  return (std::filesystem::path(__FILE__).parent_path() / "../../plugins/envs/mujoco/models").lexically_normal();
}

HalfCheetah make_cheetah() {
  HalfCheetah::Config c;
  c.model_dir = source_model_dir();
  return HalfCheetah(c);
}

Fetch make_fetch(FetchTask task) {
  Fetch::Config c;
  c.task = task;
  c.model_dir = source_model_dir();
  return Fetch(c);
}

double brightness_std(const Frame& f) {
  double sum = 0, sum_sq = 0;
  const double n = static_cast<double>(f.rgb.size());
  for (std::uint8_t v : f.rgb) {
    sum += v;
    sum_sq += static_cast<double>(v) * v;
  }
  return std::sqrt(std::max(0.0, sum_sq / n - (sum / n) * (sum / n)));
}

// Pixels that differ between two frames of one size, as a fraction.
double changed_fraction(const Frame& a, const Frame& b) {
  std::size_t changed = 0;
  for (std::size_t p = 0; p < a.rgb.size(); p += 3)
    if (a.rgb[p] != b.rgb[p] || a.rgb[p + 1] != b.rgb[p + 1] || a.rgb[p + 2] != b.rgb[p + 2]) ++changed;
  return static_cast<double>(changed) / static_cast<double>(a.rgb.size() / 3);
}

TEST(MujocoRender, cheetah_frame_has_the_asked_size_and_shows_a_scene) {
  auto env = make_cheetah();
  std::vector<float> obs(HalfCheetah::observation_dim(CheetahTiming::gym));
  env.reset(1, obs);
  Frame f;
  ASSERT_TRUE(env.render(161, 120, f));
  EXPECT_EQ(f.width, 160) << "widths round down to even (H.264 needs it)";
  EXPECT_EQ(f.height, 120);
  ASSERT_EQ(f.rgb.size(), 160u * 120 * 3);
  EXPECT_GT(brightness_std(f), 10.0) << "a blank or flat frame";
}

TEST(MujocoRender, same_state_same_frame_in_another_instance) {
  auto a = make_cheetah();
  auto b = make_cheetah();
  std::vector<float> obs(HalfCheetah::observation_dim(CheetahTiming::gym));
  a.reset(4, obs);
  b.reset(4, obs);
  Frame fa, fb;
  ASSERT_TRUE(a.render(96, 72, fa));
  ASSERT_TRUE(b.render(96, 72, fb));
  EXPECT_EQ(fa.rgb, fb.rgb);
}

TEST(MujocoRender, tracking_camera_sees_the_floor_move_under_a_running_cheetah) {
  auto env = make_cheetah();
  std::vector<float> obs(HalfCheetah::observation_dim(CheetahTiming::gym));
  env.reset(0, obs);
  Frame before, after, bigger;
  ASSERT_TRUE(env.render(128, 96, before));
  // carry the cheetah 0.37 m forward, pose unchanged: the camera follows, the floor slides
  std::vector<double> qpos(env.model()->nq), qvel(env.model()->nv, 0.0);
  for (int i = 0; i < env.model()->nq; ++i) qpos[i] = env.data()->qpos[i];
  qpos[0] += 0.37;
  env.set_state(qpos, qvel);
  ASSERT_TRUE(env.render(128, 96, after));
  EXPECT_GT(changed_fraction(before, after), 0.05) << "the checkered floor should move";
  // a larger frame after a smaller one (the offscreen buffer grows)
  ASSERT_TRUE(env.render(800, 600, bigger));
  EXPECT_EQ(bigger.width, 800);
  EXPECT_GT(brightness_std(bigger), 10.0);
}

TEST(MujocoRender, fetch_goal_is_drawn_as_a_green_marker) {
  for (FetchTask task : {FetchTask::push, FetchTask::slide, FetchTask::pick_and_place}) {
    auto env = make_fetch(task);
    std::vector<float> obs(Fetch::kFlatDim);
    env.reset(2, obs);
    Frame f;
    ASSERT_TRUE(env.render(160, 120, f));
    int green = 0;  // the floor is pale green (much red), the object red
    for (std::size_t p = 0; p < f.rgb.size(); p += 3)
      if (f.rgb[p + 1] > 140 && f.rgb[p] < 90 && f.rgb[p + 2] < 110) ++green;
    EXPECT_GT(green, 3) << Fetch::figures(task).id << ": the goal marker is not in view";
    EXPECT_GT(brightness_std(f), 10.0) << Fetch::figures(task).id;
  }
}

}  // namespace
}  // namespace xplore::mujoco
