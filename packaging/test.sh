#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The README's test command: set up, build, and run the whole test suite with CTest (the
# libFuzzer targets among it, for XPLORE_FUZZ_SECONDS each); then build the unit tests
# under AddressSanitizer and UndefinedBehaviorSanitizer, in build-asan/, and run them there
# (the Release build then keeps only the unit tests that step leaves out); then the thread
# pool, GEMM, layer and training-loop tests under ThreadSanitizer, in build-tsan/.
# Arguments go to the first ctest; a run given any (a chosen subset) skips the sanitizer
# step unless XPLORE_SANITIZE=1, and XPLORE_SANITIZE=0 skips it always.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
sanitize=${XPLORE_SANITIZE:-$(($# == 0))}
# The unit tests build and run once: under the sanitizers when that step runs (all but the
# physics engines' and the learners' learning cases, which the Release build keeps), else
# in the Release build. Built twice they cost 150 CPU-s more (a clean build of 2026-12-24:
# 132 CPU-s building them, 20 running them).
if [[ $sanitize == 1 ]]; then unit=OFF; else unit=ON; fi
XPLORE_UNIT_TESTS=$unit "$root/packaging/build.sh"
jobs=$(nproc)
status=0
(cd "${XPLORE_BUILD_DIR:-$root/build}" && ctest --output-on-failure -j "$jobs" "$@") || status=$?

if [[ $sanitize != 1 ]]; then
  exit "$status"
fi

# The sanitizer build: -O1 keeps Eigen fast enough to test and the build short, and so
# does the unity build every build of the project is (CMakeLists.txt). Built: every unit
# test but the physics engines' (MuJoCo's three and Bullet's cross-engine one: their
# plugins wrap libraries the sanitizers do not instrument, and MuJoCo's alone cost about 2
# CPU-minutes to build here and 20 s to run; the Release build runs them; the Bullet
# plugin is left out, the MuJoCo one stays for nn_bench's HalfCheetah workloads),
# kernel_test (tensorboard, image files), loader_test (the plugin loader over broken
# fixtures) and what they need, which includes xplore and three plugins, so the
# bad-manifest corpus and the damaged-checkpoint test run under the sanitizers too.
# Configured on every run (under a second once configured), so a build-asan/ made with
# other options takes these.
# Four of UBSan's checks are left out, each of them either ASan's work already or needless
# here, and together a large part of this step's build:
# - vptr: that each call through a polymorphic pointer reaches an object of its dynamic
#   type, which matters for downcasts (the project has none: no static_cast or
#   dynamic_cast to a derived component type) and for calls on a destroyed object
#   (AddressSanitizer's use-after-free sees those). It cost GCC 12 more than a third of
#   this step's build (kernel's xplore, one unity file: 90 CPU-s with it, 55 without).
# - object-size and pointer-overflow: an access past an object, and pointer arithmetic
#   that wraps, which AddressSanitizer reports as the out-of-bounds access it leads to.
# - null: a null pointer dereferenced, which AddressSanitizer reports as a SEGV at address
#   0 with the stack, as it does every wild access.
#   The three cost GCC 12 20-30% of a unity file instrumented (the SDK's unity_1: 48.5
#   CPU-s with them, 40.4 without object-size and pointer-overflow; the kernel's unity_0:
#   52.7 and 37.0 without the three; qxplore_test's: 19.2 and 14.5).
# UBSan's other checks stay: signed overflow, shifts, alignment, bounds of arrays,
# enum and bool loads, float-to-int conversions, a missing return, unreachable code.
start=$SECONDS
asan=${XPLORE_ASAN_BUILD_DIR:-$root/build-asan}
flags="-fsanitize=address,undefined -fno-sanitize=vptr,object-size,pointer-overflow,null -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
cmake -S "$root" -B "$asan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_SHARED_LINKER_FLAGS="$flags" \
  -DCMAKE_MODULE_LINKER_FLAGS="$flags" -DXPLORE_EXCLUDE_PLUGINS=bullet -DXPLORE_PYTHON=OFF -DXPLORE_COLD_CODE_OPTIMIZE=-O0 \
  -DXPLORE_COMPARE_WITH="${XPLORE_BUILD_DIR:-$root/build}/bin/xplore" >/dev/null
targets=()
for source in "$root"/tests/unit/*_test.cc; do
  name=$(basename "$source" .cc)
  [[ $name == mujoco_* ]] && continue
  # a unit test of a plugin left out of the build has no target
  ninja -C "$asan" -t query "$name" >/dev/null 2>&1 && targets+=("$name")
done
targets+=(kernel_test loader_test)
# and the plugins of the training runs that go under the sanitizers at 2 threads (issue 17):
# QXplore on TD3-CEM and DDQN on MinAtar
targets+=(qxplore ddqn minatar)
# and nn_bench, whose every workload runs at 1, 2 and 3 threads on every instruction set
# (bench.nn_bench_every_workload_and_isa: issue 17's heap corruption was seen there)
if ninja -C "$asan" -t query nn_bench >/dev/null 2>&1; then
  targets+=(nn_bench)
else
  echo "sanitizers: no nn_bench target (Google Benchmark or the MuJoCo plugin missing): its workloads are not run here"
fi
cmake --build "$asan" -j "$jobs" --target "${targets[@]}"
built=$((SECONDS - start))
# left out of the run: the SIGKILL resume tests (minutes each under ASan: the two that ran
# here, QXplore's and DDQN on MinAtar's, took 366 CPU-s of the step's 873). The training
# runs at 2 threads under ASan and UBSan that issue 17 asks for are the same-numbers checks
# against the Release build below (TD3-CEM, QXplore and DDQN on MinAtar Breakout, each run
# here at 2 threads), and resume.corrupt_checkpoint_falls_back resumes under the sanitizers.
# The same-numbers checks run here only against the Release build: this build's runs of
# TD3-CEM, QXplore and DDQN must be its bits (issue 18: another optimisation level, and the
# sanitizers' instrumentation, change no sum). Also left out: the four unit cases that
# train a learner for hundreds of updates to check what it learnt (150 CPU-s here, under
# 10 in the Release build). They run the same update, act and CEM code as those training
# runs, which the sanitizers see; what they add is the learning, which the Release build
# checks. And the wide-vector check of the Release build's machine code.
learning_cases='Td3Cem\.(CemGreedyActionFindsTheMaximumOfALearntQ|ActorPolicyLearnsTheMaximumOfALearntQ|CriticRegressesToTheRewardWithGammaZero)|Ddqn\.QRegressesToTheRewardWithGammaZero'
skip="^(resume\.(sigkill_then_resume_matches|killed_three_times_.*)|isa\.(same_numbers_(td3_cem|qxplore|ddqn_minatar_breakout)|only_the_kernels_use_wide_vectors)|$learning_cases)\$"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir "$asan" -L '^(unit|kernel|loader|cli|resume|isa|bench)$' -E "$skip" --output-on-failure -j "$jobs" || status=$?
echo "sanitizers: ${#targets[@]} test programs built in ${built} s, run in $((SECONDS - start - built)) s (ASan + UBSan, $asan)"

# The thread sanitizer build (issue 17), in build-tsan/: the thread pool and the GEMM
# (nn_gemm_test's threaded cases: parallel_for, every kernel path at 1-3 threads), the
# layers (nn_mlp_test, on the best and the baseline path, whose threads differ) and the
# kernel's Trainer at 1, 2 and 3 threads (training_loop_test's same-bits cases of
# TD3-CEM + QXplore on HalfCheetah and of DDQN with QXplore and with RND on DeepSea;
# Breakout's conv case, 48 s under TSan, is left to the other steps). Any data race or
# lock-order problem fails the step. About 4 minutes on 2 cores, most of it the build.
start=$SECONDS
tsan=${XPLORE_TSAN_BUILD_DIR:-$root/build-tsan}
flags="-fsanitize=thread -fno-omit-frame-pointer"
cmake -S "$root" -B "$tsan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_SHARED_LINKER_FLAGS="$flags" \
  -DCMAKE_MODULE_LINKER_FLAGS="$flags" -DXPLORE_EXCLUDE_PLUGINS= -DXPLORE_PYTHON=OFF -DXPLORE_COLD_CODE_OPTIMIZE=-O0 >/dev/null
runs=("nn_gemm_test --gtest_filter=Gemm.ResultsAreBitIdenticalAtAnyThreadCount:GemmPaths.*:ParallelFor.*"
      "nn_mlp_test" "nn_mlp_test baseline")
tsan_targets=(nn_gemm_test nn_mlp_test)
if ninja -C "$tsan" -t query training_loop_test >/dev/null 2>&1; then
  tsan_targets+=(training_loop_test)
  runs+=("training_loop_test --gtest_filter=*Bits*qxplore_td3_cem_half_cheetah:*Bits*qxplore_ddqn_deep_sea:*Bits*rnd_ddqn_deep_sea")
fi
cmake --build "$tsan" -j "$jobs" --target "${tsan_targets[@]}"
built=$((SECONDS - start))
# the runs go side by side (one after another they took 26, 5, 15 and 45 s), each into a
# log of its own, read when it fails
pids=() names=() logs=()
for r in "${runs[@]}"; do
  read -r program arg <<<"$r"
  isa="" filter=()
  if [[ $arg == baseline ]]; then isa=baseline; elif [[ -n $arg ]]; then filter=("$arg"); fi
  log=$tsan/$program${isa:+.$isa}.log
  XPLORE_ISA=$isa TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1" "$tsan/bin/$program" --gtest_brief=1 "${filter[@]}" \
    >"$log" 2>&1 &
  pids+=($!) names+=("$program${isa:+ (XPLORE_ISA=$isa)}") logs+=("$log")
done
for i in "${!pids[@]}"; do
  wait "${pids[$i]}" || { status=1; echo "ThreadSanitizer: ${names[$i]} failed (${logs[$i]}):"; tail -n 40 "${logs[$i]}"; }
done
echo "thread sanitizer: ${#runs[@]} runs of ${#tsan_targets[@]} test programs, built in ${built} s, run in $((SECONDS - start - built)) s ($tsan)"
exit "$status"
