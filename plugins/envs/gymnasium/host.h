// SPDX-License-Identifier: MIT
// The seam between the gymnasium plugin and its host library: the plugin (no Python in
// it) loads the host, which holds every use of Python's C API, only when an env is made,
// after making Python's symbols available (plugin.cc says how).
#pragma once

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "xplore/env.h"
#include "xplore/params.h"

namespace xplore::gymnasium_host {

// What the manifest says, read by the plugin from its schema.
struct Config {
  std::string id;           // a Gymnasium id, for gymnasium.make
  std::string entry_point;  // or "module:Class" (or "module:function"), called with kwargs
  std::string imports;      // modules to import first, comma separated (they register ids)
  std::string python;       // the Python whose environment an embedded interpreter uses
  const Params* kwargs = nullptr;  // keyword arguments for gymnasium.make or the entry point
  int max_episode_steps = 0;       // 0: the env's registered limit
  bool flatten = false;            // wrap a Dict/Tuple observation in FlattenObservation
  std::vector<std::string> measures;  // info keys whose latest values are the episode measures
  std::string name;                // "gymnasium/Env-v0 (Pendulum-v1)", for messages
};

// The non-empty items of a comma-separated list, each without its surrounding spaces
// ("numpy, my_envs" -> numpy, my_envs): the manifest's imports and measures.
inline std::vector<std::string> comma_list(const std::string& text) {
  std::vector<std::string> items;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::size_t first = text.find_first_not_of(' ', start);
    if (first < comma) items.push_back(text.substr(first, text.find_last_not_of(' ', comma - 1) + 1 - first));
    start = comma + 1;
  }
  return items;
}

// Signature of the host's one export, xplore_gymnasium_host_make.
using MakeFunction = Env* (*)(const Config& config, std::string& error);

}  // namespace xplore::gymnasium_host
