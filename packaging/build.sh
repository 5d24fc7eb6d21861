#!/usr/bin/env bash
# Installs what is missing (packaging/setup.sh), makes the Python environment .venv
# (packaging/python_env.sh), then configures and builds into build/, and makes the build's
# Python package importable from .venv (`.venv/bin/python -c 'import xplore'`).
# Safe to run again: only what changed is rebuilt.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/packaging/setup.sh"
python=$("$root/packaging/python_env.sh")
build=${XPLORE_BUILD_DIR:-$root/build}
if [[ ! -f $build/build.ninja ]]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE="$python" >/dev/null
elif ! grep -qx "Python_EXECUTABLE:[A-Z]*=$python" "$build/CMakeCache.txt"; then
  cmake "$build" -DPython_EXECUTABLE="$python" >/dev/null
fi
cmake --build "$build" -j "$(nproc)"
# the build's package, on the venv's path (an editable install of the build tree)
site=$("$python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
if [[ -d $build/python/xplore ]]; then
  echo "$build/python" >"$site/xplore-build.pth"
fi
