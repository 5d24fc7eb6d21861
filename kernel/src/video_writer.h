// SPDX-License-Identifier: MIT
// Writes rendered frames to a video file chosen by its extension: .mp4 (H.264 through an
// ffmpeg process), .gif (our encoder) or .png (a strip of evenly spaced frames).
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "subprocess.h"
#include "xplore/env.h"

namespace xplore::kernel {

class VideoWriter {
 public:
  enum class Format { mp4, gif, png_strip };

  // The format of a file name; throws std::invalid_argument naming the extensions known.
  static Format format_of(const std::filesystem::path& file);

  // Nothing is written until finish(); an .mp4 needs ffmpeg on PATH (checked here).
  VideoWriter(std::filesystem::path file, int fps, int strip_frames);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Every frame must have the first frame's size.
  void add(const Frame& frame);
  // Writes the file (to a temporary name, then renamed into place) and returns its size.
  std::uintmax_t finish();
  int frames() const { return count_; }

 private:
  void start_encoder(const Frame& first);

  std::filesystem::path file_, partial_;
  Format format_;
  int fps_, strip_frames_;
  int count_ = 0, width_ = 0, height_ = 0;
  std::vector<Frame> kept_;      // gif and png
  std::unique_ptr<Subprocess> encoder_;  // mp4: ffmpeg, fed frames on its standard input
};

}  // namespace xplore::kernel
