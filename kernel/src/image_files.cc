// SPDX-License-Identifier: MIT
// PNG: signature, IHDR, one IDAT of the zlib stream, IEND, each chunk with its CRC-32.
// GIF: logical screen, global colour table, NETSCAPE2.0 loop, then per frame a graphic
// control extension and an LZW-coded image (variable code size 9..12, clear on a full table).
#include "image_files.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "deflate.h"
#include "xplore/archive.h"

namespace xplore::kernel {
namespace {

void put_u32_be(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<std::uint8_t>(v >> shift));
}

void put_u16_le(std::vector<std::uint8_t>& out, int v) {
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
  out.push_back(static_cast<std::uint8_t>((v >> 8) & 0xFF));
}

void put_chunk(std::vector<std::uint8_t>& out, const char* type, std::span<const std::uint8_t> data) {
  put_u32_be(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  put_u32_be(out, crc32(std::span<const std::uint8_t>(out).subspan(start)));
}

void check_frame(const Frame& f) {
  if (f.width <= 0 || f.height <= 0 || f.rgb.size() != static_cast<std::size_t>(f.width) * f.height * 3)
    throw std::invalid_argument("frame of " + std::to_string(f.width) + "x" + std::to_string(f.height) + " with " +
                                std::to_string(f.rgb.size()) + " bytes");
}

// Rows with a filter byte each: the filter whose output has the smallest sum of magnitudes.
std::vector<std::uint8_t> filtered_rows(const Frame& f) {
  const std::size_t row = static_cast<std::size_t>(f.width) * 3;
  std::vector<std::uint8_t> out;
  out.reserve((row + 1) * f.height);
  std::array<std::vector<std::uint8_t>, 3> trial;
  for (auto& t : trial) t.resize(row);
  for (int y = 0; y < f.height; ++y) {
    const std::uint8_t* cur = &f.rgb[y * row];
    const std::uint8_t* up = y > 0 ? &f.rgb[(y - 1) * row] : nullptr;
    std::array<long, 3> cost{};
    for (std::size_t x = 0; x < row; ++x) {
      trial[0][x] = cur[x];
      trial[1][x] = static_cast<std::uint8_t>(cur[x] - (x >= 3 ? cur[x - 3] : 0));
      trial[2][x] = static_cast<std::uint8_t>(cur[x] - (up ? up[x] : 0));
      for (int k = 0; k < 3; ++k) cost[k] += std::abs(static_cast<int>(static_cast<std::int8_t>(trial[k][x])));
    }
    const int best = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());
    out.push_back(static_cast<std::uint8_t>(best));  // 0 None, 1 Sub, 2 Up
    out.insert(out.end(), trial[best].begin(), trial[best].end());
  }
  return out;
}

// LZW codes, least significant bit first, packed into GIF's sub-blocks of at most 255 bytes.
class GifCodeWriter {
 public:
  explicit GifCodeWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  void put(int code, int size) {
    acc_ |= static_cast<std::uint32_t>(code) << used_;
    used_ += size;
    while (used_ >= 8) {
      byte(static_cast<std::uint8_t>(acc_));
      acc_ >>= 8;
      used_ -= 8;
    }
  }
  void finish() {
    if (used_ > 0) byte(static_cast<std::uint8_t>(acc_));
    if (!block_.empty()) flush_block();
    out_.push_back(0);  // block terminator
  }

