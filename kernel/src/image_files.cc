// SPDX-License-Identifier: MIT
// PNG through libpng's simplified API (an 8-bit RGB image written to memory); GIF through
// giflib (a global 6x7x6 colour cube, a NETSCAPE2.0 loop, then per frame a graphic
// control extension and the image). The palette mapping is ours: fixed, so every frame
// and every run maps a colour to the same entry.
#include "image_files.h"

#include <gif_lib.h>
#include <png.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <stdexcept>
#include <string>

namespace xplore::kernel {
namespace {

void check_frame(const Frame& f) {
  if (f.width <= 0 || f.height <= 0 || f.rgb.size() != static_cast<std::size_t>(f.width) * f.height * 3)
    throw std::invalid_argument("frame of " + std::to_string(f.width) + "x" + std::to_string(f.height) + " with " +
                                std::to_string(f.rgb.size()) + " bytes");
}

// giflib writes through this, into the vector behind the file's user pointer
int append_to_vector(GifFileType* gif, const GifByteType* bytes, int n) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(gif->UserData);
  out->insert(out->end(), bytes, bytes + n);
  return n;
}

// giflib's error for a call that returned `result`, thrown; the file is closed.
void check_gif(int result, GifFileType* gif, const char* what) {
  if (result == GIF_OK) return;
  const int code = gif->Error;
  int ignored = 0;
  EGifCloseFile(gif, &ignored);
  throw std::runtime_error(std::string("GIF encoding failed at ") + what + ": " + GifErrorString(code));
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Frame& frame) {
  check_frame(frame);
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(frame.width);
  image.height = static_cast<png_uint_32>(frame.height);
  image.format = PNG_FORMAT_RGB;
  // room for the worst case (libpng's bound), then cut to what it wrote
  std::vector<std::uint8_t> out(PNG_IMAGE_PNG_SIZE_MAX(image));
  png_alloc_size_t size = out.size();
  if (!png_image_write_to_memory(&image, out.data(), &size, 0, frame.rgb.data(), 0, nullptr))
    throw std::runtime_error(std::string("PNG encoding failed: ") + image.message);
  out.resize(size);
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
  for (const Frame& f : frames) {
    check_frame(f);
    if (f.width != w || f.height != h) throw std::invalid_argument("GIF frames differ in size");
  }
  std::vector<std::uint8_t> out;
  int error = 0;
  GifFileType* gif = EGifOpen(&out, append_to_vector, &error);
  if (!gif) throw std::runtime_error(std::string("GIF encoding failed: ") + GifErrorString(error));
  EGifSetGifVersion(gif, true);  // GIF89a: frame delays and the loop
  std::array<GifColorType, 256> colours{};
  for (int i = 0; i < 256; ++i) {
    const auto c = gif_palette_colour(static_cast<std::uint8_t>(i));
    colours[static_cast<std::size_t>(i)] = {c[0], c[1], c[2]};
  }
  ColorMapObject* map = GifMakeMapObject(256, colours.data());
  if (!map) {
    EGifCloseFile(gif, &error);
    throw std::runtime_error("GIF encoding failed: no memory for the colour table");
  }
  const int screen = EGifPutScreenDesc(gif, w, h, 8, 0, map);
  GifFreeMapObject(map);  // EGifPutScreenDesc keeps its own copy
  check_gif(screen, gif, "the screen");
  // loop for ever: the NETSCAPE2.0 application extension, loop count 0
  const GifByteType netscape[] = {'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0'};
  const GifByteType loop[] = {1, 0, 0};
  check_gif(EGifPutExtensionLeader(gif, APPLICATION_EXT_FUNC_CODE), gif, "the loop");
  check_gif(EGifPutExtensionBlock(gif, sizeof netscape, netscape), gif, "the loop");
  check_gif(EGifPutExtensionBlock(gif, sizeof loop, loop), gif, "the loop");
  check_gif(EGifPutExtensionTrailer(gif), gif, "the loop");
  GraphicsControlBlock control{};
  control.DisposalMode = DISPOSE_DO_NOT;  // leave the frame in place
  control.DelayTime = centiseconds;
  control.TransparentColor = NO_TRANSPARENT_COLOR;
  GifByteType control_bytes[4];
  const int control_size = static_cast<int>(EGifGCBToExtension(&control, control_bytes));
  std::vector<GifPixelType> indices(static_cast<std::size_t>(w) * h);
  for (const Frame& f : frames) {
    for (std::size_t p = 0; p < indices.size(); ++p)
      indices[p] = gif_palette_index(f.rgb[3 * p], f.rgb[3 * p + 1], f.rgb[3 * p + 2]);
    check_gif(EGifPutExtension(gif, GRAPHICS_EXT_FUNC_CODE, control_size, control_bytes), gif, "a frame's delay");
    check_gif(EGifPutImageDesc(gif, 0, 0, w, h, false, nullptr), gif, "a frame");
    check_gif(EGifPutLine(gif, indices.data(), static_cast<int>(indices.size())), gif, "a frame's pixels");
  }
  if (EGifCloseFile(gif, &error) != GIF_OK) throw std::runtime_error(std::string("GIF encoding failed: ") + GifErrorString(error));
  return out;
}

Frame tile_strip(std::span<const Frame> frames) {
  if (frames.empty()) throw std::invalid_argument("a strip needs at least one frame");
  const Frame& first = frames[0];
  const int count = static_cast<int>(frames.size());
  Frame strip;
  strip.width = first.width * count;
  strip.height = first.height;
  strip.rgb.resize(static_cast<std::size_t>(strip.width) * strip.height * 3);
  const std::size_t row = static_cast<std::size_t>(first.width) * 3;
  for (int k = 0; k < count; ++k) {
    const Frame& f = frames[static_cast<std::size_t>(k)];
    check_frame(f);
    if (f.width != first.width || f.height != first.height) throw std::invalid_argument("strip frames differ in size");
    for (int y = 0; y < f.height; ++y)
      std::copy_n(&f.rgb[y * row], row, &strip.rgb[(static_cast<std::size_t>(y) * strip.width + k * first.width) * 3]);
  }
  return strip;
}

}  // namespace xplore::kernel
