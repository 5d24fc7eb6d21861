// SPDX-License-Identifier: MIT
// The PNG and GIF encoders (libpng, giflib), checked against an independent decoder (ffmpeg)
// pixel for pixel, and the video writer's formats and errors.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "image_files.h"
#include "video_writer.h"
#include "xplore/rng.h"

namespace fs = std::filesystem;
using namespace xplore;
using namespace xplore::kernel;

namespace {

// A picture with flat areas, gradients and noise, so every LZ77 and filter path runs.
Frame test_frame(int w, int h, std::uint64_t seed) {
  Frame f{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3)};
  Rng rng(seed);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &f.rgb[(static_cast<std::size_t>(y) * w + x) * 3];
      if (y < h / 3) {
        p[0] = 40, p[1] = 80, p[2] = 120;  // flat sky
      } else if (y < 2 * h / 3) {
        p[0] = static_cast<std::uint8_t>(x * 255 / w), p[1] = static_cast<std::uint8_t>(y), p[2] = 200;
      } else {
        p[0] = static_cast<std::uint8_t>(rng.next_u64()), p[1] = static_cast<std::uint8_t>(rng.next_u64());
        p[2] = static_cast<std::uint8_t>(rng.next_u64());
      }
    }
  return f;
}

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("xplore_image_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// Every frame of an image or video file as raw RGB, decoded by ffmpeg.
std::vector<std::uint8_t> decode_with_ffmpeg(const fs::path& file) {
  const fs::path raw = file.string() + ".rgb";
  const std::string cmd = "ffmpeg -v error -y -i '" + file.string() + "' -f rawvideo -pix_fmt rgb24 '" + raw.string() + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(raw, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool have_ffmpeg() { return std::system("command -v ffmpeg >/dev/null 2>&1") == 0; }

}  // namespace

TEST(Png, decodes_to_the_same_pixels) {
  ASSERT_TRUE(have_ffmpeg()) << "this test decodes with ffmpeg (packaging/setup.sh installs it)";
  const fs::path dir = temp_dir();
  for (auto [w, h] : {std::pair{1, 1}, {37, 23}, {160, 120}}) {
    const Frame f = test_frame(w, h, static_cast<std::uint64_t>(w));
    const fs::path png = dir / ("f" + std::to_string(w) + ".png");
    write(png, encode_png(f));
    EXPECT_EQ(decode_with_ffmpeg(png), f.rgb) << w << "x" << h;
  }
  fs::remove_all(dir);
}

TEST(Gif, decodes_to_the_palette_colours_of_every_frame) {
  ASSERT_TRUE(have_ffmpeg()) << "this test decodes with ffmpeg (packaging/setup.sh installs it)";
  const fs::path dir = temp_dir();
  // big enough (and noisy enough) that the LZW table fills and is cleared several times
  std::vector<Frame> frames = {test_frame(200, 150, 1), test_frame(200, 150, 2), test_frame(200, 150, 3)};
  std::vector<std::uint8_t> expected;
  for (const Frame& f : frames)
    for (std::size_t p = 0; p < f.rgb.size(); p += 3) {
      const auto c = gif_palette_colour(gif_palette_index(f.rgb[p], f.rgb[p + 1], f.rgb[p + 2]));
      expected.insert(expected.end(), c.begin(), c.end());
    }
  const fs::path gif = dir / "v.gif";
  write(gif, encode_gif(frames, 5));
  EXPECT_EQ(decode_with_ffmpeg(gif), expected);
  fs::remove_all(dir);
}

TEST(Gif, palette_is_close_to_every_colour) {
  for (int r = 0; r < 256; r += 5)
    for (int g = 0; g < 256; g += 5)
      for (int b = 0; b < 256; b += 5) {
        const auto c = gif_palette_colour(gif_palette_index(r, g, b));
        EXPECT_LE(std::abs(c[0] - r), 26);
        EXPECT_LE(std::abs(c[1] - g), 22);
        EXPECT_LE(std::abs(c[2] - b), 26);
      }
}

TEST(Strip, tiles_the_frames_side_by_side_in_order) {
  std::vector<Frame> frames;
  for (int k = 0; k < 4; ++k) frames.push_back(Frame{2, 1, std::vector<std::uint8_t>(6, static_cast<std::uint8_t>(3 * k))});
  const Frame s = tile_strip(frames);
  ASSERT_EQ(s.width, 8);
  ASSERT_EQ(s.height, 1);
  EXPECT_EQ(s.rgb[0], 0);
  EXPECT_EQ(s.rgb[6], 3);
  EXPECT_EQ(s.rgb[12], 6);
  EXPECT_EQ(s.rgb[18], 9);
}

TEST(VideoWriter, mp4_has_every_frame) {
  ASSERT_TRUE(have_ffmpeg()) << "this test encodes with ffmpeg (packaging/setup.sh installs it)";
  const fs::path dir = temp_dir();
  VideoWriter v(dir / "v.mp4", 20, 8);
  for (int k = 0; k < 12; ++k) v.add(test_frame(64, 48, static_cast<std::uint64_t>(k)), k);
  EXPECT_GT(v.finish(), 0u);
  EXPECT_EQ(decode_with_ffmpeg(dir / "v.mp4").size(), 12u * 64 * 48 * 3);
  EXPECT_FALSE(fs::exists(dir / "v.mp4.partial.mp4"));
  fs::remove_all(dir);
}

// A strip of 5 from 2001 frames (an evaluation episode of 2000 steps) draws a few dozen
// of them, not 2001, and shows the first, the last and three near the even shares between
TEST(VideoWriter, png_strip_draws_few_frames_and_spaces_them_evenly) {
  ASSERT_TRUE(have_ffmpeg()) << "this test decodes with ffmpeg (packaging/setup.sh installs it)";
  const fs::path dir = temp_dir();
  VideoWriter v(dir / "s.png", 20, 5);
  // frame p is one pixel whose red and green hold p
  auto frame_at = [](long p) {
    Frame f;
    f.width = f.height = 1;
    f.rgb = {static_cast<std::uint8_t>(p % 256), static_cast<std::uint8_t>(p / 256), 0};
    return f;
  };
  const long frames = 2001;
  long drawn = 0, last_drawn = -1;
  for (long p = 0; p < frames; ++p) {
    if (!v.wants(p)) continue;
    v.add(frame_at(p), p);
    ++drawn;
    last_drawn = p;
  }
  if (last_drawn != frames - 1) {
    v.add(frame_at(frames - 1), frames - 1);  // the last state, as render.cc adds it
    ++drawn;
  }
  EXPECT_LT(drawn, 60);
  EXPECT_EQ(v.frames(), drawn);
  EXPECT_GT(v.finish(), 0u);
  const std::vector<std::uint8_t> rgb = decode_with_ffmpeg(dir / "s.png");
  ASSERT_EQ(rgb.size(), 5u * 3);
  for (int k = 0; k < 5; ++k) {
    const long shown = rgb[3 * k] + 256L * rgb[3 * k + 1];
    const long even = k * (frames - 1) / 4;
    EXPECT_LE(std::abs(shown - even), 64) << "strip frame " << k << " shows frame " << shown << ", not near " << even;
    if (k == 0 || k == 4) {
      EXPECT_EQ(shown, even) << "the strip starts on the first frame and ends on the last";
    }
  }
  fs::remove_all(dir);
}

TEST(VideoWriter, refuses_unknown_formats_and_mismatched_frames) {
  EXPECT_THROW(VideoWriter::format_of("out.avi"), std::invalid_argument);
  const fs::path dir = temp_dir();
  VideoWriter v(dir / "v.gif", 20, 8);
  v.add(test_frame(16, 16, 1), 0);
  EXPECT_THROW(v.add(test_frame(18, 16, 1), 1), std::invalid_argument);
  fs::remove_all(dir);
}
