#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# `xplore sweep` on this machine, end to end: every combination runs in its own folder;
# failed runs keep their logs; `sweep status` counts states; submitting again skips done
# runs; a sweep killed with SIGKILL leaves an interrupted run that the next submission
# resumes from its checkpoint; `xplore plot` aggregates the sweep folder.
#   sweep_local.sh XPLORE TESTS_DIR WORK_DIR
set -euo pipefail
xplore=$1 here=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

set +e
"$xplore" sweep "$here/tiny_sweep.toml" --output "$work" --jobs 2 >"$work/first.txt" 2>&1
code=$?
set -e
cat "$work/first.txt"
[[ $code == 1 ]] || fail "a sweep with failed runs exits 1, got $code"
done_runs=$(find "$work/tiny" -name metrics.csv | wc -l)
[[ $done_runs == 8 ]] || fail "expected 8 finished runs (2 variants x 2 lr x 2 seeds), found $done_runs"
grep -q "sigma = 0.2" "$work/tiny/gaussian_lr-0.001/seed1/manifest.resolved.toml" || fail "the variant's section was not applied"
grep -q 'noise = "uniform"' "$work/tiny/uniform_lr-0.001/seed2/manifest.resolved.toml" || fail "the variant's key was not applied"
grep -Eq "^lr = (0.0003|3e-04|0.00029999999999999997)$" "$work/tiny/uniform_lr-3e-04/seed1/manifest.resolved.toml" ||
  fail "the grid value was not applied: $(ls "$work/tiny")"
grep -q "hidden" "$work/tiny/logs/broken_lr-0.001_seed1.log" || fail "the failed run's log does not say why"
# the runs start in the file's order (gaussian, uniform, broken), not the keys' (broken first)
[[ $(grep -m1 '^start' "$work/first.txt") == "start   gaussian_lr-0.001"*"seed 1" ]] ||
  fail "the first run to start: $(grep -m1 '^start' "$work/first.txt"), expected gaussian_lr-0.001 seed 1"
"$xplore" sweep status "$work/tiny" >"$work/status.txt"
cat "$work/status.txt"
grep -q "12 runs:  8 done  4 failed" "$work/status.txt" || fail "status counts"
grep -Eq "^  gaussian_lr-0.001 +2/2 " "$work/status.txt" || fail "status table"

# with axes and a grid too, every part in the file's order (order_sweep.toml lists zeta
# before alpha, pendulum before mountain, tau before lr)
order=$("$xplore" sweep status "$here/order_sweep.toml" --output "$work/order" | awk '/0\/1/ { print $1 }' | tr '\n' ' ')
[[ $order == "zeta_pendulum_tau-0.01_lr-0.001 zeta_mountain_tau-0.01_lr-0.001 alpha_pendulum_tau-0.01_lr-0.001 alpha_mountain_tau-0.01_lr-0.001 " ]] ||
  fail "order_sweep's runs in the order: $order"

# --variants picks variants by name (with --seeds, the runs of one variant and seed), in
# a folder of its own here; a name that is not a variant is refused with the ones there are
"$xplore" sweep "$here/tiny_sweep.toml" --output "$work/only" --variants uniform --seeds 2 --jobs 1 >"$work/only.txt" 2>&1 ||
  fail "--variants uniform: $(cat "$work/only.txt")"
[[ $(cd "$work/only/tiny" && find . -name metrics.csv | sort | tr '\n' ' ') == "./uniform_lr-0.001/seed2/metrics.csv ./uniform_lr-3e-04/seed2/metrics.csv " ]] ||
  fail "--variants uniform --seeds 2 ran: $(cd "$work/only/tiny" && find . -name metrics.csv | tr '\n' ' ')"
set +e
"$xplore" sweep "$here/tiny_sweep.toml" --output "$work/only" --variants unifrom >"$work/only_bad.txt" 2>&1
code=$?
set -e
[[ $code == 2 ]] && grep -q "'unifrom' is not one of sweep.variants (did you mean 'uniform'?); it has: gaussian, uniform, broken" "$work/only_bad.txt" ||
  fail "--variants unifrom: exit $code: $(cat "$work/only_bad.txt")"

# again: the done runs are skipped, the failed ones tried again (and fail again)
set +e
"$xplore" sweep "$here/tiny_sweep.toml" --output "$work" --jobs 2 >"$work/second.txt" 2>&1
set -e
grep -q "12 runs, 4 to run" "$work/second.txt" || fail "resubmission: $(head -1 "$work/second.txt")"
[[ $(grep -c "=== broken_lr-0.001 seed 1" "$work/tiny/logs/broken_lr-0.001_seed1.log") == 2 ]] ||
  fail "the log should hold both attempts"

# SIGKILL the whole sweep after the run's first checkpoint; it shows as interrupted and
# the next submission resumes it from that checkpoint
setsid "$xplore" sweep "$here/long_sweep.toml" --output "$work" --jobs 1 >"$work/long1.txt" 2>&1 &
leader=$!
for _ in $(seq 1 1000); do
  compgen -G "$work/long/long/seed3/checkpoints/*.ckpt" >/dev/null && break
  sleep 0.01
done
kill -9 -- -"$leader" 2>/dev/null || fail "the long run finished before it could be killed"
wait "$leader" 2>/dev/null || true
# the sweep is reaped by the wait; its run, a grandchild, may still be exiting (SIGKILL is
# delivered, the process not yet gone) on a loaded machine: allow it five seconds
for _ in $(seq 1 100); do
  grep -q "1 interrupted" <<<"$("$xplore" sweep status "$work/long")" && break
  sleep 0.05
done
grep -q "1 interrupted" <<<"$("$xplore" sweep status "$work/long")" || fail "a killed run should show as interrupted"
"$xplore" sweep "$here/long_sweep.toml" --output "$work" --jobs 1 >"$work/long2.txt" 2>&1 || fail "resume: $(cat "$work/long2.txt")"
grep -q "^resume .* from step-" "$work/long/logs/long_seed3.log" || fail "the interrupted run did not resume from its checkpoint"
grep -q "1 runs:  1 done" <<<"$("$xplore" sweep status "$work/long")" || fail "the resumed run should be done"
rows=$(($(wc -l <"$work/long/long/seed3/metrics.csv") - 1))
[[ $rows == 20 ]] || fail "the resumed run has $rows metrics rows, expected 20"
echo "killed, shown as interrupted, resumed from its checkpoint: 20 metrics rows"

"$xplore" plot "$work/tiny" -o "$work/tiny.png" >/dev/null || fail "plot of the sweep folder"
[[ -s $work/tiny.png && -s $work/tiny.csv ]] || fail "plot files"
echo "sweep folder plotted: $work/tiny.png"
