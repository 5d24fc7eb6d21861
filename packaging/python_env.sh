#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Makes the virtual environment the Python package lives in (.venv, or XPLORE_VENV) from
# Debian's /usr/bin/python3, installs packaging/python-requirements.txt into it from PyPI,
# and prints its python. Safe to run again: it installs only when the requirements file
# changed since the last install.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv=${XPLORE_VENV:-$root/.venv}
requirements=$root/packaging/python-requirements.txt
# installed without their dependencies: minatar's list pulls in PyTorch, which only its
# example agents use (the tests compare against its games, which need NumPy alone)
no_deps=(minatar==1.0.15)
if [[ ! -x $venv/bin/python ]]; then
  echo "python: making $venv" >&2
  /usr/bin/python3 -m venv "$venv"
fi
stamp=$venv/.xplore-requirements
if ! cmp -s <(cat "$requirements"; echo "${no_deps[*]}") "$stamp"; then
  echo "python: installing $(grep -cv '^\s*\(#\|$\)' "$requirements") packages from PyPI into $venv" >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$requirements" >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps "${no_deps[@]}" >&2
  { cat "$requirements"; echo "${no_deps[*]}"; } >"$stamp"
fi
echo "$venv/bin/python"
