#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# This build's nn_bench beside another build's (an older commit, a -march=native build),
# run in turn in one script so both see the same machine state: ROUNDS rounds of the
# network workloads at 1 and 2 threads, medians of 3 repetitions, this build under every
# instruction set the CPU supports, then once under XPLORE_ISA=baseline. At the end, a
# table of each workload's fastest round per build (a VM's speed moves between rounds,
# and the fastest is the machine when nothing else took it), with its fraction of the
# FMA peak of that build's instruction set times the threads, from wall time.
#   tests/bench/compare_builds.sh /path/to/other/build/bin/nn_bench [ROUNDS]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ours=${NN_BENCH:-$here/../../build/bin/nn_bench}
other=${1:?usage: $0 OTHER_NN_BENCH [ROUNDS]}
rounds=${2:-2}
args=(--benchmark_repetitions=3 --benchmark_min_time=0.3 --benchmark_report_aggregates_only=true
  '--benchmark_filter=^BM_(MlpTrainStep|CemAct|CemTargets|CemTargetsSmall|Td3CemCriticUpdate|QXploreIteration)/')
flags=$(grep -m1 '^flags' /proc/cpuinfo)
isas=()
[[ $flags == *" avx512f "* ]] && isas+=(avx512)
[[ $flags == *" avx2 "* && $flags == *" fma "* ]] && isas+=(avx2)
log=$(mktemp)
trap 'rm -f "$log" "$log.run"' EXIT
# run LABEL PROGRAM: one nn_bench run, its medians and peak shown and kept under LABEL
run() {
  local label=$1
  shift
  "$@" "${args[@]}" 2>&1 | grep -E 'median|fma_peak' >"$log.run"
  cat "$log.run"
  sed "s/^/$label /" "$log.run" >>"$log"
}
for ((round = 1; round <= rounds; ++round)); do
  echo "### round $round: other build ($other)"
  run other "$other"
  for isa in ${isas[@]+"${isas[@]}"}; do
    echo "### round $round: this build, XPLORE_ISA=$isa"
    XPLORE_ISA=$isa run "$isa" "$ours"
  done
done
echo "### this build, XPLORE_ISA=baseline"
XPLORE_ISA=baseline run baseline "$ours"
echo "### fastest round per build: wall ms, fraction of (peak x threads)"
awk -v builds="other ${isas[*]-} baseline" '
  $2 == "fma_peak:" { if ($3 > peak[$1]) peak[$1] = $3; next }
  {
    split($2, name, "/threads:"); sub(/_median/, "", name[2])
    ms = $3; if ($4 == "us") ms /= 1000
    match($0, /FLOP=[0-9.]+[MG]/); f = substr($0, RSTART + 5, RLENGTH - 6)
    flop[name[1]] = f * (substr($0, RSTART + RLENGTH - 1, 1) == "G" ? 1e9 : 1e6)
    key = $1 SUBSEP name[1] SUBSEP name[2]
    if (!(key in best) || ms < best[key]) best[key] = ms
    if (!(name[1] in seen)) { seen[name[1]] = 1; order[++n] = name[1] }
  }
  END {
    nb = split(builds, build, " ")
    for (i = 1; i <= n; ++i) {
      w = order[i]; line = w
      for (j = 1; j <= nb; ++j) for (t = 1; t <= 2; ++t) {
        b = build[j]; key = b SUBSEP w SUBSEP t
        if (key in best) line = line sprintf("  %s/%s: %.3g ms %.2f", b, t, best[key], flop[w] / (best[key] / 1e3) / 1e9 / (t * peak[b]))
      }
      print line
    }
  }' "$log"
