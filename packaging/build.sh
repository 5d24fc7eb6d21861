#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs what is missing (packaging/setup.sh), makes the Python environment .venv
# (packaging/python_env.sh), then configures and builds into build/, and makes the build's
# Python package importable from .venv (`.venv/bin/python -c 'import xplore'`).
# XPLORE_WITHOUT_PYTHON=1 builds without the Python side (no PyPI needed: no Python package, no
# gymnasium plugin, none of their tests); XPLORE_UNIT_TESTS=ON or OFF sets the CMake option
# of that name (packaging/test.sh's). Safe to run again: only what changed is rebuilt.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/packaging/setup.sh"
build=${XPLORE_BUILD_DIR:-$root/build}
if [[ ${XPLORE_WITHOUT_PYTHON:-0} == 1 ]]; then
  python_args=(-DXPLORE_PYTHON=OFF)
else
  python=$("$root/packaging/python_env.sh")
  python_args=(-DXPLORE_PYTHON=ON -DPython_EXECUTABLE="$python")
fi
config_args=("${python_args[@]}")
[[ -n ${XPLORE_UNIT_TESTS:-} ]] && config_args+=(-DXPLORE_UNIT_TESTS="$XPLORE_UNIT_TESTS")
if [[ ! -f $build/build.ninja ]]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "${config_args[@]}" >/dev/null
else
  # configured before: again only where it was with another setting
  for arg in "${config_args[@]}"; do
    grep -qx "${arg#-D}" <(sed 's/:[A-Z]*=/=/' "$build/CMakeCache.txt") || { cmake "$build" "${config_args[@]}" >/dev/null; break; }
  done
fi
cmake --build "$build" -j "$(nproc)"
# the build's package, on the venv's path (an editable install of the build tree)
if [[ -n ${python:-} && -d $build/python/xplore ]]; then
  site=$("$python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
  echo "$build/python" >"$site/xplore-build.pth"
fi
