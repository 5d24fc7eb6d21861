// SPDX-License-Identifier: MIT
// Writing RGB frames as PNG images (libpng) and animated GIFs (giflib).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "xplore/env.h"

namespace xplore::kernel {

// The bytes of an 8-bit RGB PNG of one frame.
std::vector<std::uint8_t> encode_png(const Frame& frame);

// The bytes of a looping GIF89a animation, `centiseconds` per frame, colours mapped to a
// fixed 6x7x6 cube (252 colours). Every frame must have the first frame's size.
std::vector<std::uint8_t> encode_gif(std::span<const Frame> frames, int centiseconds);

// The index in encode_gif's palette of a colour, and that palette entry's colour.
std::uint8_t gif_palette_index(std::uint8_t r, std::uint8_t g, std::uint8_t b);
std::array<std::uint8_t, 3> gif_palette_colour(std::uint8_t index);

// The frames side by side in one frame, in order (a strip; VideoWriter picks them).
Frame tile_strip(std::span<const Frame> frames);

}  // namespace xplore::kernel
