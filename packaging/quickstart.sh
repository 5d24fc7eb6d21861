#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The README's main job: set up, build, and run experiments/quickstart.toml (a sweep:
# QXplore and epsilon-greedy, three seeds each, side by side; runs already done are kept
# and reported again - delete experiments/runs/quickstart to start over).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/packaging/build.sh"
exec "${XPLORE_BUILD_DIR:-$root/build}/bin/xplore" sweep "$root/experiments/quickstart.toml" "$@"
