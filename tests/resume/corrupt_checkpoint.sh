#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Damaged checkpoints (issue 9): a run's newest checkpoint cut short, emptied, or with one
# byte flipped. `xplore resume` must name the bad file and why, fall back to the previous
# checkpoint and finish with metrics identical to an uninterrupted run's. With every
# checkpoint damaged it must fail with a clear error and leave the run folder as it was.
#   corrupt_checkpoint.sh XPLORE MANIFEST WORK_DIR [--set k=v ...]
# The run needs trainer.checkpoint_every so that it ends with two checkpoints.
set -euo pipefail
xplore=$1 manifest=$2 work=$3
shift 3
rm -rf "$work" && mkdir -p "$work"
common=(--set trainer.progress=false "$@")

"$xplore" run "$manifest" --set run.output="$work/reference" "${common[@]}" >"$work/reference.log"
reference=$(find "$work/reference" -name metrics.csv)
"$xplore" run "$manifest" --set run.output="$work/run" "${common[@]}" >"$work/run.log"
run_dir=$(dirname "$(find "$work/run" -name metrics.csv)")
mapfile -t checkpoints < <(find "$run_dir/checkpoints" -name '*.ckpt' | sort)
if ((${#checkpoints[@]} != 2)); then
  echo "expected the run to keep two checkpoints, found ${#checkpoints[@]}"; exit 1
fi
previous=$(basename "${checkpoints[0]}") newest=$(basename "${checkpoints[1]}")
echo "checkpoints: $previous (the fallback) and $newest (to be damaged)"

strip() { cut -d, -f1-4,7- "$1"; }  # drop wall_time_s and steps_per_s
fail() { echo "FAIL ($1): $2"; sed 's/^/    | /' "$work/$1.log"; exit 1; }

truncate_half() { truncate -s $(($(stat -c %s "$1") / 2)) "$1"; }
truncate_empty() { : >"$1"; }
flip_byte() {  # one byte in the middle, inverted
  local at=$(($(stat -c %s "$1") / 2)) byte
  byte=$(od -An -tu1 -j "$at" -N1 "$1" | tr -d ' ')
  printf "$(printf '\\%03o' $((255 - byte)))" | dd of="$1" bs=1 seek="$at" conv=notrunc status=none
}

# the newest damaged: a warning that names it and why, a resume from the previous one,
# and the metrics of a run that never stopped
check_fallback() {
  local name=$1 damage=$2 reason=$3
  cp -r "$run_dir" "$work/$name"
  "$damage" "$work/$name/checkpoints/$newest"
  if ! "$xplore" resume "$work/$name" >"$work/$name.log" 2>&1; then fail "$name" "resume failed"; fi
  grep -q "^warning: checkpoint $work/$name/checkpoints/$newest is unreadable (.*$reason.*); trying the previous one" \
    "$work/$name.log" || fail "$name" "no warning naming $newest and '$reason'"
  grep -q "^resume $work/$name from $previous " "$work/$name.log" || fail "$name" "did not resume from $previous"
  diff <(strip "$reference") <(strip "$work/$name/metrics.csv") >"$work/$name.diff" ||
    fail "$name" "metrics.csv differs from the uninterrupted run's: $(head -n 4 "$work/$name.diff")"
  echo "$name: $(grep -m1 '^warning' "$work/$name.log" | sed "s|$work/||")"
  echo "$name: resumed from $previous; metrics.csv identical to the uninterrupted run ($(($(wc -l <"$reference") - 1)) rows)"
}
check_fallback truncated truncate_half "archive truncated: its entries run past the end"
check_fallback emptied truncate_empty "archive truncated: 0 bytes"
check_fallback flipped flip_byte "archive corrupt: checksum mismatch"

# every checkpoint damaged: an error naming the folder, a failing exit, nothing changed
name=all_damaged
cp -r "$run_dir" "$work/$name"
truncate_half "$work/$name/checkpoints/$newest"
flip_byte "$work/$name/checkpoints/$previous"
snapshot() { (cd "$work/$name" && find . -type f -print0 | sort -z | xargs -0 sha256sum); }
before=$(snapshot)
code=0
"$xplore" resume "$work/$name" >"$work/$name.log" 2>&1 || code=$?
((code != 0)) || fail "$name" "resume succeeded with every checkpoint damaged"
grep -q "^warning: checkpoint .*/$newest is unreadable (archive truncated" "$work/$name.log" || fail "$name" "no warning for $newest"
grep -q "^warning: checkpoint .*/$previous is unreadable (archive corrupt: checksum mismatch.*); no older checkpoint is left" \
  "$work/$name.log" || fail "$name" "no warning for $previous"
(($(grep -c '^error: ' "$work/$name.log") == 1)) || fail "$name" "expected exactly one error line"
grep -q "^error: none of the 2 checkpoints in $work/$name/checkpoints can be read" "$work/$name.log" ||
  fail "$name" "the error does not say that no checkpoint can be read"
after=$(snapshot)
[[ $before == "$after" ]] || fail "$name" "the run folder changed: $(diff <(echo "$before") <(echo "$after") | head -n 4)"
echo "$name: exit $code, $(grep '^error: ' "$work/$name.log" | sed "s|$work/||")"
echo "$name: the run folder (metrics.csv, checkpoints, log) is byte for byte as it was"
