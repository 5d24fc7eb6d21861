// SPDX-License-Identifier: MIT
// SHA-256 (Nettle), for recording exactly which plugin files a run loaded.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

namespace xplore::kernel {

// The digest of `bytes` as 64 lowercase hex digits.
std::string sha256_hex(std::span<const std::uint8_t> bytes);

// The digest of a file's contents; throws std::runtime_error when it cannot be read.
std::string sha256_hex_of_file(const std::filesystem::path& file);

}  // namespace xplore::kernel
