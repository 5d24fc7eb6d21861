#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Xplore's network workloads (build/bin/nn_bench, Google Benchmark) against the same
# workloads written the natural way in PyTorch (tests/bench/peer/torch_peer.py), at 1 and
# 2 threads, side by side. A manual measurement, not run by CI; needs python3-torch and
# libopenblas0 (tests/bench/peer/README.md).
#
#   tests/bench/compare_pytorch.sh [BUILD_DIR]          (default: build)
#
# Runs nn_bench once (the five benchmarks at threads:1 and threads:2, 5 repetitions of at
# least 1 s, medians), then the peer in each mode (warmed, default, tuned) at 1 and 2
# threads, a fresh process per workload, then prints the table: per call wall milliseconds, and speed-up = PyTorch time /
# Xplore time (> 1: Xplore is faster); then the same with CPU time. A missing nn_bench, or
# a benchmark it lacks, shows as "-".
#
# Environment: XPLORE_BENCH_MIN_TIME (seconds per repetition, 1), XPLORE_BENCH_REPEATS (5),
# XPLORE_BENCH_TIMEOUT (seconds nn_bench may run, 1200), TORCH_PEER_MODES ("warmed default
# tuned"), XPLORE_BENCH_KEEP (a folder to keep the raw JSON in).
set -uo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
build=${1:-build}
bench=$build/bin/nn_bench
python=/usr/bin/python3
min_time=${XPLORE_BENCH_MIN_TIME:-1}
repeats=${XPLORE_BENCH_REPEATS:-5}
modes=${TORCH_PEER_MODES:-warmed default tuned}
bench_timeout=${XPLORE_BENCH_TIMEOUT:-1200}

if [[ -n ${XPLORE_BENCH_KEEP:-} ]]; then
  out=$XPLORE_BENCH_KEEP
  mkdir -p "$out"
else
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
fi

# The environment every run starts from: nothing that the peer's modes set themselves, and
# OpenBLAS left to pick its kernels and cache sizes for this CPU (where OPENBLAS_CORETYPE
# forces Haswell, an AVX-512 machine gets AVX2 kernels and PyTorch half its speed).
clean_env=(env -u OMP_WAIT_POLICY -u OMP_NUM_THREADS -u OPENBLAS_NUM_THREADS -u GLIBC_TUNABLES
           -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE)

if [[ -x $bench ]]; then
  echo "compare: $bench" >&2
  if ! "${clean_env[@]}" timeout "$bench_timeout" "$bench" \
      --benchmark_filter='^BM_(MlpTrainStep|CemAct|CemTargets|Td3CemCriticUpdate|QXploreIteration)/threads:[12]$' \
      --benchmark_min_time="$min_time" --benchmark_repetitions="$repeats" \
      --benchmark_report_aggregates_only=true \
      --benchmark_format=json --benchmark_out="$out/xplore.json" --benchmark_out_format=json \
      >/dev/null; then
    echo "compare: nn_bench failed or ran past ${bench_timeout} s; its column shows the benchmarks it finished" >&2
  fi
else
  echo "compare: $bench not found (build it first); the Xplore column shows \"-\"" >&2
fi

if ! "$python" -c 'import torch' 2>/dev/null; then
  echo "compare: $python cannot import torch (apt-get install python3-torch libopenblas0)" >&2
else
  # one process per workload: glibc's malloc adapts its thresholds to what a process has
  # freed so far, so in one process a workload's figures would depend on the ones before it
  for mode in $modes; do
    for threads in 1 2; do
      echo "compare: torch_peer.py --mode $mode --threads $threads" >&2
      for workload in mlp_train cem_act cem_targets td3_critic_update qxplore_iteration; do
        "${clean_env[@]}" "$python" "$here/peer/torch_peer.py" --json --mode "$mode" --threads "$threads" \
            --workloads "$workload" --min-time "$min_time" --repeats "$repeats" \
            >"$out/torch-$mode-$threads-$workload.json" ||
          echo "compare: the peer failed ($workload, mode $mode, $threads threads)" >&2
      done
    done
  done
fi

"$python" - "$out" "$modes" <<'EOF'
import glob, json, os, sys

