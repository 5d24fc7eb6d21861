#!/usr/bin/env bash
# The README's main job: set up, build, and run experiments/quickstart.toml.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/packaging/build.sh"
exec "${XPLORE_BUILD_DIR:-$root/build}/bin/xplore" run "$root/experiments/quickstart.toml" --force "$@"