 private:
  void byte(std::uint8_t b) {
    block_.push_back(b);
    if (block_.size() == 255) flush_block();
  }
  void flush_block() {
    out_.push_back(static_cast<std::uint8_t>(block_.size()));
    out_.insert(out_.end(), block_.begin(), block_.end());
    block_.clear();
  }
  std::vector<std::uint8_t>& out_;
  std::vector<std::uint8_t> block_;
  std::uint32_t acc_ = 0;
  int used_ = 0;
};

void lzw_encode(std::span<const std::uint8_t> pixels, std::vector<std::uint8_t>& out) {
  constexpr int kClear = 256, kEnd = 257, kMaxCodes = 4096;
  out.push_back(8);  // minimum code size
  GifCodeWriter w(out);
  std::vector<std::int16_t> next_code(kMaxCodes * 256, -1);  // (prefix code, byte) -> code
  int size = 9, next = 258;
  w.put(kClear, size);
  int prefix = pixels[0];
  for (std::size_t i = 1; i < pixels.size(); ++i) {
    const std::size_t key = static_cast<std::size_t>(prefix) * 256 + pixels[i];
    if (next_code[key] >= 0) {
      prefix = next_code[key];
      continue;
    }
    w.put(prefix, size);
    next_code[key] = static_cast<std::int16_t>(next++);
    if (next > (1 << size) && size < 12) ++size;
    if (next == kMaxCodes) {  // table full: start again
      w.put(kClear, size);
      std::fill(next_code.begin(), next_code.end(), -1);
      size = 9;
      next = 258;
    }
    prefix = pixels[i];
  }
  w.put(prefix, size);
  w.put(kEnd, size);
  w.finish();
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Frame& frame) {
  check_frame(frame);
  std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<std::uint8_t> header;
  put_u32_be(header, static_cast<std::uint32_t>(frame.width));
  put_u32_be(header, static_cast<std::uint32_t>(frame.height));
  header.insert(header.end(), {8, 2, 0, 0, 0});  // 8 bits, RGB, deflate, adaptive filters, no interlace
  put_chunk(out, "IHDR", header);
  put_chunk(out, "IDAT", zlib_compress(filtered_rows(frame)));
  put_chunk(out, "IEND", {});
  return out;
}

std::uint8_t gif_palette_index(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  const int ri = (r * 5 + 127) / 255, gi = (g * 6 + 127) / 255, bi = (b * 5 + 127) / 255;
  return static_cast<std::uint8_t>(ri * 42 + gi * 6 + bi);
}

std::array<std::uint8_t, 3> gif_palette_colour(std::uint8_t index) {
  if (index >= 252) return {0, 0, 0};
  const int ri = index / 42, gi = (index / 6) % 7, bi = index % 6;
  return {static_cast<std::uint8_t>(ri * 255 / 5), static_cast<std::uint8_t>(gi * 255 / 6),
          static_cast<std::uint8_t>(bi * 255 / 5)};
}

std::vector<std::uint8_t> encode_gif(std::span<const Frame> frames, int centiseconds) {
  if (frames.empty()) throw std::invalid_argument("a GIF needs at least one frame");
  const int w = frames[0].width, h = frames[0].height;
  if (w > 65535 || h > 65535) throw std::invalid_argument("a GIF is at most 65535 pixels a side");
  std::vector<std::uint8_t> out = {'G', 'I', 'F', '8', '9', 'a'};
  put_u16_le(out, w);
  put_u16_le(out, h);
  out.insert(out.end(), {0xF7, 0, 0});  // global table of 256 colours (8 bits each), background 0
  for (int i = 0; i < 256; ++i) {
    const auto c = gif_palette_colour(static_cast<std::uint8_t>(i));
    out.insert(out.end(), c.begin(), c.end());
  }
  // loop for ever
  out.insert(out.end(), {0x21, 0xFF, 11, 'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0', 3, 1, 0, 0, 0});
  std::vector<std::uint8_t> indices(static_cast<std::size_t>(w) * h);
  for (const Frame& f : frames) {
    check_frame(f);
    if (f.width != w || f.height != h) throw std::invalid_argument("GIF frames differ in size");
    for (std::size_t p = 0; p < indices.size(); ++p)
      indices[p] = gif_palette_index(f.rgb[3 * p], f.rgb[3 * p + 1], f.rgb[3 * p + 2]);
    out.insert(out.end(), {0x21, 0xF9, 4, 0x04});  // graphic control: leave the frame in place
    put_u16_le(out, centiseconds);
    out.insert(out.end(), {0, 0});
    out.push_back(0x2C);  // image descriptor: the whole screen, no local table
    put_u16_le(out, 0);
    put_u16_le(out, 0);
    put_u16_le(out, w);
    put_u16_le(out, h);
    out.push_back(0);
    lzw_encode(indices, out);
  }
  out.push_back(0x3B);
  return out;
}

Frame tile_strip(std::span<const Frame> frames, int count) {
  if (frames.empty()) throw std::invalid_argument("a strip needs at least one frame");
  count = std::clamp(count, 1, static_cast<int>(frames.size()));
  const Frame& first = frames[0];
  Frame strip;
  strip.width = first.width * count;
  strip.height = first.height;
  strip.rgb.resize(static_cast<std::size_t>(strip.width) * strip.height * 3);
  const std::size_t row = static_cast<std::size_t>(first.width) * 3;
  for (int k = 0; k < count; ++k) {
    const std::size_t pick = count == 1 ? 0 : k * (frames.size() - 1) / (count - 1);
    const Frame& f = frames[pick];
    check_frame(f);
    if (f.width != first.width || f.height != first.height) throw std::invalid_argument("strip frames differ in size");
    for (int y = 0; y < f.height; ++y)
      std::copy_n(&f.rgb[y * row], row, &strip.rgb[(static_cast<std::size_t>(y) * strip.width + k * first.width) * 3]);
  }
  return strip;
}

}  // namespace xplore::kernel
