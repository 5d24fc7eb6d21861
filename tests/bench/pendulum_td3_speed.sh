#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Steps per second of TD3 on Pendulum-v1 at RLtools' benchmark settings
# (experiments/bench/pendulum_td3_rltools.toml: 10,000 steps, batch 100, 64-64 networks,
# one thread, no evaluation), end to end through the kernel and the plugins, against the
# same loop without training (env, explorer and the actor's greedy action, replay adds):
#   tests/bench/pendulum_td3_speed.sh [XPLORE] [REPEATS] [--set k=v ...]
# XPLORE defaults to build/bin/xplore, REPEATS to 5; the overrides go to every run. Each
# figure is the best of the repeats (the least disturbed on a shared machine), then the
# median:
#   wall:    steps / the process's wall time (startup, plugin loading and writing included)
#   cpu:     steps / the process's user + system CPU time
#   in-loop: the trainer's own steps_per_s (its wall clock, from the first step to the last)
# The raw loop runs RAW_STEPS (default 1,000,000) iterations so that it is not all startup;
# ratio = TD3's steps/s / the raw loop's. Not a test: nothing is asserted.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
xplore=${1:-$root/build/bin/xplore}
repeats=${2:-5}
shift $(($# < 2 ? $# : 2))
overrides=("$@")
raw_steps=${RAW_STEPS:-1000000}
manifest=$root/experiments/bench/pendulum_td3_rltools.toml
[ -x "$xplore" ] || { echo "no xplore at $xplore (build it, or pass its path)"; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# one run: prints "STEPS WALL_S CPU_S IN_LOOP_STEPS_PER_S"
run_once() {
  local steps=$1
  shift
  local out=$work/out times
  rm -rf "$out"
  times=$( { TIMEFORMAT='%R %U %S'; time "$xplore" run "$manifest" --set run.output="$out" \
             --set trainer.progress=false --set trainer.total_steps="$steps" "${overrides[@]}" "$@" > "$work/log" 2>&1; } 2>&1 ) \
    || { echo "xplore run failed:" >&2; tail -n 20 "$work/log" >&2; exit 1; }
  local rate
  rate=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "steps_per_s") c = i; next } { r = $c } END { print r }' \
         "$(find "$out" -name metrics.csv | head -n 1)")
  read -r wall user sys <<< "$times"
  echo "$steps $wall $(awk -v u="$user" -v s="$sys" 'BEGIN { print u + s }') $rate"
}

# best and median of a column of "steps wall cpu rate" lines, as steps/s
summarise() {
  local col=$1
  awk -v c="$col" '{ v[NR] = c == 4 ? $4 : $1 / $c } END {
      n = NR; for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (v[j] > v[i]) { t = v[i]; v[i] = v[j]; v[j] = t }
      med = n % 2 ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
      printf "%.0f %.0f\n", v[1], med }'
}

: > "$work/td3"
: > "$work/raw"
for ((k = 0; k < repeats; ++k)); do
  run_once 10000 >> "$work/td3"
  # train_every beyond the budget: no update ever runs (the explorer still acts through the learner)
  run_once "$raw_steps" --set trainer.train_every=1000000 >> "$work/raw"
done

echo "TD3 Pendulum-v1, RLtools settings ($(basename "$manifest")), $repeats runs, best (median) steps/s:"
printf '  %-26s %18s %18s %18s\n' "" wall cpu in-loop
line() {
  local name=$1 file=$2 w c l
  w=$(summarise 2 < "$file"); c=$(summarise 3 < "$file"); l=$(summarise 4 < "$file")
  printf '  %-26s %18s %18s %18s\n' "$name" "${w% *} (${w#* })" "${c% *} (${c#* })" "${l% *} (${l#* })"
}
line "TD3, 10000 steps" "$work/td3"
line "raw loop, $raw_steps steps" "$work/raw"
best() { summarise "$1" < "$2" | cut -d' ' -f1; }
for col in 2:wall 3:cpu 4:in-loop; do
  c=${col%%:*}
  awk -v name="${col#*:}" -v a="$(best "$c" "$work/td3")" -v b="$(best "$c" "$work/raw")" \
    'BEGIN { printf "  ratio TD3 / raw loop (%s): %.4f\n", name, a / b }'
done
