// SPDX-License-Identifier: MIT
// Where a run came from: the build (commit, flags, matrix kernel) and the machine (CPU,
// cores, host), written at the head of every session of a run's log.txt and printed by
// `xplore version`, so a result can be traced to the code and the hardware that made it.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace xplore::kernel {

// The commit the build came from ("+uncommitted changes" when the tree had edits to
// tracked files; "unknown" outside a git checkout). Defined in the generated build_info.cc.
extern const char* const kBuildCommit;

// (key, value) pairs: version, commit, build, gemm, cpu, cores, host.
std::vector<std::pair<std::string, std::string>> provenance();

// The same as one "key: value" line each.
std::string provenance_text();

}  // namespace xplore::kernel
