// SPDX-License-Identifier: MIT
// Quoting a word for /bin/sh, for the commands the kernel hands to a shell (ffmpeg, sbatch).
#pragma once

#include <string>

namespace xplore::kernel {

// `s` in single quotes, each ' written as '\'' so the shell reads it back unchanged.
inline std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

}  // namespace xplore::kernel
