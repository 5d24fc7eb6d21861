// SPDX-License-Identifier: MIT
// Video output: GIF and PNG strips are encoded through image_files.h (giflib, libpng);
// MP4 frames are piped as raw RGB to `ffmpeg -c:v libx264 -pix_fmt yuv420p`, the form
// every player reads.
#include "video_writer.h"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "image_files.h"

namespace fs = std::filesystem;

namespace xplore::kernel {
namespace {

void write_bytes(const fs::path& file, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

}  // namespace

VideoWriter::Format VideoWriter::format_of(const fs::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".mp4") return Format::mp4;
  if (ext == ".gif") return Format::gif;
  if (ext == ".png") return Format::png_strip;
  throw std::invalid_argument(file.string() + ": unknown video format '" + ext + "' (expected .mp4, .gif or .png)");
}

VideoWriter::VideoWriter(fs::path file, int fps, int strip_frames)
    : file_(std::move(file)), format_(format_of(file_)), fps_(fps), strip_frames_(strip_frames) {
  if (fps_ < 1 || fps_ > 240) throw std::invalid_argument("fps must be in [1, 240], got " + std::to_string(fps_));
  partial_ = file_;
  partial_ += ".partial" + file_.extension().string();
  if (format_ == Format::mp4 && !on_path("ffmpeg"))
    throw std::runtime_error("writing " + file_.string() + " needs ffmpeg on PATH (Debian: ffmpeg); .gif and .png need nothing");
  if (file_.has_parent_path()) fs::create_directories(file_.parent_path());
}

VideoWriter::~VideoWriter() {
  if (encoder_) {
    encoder_->wait();
    std::error_code ec;
    fs::remove(partial_, ec);
  }
}

void VideoWriter::start_encoder(const Frame& first) {
  // the output as an absolute file: URL, so no name (one starting with '-', say) is read
  // as an option; no shell is involved
  const std::vector<std::string> argv = {
      "ffmpeg", "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24",
      "-s", std::to_string(first.width) + "x" + std::to_string(first.height), "-r", std::to_string(fps_),
      "-i", "-", "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4",
      "file:" + fs::absolute(partial_).string()};
  Subprocess::Options options;
  options.pipe_stdin = true;
  encoder_ = std::make_unique<Subprocess>(argv, options);
}

bool VideoWriter::wants(long position) const {
  return format_ != Format::png_strip || position % stride_ == 0;
}

void VideoWriter::add(const Frame& frame, long position) {
  if (count_ == 0) {
    width_ = frame.width;
    height_ = frame.height;
    if (format_ == Format::mp4) start_encoder(frame);
  } else if (frame.width != width_ || frame.height != height_) {
    throw std::invalid_argument("frame " + std::to_string(count_) + " is " + std::to_string(frame.width) + "x" +
                                std::to_string(frame.height) + ", the first was " + std::to_string(width_) + "x" +
                                std::to_string(height_));
  }
  if (format_ == Format::mp4) {
    if (!encoder_->write(frame.rgb.data(), frame.rgb.size()))
      throw std::runtime_error("ffmpeg stopped taking frames for " + file_.string());
  } else {
    kept_.push_back(frame);
  }
  ++count_;
  if (format_ != Format::png_strip) return;
  positions_.push_back(position);
  // more than twice the strip: keep every other wanted one (and the newest, which may be
  // the last), and want half as many
  const std::size_t room = 2 * static_cast<std::size_t>(std::max(strip_frames_, 2));
  if (kept_.size() <= room) return;
  std::size_t to = 0;
  for (std::size_t from = 0; from < kept_.size(); ++from) {
    if (positions_[from] % (2 * stride_) != 0 && from + 1 != kept_.size()) continue;
    // never onto itself: a vector moved onto itself may come out empty
    if (to != from) kept_[to] = std::move(kept_[from]);
    positions_[to++] = positions_[from];
  }
  kept_.resize(to);
  positions_.resize(to);
  stride_ *= 2;
}

std::vector<Frame> VideoWriter::strip_picks() const {
  // for each of the strip's frames, the kept frame nearest its even share of first to last
  const int count = std::clamp(strip_frames_, 1, static_cast<int>(kept_.size()));
  const long last = positions_.back();
  std::vector<Frame> picks;
  std::size_t at = 0;
  for (int k = 0; k < count; ++k) {
    const double target = count == 1 ? 0.0 : static_cast<double>(k) * static_cast<double>(last) / (count - 1);
    while (at + 1 < kept_.size() && std::abs(positions_[at + 1] - target) <= std::abs(positions_[at] - target)) ++at;
    picks.push_back(kept_[at]);
  }
  return picks;
}

std::uintmax_t VideoWriter::finish() {
  if (count_ == 0) throw std::runtime_error("no frames to write to " + file_.string());
  switch (format_) {
    case Format::mp4: {
      const int status = encoder_->wait();
      encoder_.reset();
      if (status != 0) {
        std::error_code ec;
        fs::remove(partial_, ec);
        throw std::runtime_error("ffmpeg failed to encode " + file_.string() + " (exit status " +
                                 std::to_string(status) + ")");
      }
      break;
    }
    case Format::gif: write_bytes(partial_, encode_gif(kept_, std::max(2, (100 + fps_ / 2) / fps_))); break;
    case Format::png_strip: {
      const std::vector<Frame> picks = strip_picks();
      write_bytes(partial_, encode_png(tile_strip(picks)));
      break;
    }
  }
  fs::rename(partial_, file_);
  return fs::file_size(file_);
}

}  // namespace xplore::kernel
