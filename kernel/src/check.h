// SPDX-License-Identifier: MIT
// `xplore check`: the SDK's conformance suites over loaded components, as a report.
#pragma once

#include <string>
#include <vector>

#include "loader.h"
#include "manifest.h"

namespace xplore::kernel {

// Runs every conformance suite on the component `target` (an id) or on every component
// of the plugin file `target`, with its default parameters and the `overrides` (from
// `--set key=value`; with a file, every component of it takes them). `gtest_args` are
// passed to GoogleTest (e.g. a filter). Returns 0 when every check passed, 1 otherwise.
int run_check(const std::string& target, PluginLoader& loader, const std::vector<std::string>& gtest_args,
              const Section& overrides);

}  // namespace xplore::kernel
