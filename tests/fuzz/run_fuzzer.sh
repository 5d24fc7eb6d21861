#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# One fuzz target for a bounded time, after replaying every regression input it has.
#   run_fuzzer.sh FUZZER FUZZ_SOURCE_DIR TARGET WORK_DIR SECONDS
# FUZZ_SOURCE_DIR/regressions/TARGET/ holds the inputs of crashes found and fixed (each must
# now pass); FUZZ_SOURCE_DIR/corpus/TARGET/ the seeds; WORK_DIR/corpus keeps what earlier
# runs found, so successive runs go deeper. A crash leaves its input in WORK_DIR: fix the
# bug, then add the input to regressions/TARGET/.
set -uo pipefail
fuzzer=$1 src=$2 target=$3 work=$4 seconds=$5
mkdir -p "$work/corpus"
shopt -s nullglob
regressions=("$src/regressions/$target"/*)
if ((${#regressions[@]})); then
  if ! "$fuzzer" "${regressions[@]}" >"$work/regressions.log" 2>&1; then
    cat "$work/regressions.log"
    echo "FAIL: a regression input of fuzz_$target crashes again"
    exit 1
  fi
  echo "replayed ${#regressions[@]} regression inputs of fuzz_$target: all pass"
fi
rm -f "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$work"/oom-*
dict=()
[[ -f $src/$target.dict ]] && dict=(-dict="$src/$target.dict")
"$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "${dict[@]}" \
  -artifact_prefix="$work/" "$work/corpus" "$src/corpus/$target" >"$work/fuzz.log" 2>&1
code=$?
grep -E '^(#[0-9]+\s+DONE|stat::number_of_executed_units|stat::peak_rss_mb|Done )' "$work/fuzz.log"
if ((code != 0)); then
  grep -v -E '^#[0-9]+\s+(NEW|REDUCE|pulse)' "$work/fuzz.log" | tail -n 60
  echo "FAIL: fuzz_$target found a crash (exit $code); its input: $(ls "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$work"/oom-* 2>/dev/null)"
  exit 1
fi
echo "fuzz_$target: ${seconds}s, no crash; corpus $(find "$work/corpus" -type f | wc -l) inputs"
