#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# A run whose checkpoints cannot fit on the output disk is refused at start, with the
# key, the space needed and the space free, and leaves no run folder. The small disk is
# a 1 MiB tmpfs in a private mount namespace (needs root); elsewhere the test is skipped.
#   disk_space.sh XPLORE MANIFEST WORK_DIR
set -euo pipefail
xplore=$1 manifest=$2 work=$3
rm -rf "$work" && mkdir -p "$work/small"
if ! unshare -m true 2>/dev/null; then
  echo "SKIP: no private mount namespace here (unshare -m needs root)"; exit 77
fi
export xplore manifest work
unshare -m bash -euo pipefail -c '
  mount -t tmpfs -o size=1m tmpfs "$work/small"
  set +e
  "$xplore" run "$manifest" --set run.output="$work/small/runs" --set trainer.checkpoint_every=100 \
    --set trainer.replay_capacity=200000 >"$work/out.txt" 2>&1
  code=$?
  set -e
  cat "$work/out.txt"
  [[ $code == 2 ]] || { echo "FAIL: exit $code, expected 2"; exit 1; }
  grep -q "trainer.checkpoint_every.*checkpoints need up to .* MiB free" "$work/out.txt" ||
    { echo "FAIL: the message does not name the key and the space"; exit 1; }
  [[ ! -e $work/small/runs ]] || { echo "FAIL: a refused run left a folder"; exit 1; }
  # the same run without checkpoints fits (its metrics are a few hundred bytes)
  "$xplore" run "$manifest" --set run.output="$work/small/runs" --set trainer.checkpoint_every=0 \
    --set trainer.replay_capacity=200000 >/dev/null
  echo "refused at start with checkpoints, ran without them"
'