out, modes = sys.argv[1], sys.argv[2].split()
WORKLOADS = [("mlp_train", "BM_MlpTrainStep"), ("cem_act", "BM_CemAct"),
             ("cem_targets", "BM_CemTargets"), ("td3_critic_update", "BM_Td3CemCriticUpdate"),
             ("qxplore_iteration", "BM_QXploreIteration")]
UNIT = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}

def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError:
        return None
    except ValueError:
        pass
    # a run cut short leaves its JSON unfinished: keep the benchmark entries it completed
    with open(path) as f:
        text = f.read()
    start = text.find('"benchmarks"')
    if start < 0:
        return None
    pos, entries, decoder = text.find("[", start) + 1, [], json.JSONDecoder()
    while True:
        pos = text.find("{", pos)
        if pos < 0:
            break
        try:
            entry, pos = decoder.raw_decode(text, pos)
        except ValueError:
            break
        entries.append(entry)
    return {"benchmarks": entries}

# nn_bench: the median aggregate of each benchmark if there is one, else its single run
xplore, process_cpu = {}, set()
doc = load(os.path.join(out, "xplore.json")) or {}
for b in doc.get("benchmarks", []):
    name = b.get("run_name", b.get("name", ""))
    median = b.get("run_type") == "aggregate" and b.get("aggregate_name") == "median"
    single = b.get("run_type", "iteration") == "iteration"
    if not (median or (single and name not in xplore)) or b.get("error_occurred"):
        continue
    scale = UNIT.get(b.get("time_unit", "ns"), 1e-9)
    cpu = b["cpu_time"] * scale  # Google Benchmark's: the main thread's CPU time only
    threads = int(name.rsplit(":", 1)[1]) if "/threads:" in name else 1
    if b.get("FLOP", 0) > 0 and b.get("GFLOP/s", 0) > 0:
        # nn_bench's rate is FLOP per (process CPU seconds / threads): recover the whole
        # process's CPU time per iteration, which is what the peer's process_time measures
        cpu = b["FLOP"] * threads / (b["GFLOP/s"] * 1e9)
        process_cpu.add(name)
    xplore[name] = (b["real_time"] * scale, cpu)

torch = {}
for path in glob.glob(os.path.join(out, "torch-*.json")):
    for r in load(path) or []:
        torch[(r["name"], r["mode"], r["threads"])] = (r["s_per_call"], r["cpu_s_per_call"])

def ms(v):
    return "-" if v is None else f"{1e3 * v:.3f}"

def ratio(t, x):
    return "-" if t is None or x is None or x <= 0 else f"{t / x:.2f}x"

for index, kind in ((0, "wall"), (1, "CPU")):
    head = ["workload", "threads", "xplore ms"] + [f"torch {m} ms" for m in modes] + \
           [f"speed-up vs {m}" for m in modes]
    rows = []
    for wl, bm in WORKLOADS:
        for threads in (1, 2):
            x = xplore.get(f"{bm}/threads:{threads}")
            x = None if x is None else x[index]
            ts = [torch.get((wl, m, threads)) for m in modes]
            ts = [None if t is None else t[index] for t in ts]
            rows.append([wl, str(threads), ms(x)] + [ms(t) for t in ts] + [ratio(t, x) for t in ts])
    widths = [max(len(r[i]) for r in rows + [head]) for i in range(len(head))]
    print(f"\n{kind} time per call (speed-up = torch {kind} time / xplore {kind} time)")
    if index == 1 and xplore and len(process_cpu) < len(xplore):
        print("(xplore CPU: Google Benchmark's cpu_time, the main thread only, where nn_bench gave no FLOP and GFLOP/s)")
    for r in [head, ["-" * w for w in widths]] + rows:
        print(" | ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))))
print("\nwarmed: one 512^3 product first, OMP_WAIT_POLICY=PASSIVE at 2 threads; default: neither;"
      "\ntuned: warmed + OPENBLAS_NUM_THREADS=threads + glibc malloc keeping its heap"
      "\n(tests/bench/peer/README.md). CPU time is the whole process's (all threads) on both"
      "\nsides. The polyak update runs every call in PyTorch, every 2nd call in Xplore.")
EOF
