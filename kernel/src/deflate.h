// SPDX-License-Identifier: MIT
// A small DEFLATE encoder (RFC 1951, fixed Huffman codes, greedy LZ77) and the zlib
// wrapper (RFC 1950) that PNG needs; written so Xplore writes images with no library.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace xplore::kernel {

// A zlib stream (header, one fixed-Huffman DEFLATE block, Adler-32) holding `data`.
std::vector<std::uint8_t> zlib_compress(std::span<const std::uint8_t> data);

// Adler-32 of `data` (RFC 1950).
std::uint32_t adler32(std::span<const std::uint8_t> data);

}  // namespace xplore::kernel
