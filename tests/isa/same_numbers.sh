#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The same numbers everywhere (issue 18): runs one manifest on every instruction set this
# CPU supports among avx512 and avx2 (XPLORE_ISA), at 1, 2 and 3 threads, and checks that
# every run's metrics.csv equals the first one's (wall-clock columns aside). The baseline
# path (Eigen's kernel, no FMA) has sums of its own: it must match itself at 1 and 3
# threads. With OTHER_XPLORE set, it checks builds instead: that second build of xplore
# (another optimisation level, say) at 2 threads against XPLORE at 1, on the best
# instruction set.
#   same_numbers.sh XPLORE WORK_DIR MANIFEST [--set k=v ...]
set -euo pipefail
xplore=$1 work=$2 manifest=$3
shift 3
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
strip() { cut -d, -f1-4,7- "$1"; }  # drop wall_time_s and steps_per_s

# run NAME XPLORE ISA THREADS: one run, its metrics.csv path on stdout
run() {
  local name=$1 program=$2 isa=$3 threads=$4
  XPLORE_ISA=$isa "$program" run "$manifest" --set run.output="$work/$name" --set run.threads="$threads" \
    --set trainer.progress=false "${extra[@]}" >"$work/$name.log" 2>&1 ||
    { cat "$work/$name.log"; fail "run $name failed"; }
  grep -q "^  isa: $isa " "$(find "$work/$name" -name log.txt)" || fail "run $name did not run on $isa"
  find "$work/$name" -name metrics.csv
}
extra=("$@")
set --

best=$("$xplore" version | sed -n 's/^isa: \([a-z0-9]*\).*best this CPU supports: \([a-z0-9]*\)).*/\2/p')
[[ -n $best ]] || fail "xplore version names no instruction set"
isas=()
[[ $best == avx512 ]] && isas+=(avx512)
[[ $best == avx512 || $best == avx2 ]] && isas+=(avx2)

if [[ -n ${OTHER_XPLORE:-} ]]; then
  reference=$(run reference "$xplore" "$best" 1)
  got=$(run other_build "$OTHER_XPLORE" "$best" 2)
  diff <(strip "$reference") <(strip "$got") >"$work/diff.txt" ||
    { cat "$work/diff.txt"; fail "the other build ($OTHER_XPLORE) differs"; }
  echo "same bits on $best: $OTHER_XPLORE ($("$OTHER_XPLORE" version | sed -n 's/^build: //p')) = $xplore" \
    "($("$xplore" version | sed -n 's/^build: //p'))"
  exit 0
fi

if ((${#isas[@]})); then
  reference=$(run "${isas[0]}_1" "$xplore" "${isas[0]}" 1)
  rows=$(($(wc -l <"$reference") - 1))
  ((rows >= 2)) || fail "the reference run has $rows metrics rows; give it at least 2"
  for isa in "${isas[@]}"; do
    for threads in 1 2 3; do
      [[ $isa == "${isas[0]}" && $threads == 1 ]] && continue
      got=$(run "${isa}_$threads" "$xplore" "$isa" "$threads")
      diff <(strip "$reference") <(strip "$got") >"$work/diff.txt" ||
        { cat "$work/diff.txt"; fail "$isa at $threads threads differs from ${isas[0]} at 1 thread"; }
      echo "same bits: $isa at $threads thread(s) = ${isas[0]} at 1 thread ($rows rows)"
    done
  done
else
  echo "this CPU has neither AVX-512 nor AVX2 + FMA: only the baseline path is checked"
fi

one=$(run baseline_1 "$xplore" baseline 1)
three=$(run baseline_3 "$xplore" baseline 3)
diff <(strip "$one") <(strip "$three") >"$work/diff.txt" ||
  { cat "$work/diff.txt"; fail "the baseline path differs between 1 and 3 threads"; }
echo "same bits: baseline at 3 threads = baseline at 1 thread"
