#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs every nn_bench workload once or twice (a minimal time) at 1, 2 and 3 threads under
# every instruction set this CPU supports, so a sanitizer build sees every kernel, every
# thread count and every path through the pool. Fails if any run fails or a workload is
# missing from its output. A command after NN_BENCH runs it (Valgrind: issue 17, item 1):
#   every_workload.sh NN_BENCH
#   every_workload.sh NN_BENCH valgrind --error-exitcode=99 --track-origins=yes \
#     --suppressions=tests/bench/valgrind.supp     (glibc's loader, not ours: see there)
set -euo pipefail
bench=$1
shift
runner=("$@")
flags=$(grep -m1 '^flags' /proc/cpuinfo)
isas=(baseline)
[[ $flags == *" avx2 "* && $flags == *" fma "* ]] && isas+=(avx2)
[[ $flags == *" avx512f "* ]] && isas+=(avx512)
workloads=(BM_Gemm BM_PoolHandover BM_MlpTrainStep BM_CemAct BM_CemTargets BM_CemTargetsSmall BM_Td3CemCriticUpdate BM_QXploreIteration BM_EnvStep)
for isa in "${isas[@]}"; do
  status=0
  out=$(XPLORE_ISA=$isa XPLORE_BENCH_THREADS=1,2,3 "${runner[@]}" "$bench" --benchmark_min_time=0.001 2>&1) || status=$?
  # a runner may present a CPU of its own: Valgrind's has no AVX-512 (its VEX decodes none),
  # so nn_bench refuses XPLORE_ISA=avx512 there, which is said, not failed
  if ((status != 0)) && ((${#runner[@]} > 0)) && grep -q "this CPU supports at most" <<<"$out"; then
    echo "nn_bench under XPLORE_ISA=$isa: not run, the CPU ${runner[0]} presents lacks it ($(grep -m1 -o "XPLORE_ISA=$isa: this CPU supports at most [a-z0-9]*" <<<"$out"))"
    continue
  fi
  ((status == 0)) || { echo "$out"; echo "FAIL: nn_bench under XPLORE_ISA=$isa exited $status"; exit 1; }
  for w in "${workloads[@]}"; do
    grep -q "^$w" <<<"$out" || { echo "$out"; echo "FAIL: $w missing under XPLORE_ISA=$isa"; exit 1; }
  done
  for threads in 1 2 3; do
    grep -q "^BM_MlpTrainStep/threads:$threads " <<<"$out" ||
      { echo "$out"; echo "FAIL: no run at $threads threads under XPLORE_ISA=$isa"; exit 1; }
  done
  echo "nn_bench under XPLORE_ISA=$isa: $(grep -c '^BM_' <<<"$out") benchmarks at 1, 2 and 3 threads ran"
done
