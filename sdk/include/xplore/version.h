// SPDX-License-Identifier: MIT
// Versions and the toolchain tag that the plugin handshake compares.
#pragma once

#include <cstdint>

namespace xplore {

// Bumped whenever the layout of PluginDescriptor or any component interface changes.
inline constexpr std::uint32_t kAbiVersion = 6;

// The SDK's release; a plugin built against SDK major.minor loads in a kernel with the
// same major and an equal or newer minor.
inline constexpr int kSdkVersionMajor = 0;
inline constexpr int kSdkVersionMinor = 1;
inline constexpr int kSdkVersionPatch = 0;
inline constexpr const char* kSdkVersion = "0.1.0";

#if defined(_GLIBCXX_USE_CXX11_ABI) && _GLIBCXX_USE_CXX11_ABI
#define XPLORE_DUAL_ABI "cxx11"
#else
#define XPLORE_DUAL_ABI "cxx98"
#endif

#if defined(__clang__)
#define XPLORE_COMPILER_FAMILY "clang-itanium"
#elif defined(__GNUC__)
#define XPLORE_COMPILER_FAMILY "gcc-itanium"
#else
#define XPLORE_COMPILER_FAMILY "unknown"
#endif

// What must match between kernel and plugin for C++ objects to cross: the C++ ABI family
// and libstdc++'s dual ABI. GCC and Clang share the Itanium ABI and libstdc++ on Linux,
// so the tag names the ABI, and the family is informational.
inline constexpr const char* kToolchainTag = "itanium/libstdc++/" XPLORE_DUAL_ABI;
inline constexpr const char* kCompilerFamily = XPLORE_COMPILER_FAMILY;

}  // namespace xplore
