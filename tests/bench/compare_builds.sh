#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# This build's nn_bench beside another build's (an older commit, a -march=native build),
# run in turn in one script so both see the same machine state: ROUNDS rounds of the
# network workloads at 1 and 2 threads, medians of 3 repetitions, this build under every
# instruction set the CPU supports, then once under XPLORE_ISA=baseline.
#   tests/bench/compare_builds.sh /path/to/other/build/bin/nn_bench [ROUNDS]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ours=${NN_BENCH:-$here/../../build/bin/nn_bench}
other=${1:?usage: $0 OTHER_NN_BENCH [ROUNDS]}
rounds=${2:-2}
args=(--benchmark_repetitions=3 --benchmark_min_time=0.3 --benchmark_report_aggregates_only=true
  '--benchmark_filter=^BM_(MlpTrainStep|CemAct|CemTargets|Td3CemCriticUpdate|QXploreIteration)/')
flags=$(grep -m1 '^flags' /proc/cpuinfo)
isas=()
[[ $flags == *" avx512f "* ]] && isas+=(avx512)
[[ $flags == *" avx2 "* && $flags == *" fma "* ]] && isas+=(avx2)
show() { grep -E 'median|fma_peak'; }
for ((round = 1; round <= rounds; ++round)); do
  echo "### round $round: other build ($other)"
  "$other" "${args[@]}" 2>&1 | show
  for isa in ${isas[@]+"${isas[@]}"}; do
    echo "### round $round: this build, XPLORE_ISA=$isa"
    XPLORE_ISA=$isa "$ours" "${args[@]}" 2>&1 | show
  done
done
echo "### this build, XPLORE_ISA=baseline"
XPLORE_ISA=baseline "$ours" "${args[@]}" 2>&1 | show
