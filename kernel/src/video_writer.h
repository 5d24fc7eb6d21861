// SPDX-License-Identifier: MIT
// Writes rendered frames to a video file chosen by its extension: .mp4 (H.264 through an
// ffmpeg process), .gif (giflib) or .png (libpng: a strip of evenly spaced frames, drawn
// sparsely: the caller asks which frames the strip wants before drawing them).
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

  // Whether the frame at `position` (0, 1, 2, ... over every frame the caller could draw)
  // is wanted: every one for .mp4 and .gif; for a strip, only every stride-th, the stride
  // doubling whenever the strip holds more than it needs, so a strip of a long episode
  // draws and keeps a few dozen frames, not thousands.
  bool wants(long position) const;
  // Adds the frame at `position` (increasing from call to call). Every frame must have the
  // first frame's size. A strip also takes its last frame this way, wanted or not.
  void add(const Frame& frame, long position);
  // Writes the file (to a temporary name, then renamed into place) and returns its size.
  std::uintmax_t finish();
  // frames added (drawn)
  int frames() const { return count_; }

 private:
  void start_encoder(const Frame& first);
  std::vector<Frame> strip_picks() const;

  std::filesystem::path file_, partial_;
  Format format_;
  int fps_, strip_frames_;
  int count_ = 0, width_ = 0, height_ = 0;
  std::vector<Frame> kept_;      // gif and png
  std::vector<long> positions_;  // png: the position of each kept frame
  long stride_ = 1;              // png: the positions wanted are its multiples
  std::unique_ptr<Subprocess> encoder_;  // mp4: ffmpeg, fed frames on its standard input
};

}  // namespace xplore::kernel
