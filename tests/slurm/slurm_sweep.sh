#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# `xplore sweep --backend slurm` through a real Slurm, end to end: packaging/slurm-local.sh
# starts a single-node Slurm on this machine (munge, slurmctld, slurmd); a 2 variants x 2
# seeds sweep goes in as one job array (held at first: submitting again while its tasks
# wait in the queue sends nothing twice); every array task completes and every run is
# done with its metrics; `xplore plot` aggregates the sweep folder; submitting again
# sends nothing, and after a run is lost and another is left marked running by a dead
# node, only those two; a task cancelled with scancel after its first checkpoint shows
# as interrupted and resumes from that checkpoint when submitted again.
# Skips (77) only where Slurm cannot run here: not root, or no cgroup filesystem; daemons
# that do not start with Xplore's configuration fail the test.
#   slurm_sweep.sh XPLORE SOURCE_DIR WORK_DIR
set -euo pipefail
xplore=$1 src=$2 work=$3
here=$src/tests/slurm
local_slurm=$src/packaging/slurm-local.sh
fail() { echo "FAIL: $*" >&2; exit 1; }
skip() { echo "SKIP: $*"; exit 77; }
[[ $(id -u) -eq 0 ]] || skip "starting slurmctld and slurmd needs root (CI runs the tests as root)"
rm -rf "$work" && mkdir -p "$work"
t0=$SECONDS

# the local Slurm: started here unless it already runs, and then stopped at the end
# unless another run of this test (holding the lock shared) still uses it
mkdir -p /run/lock
exec 9>/run/lock/xplore-slurm-test.lock
flock -s 9
started=false
"$local_slurm" status >/dev/null 2>&1 || started=true
# at the end: this test's jobs leave the queue (a failed check leaves none held), and the
# Slurm it started stops unless another run of the test holds the lock too
cleanup() {
  [[ -s $work/jobs ]] && scancel $(cat "$work/jobs") 2>/dev/null
  if $started && flock -n -x 9; then "$local_slurm" stop >/dev/null 2>&1; fi
  true
}
trap cleanup EXIT
set +e
"$local_slurm" >"$work/slurm-local.txt" 2>&1 9>&- </dev/null
code=$?
set -e
cat "$work/slurm-local.txt"
# 2 (not root) and 3 (no cgroup filesystem, an undescribable machine) are this machine's
# limits; 4 is the daemons Xplore configured failing to start, which is Xplore's fault
((code != 2 && code != 3)) || skip "Slurm cannot run on this machine: $(grep '^slurm-local:' "$work/slurm-local.txt" | tail -n 1)"
((code != 4)) || fail "the Slurm daemons configured by packaging/slurm-local.sh did not start: $(grep '^slurm-local:' "$work/slurm-local.txt" | tail -n 1)"
((code == 0)) || fail "packaging/slurm-local.sh exited $code"
SLURM_CONF=$(sed -n 's/^SLURM_CONF=//p' "$work/slurm-local.txt")
export SLURM_CONF
echo "local Slurm up after $((SECONDS - t0)) s"

sweep=$work/slurm
# submits the sweep; prints the array job's id (none when nothing was submitted)
submit() {
  local name=$1
  shift
  "$xplore" sweep "$here/slurm_sweep.toml" --backend slurm --output "$work" "$@" >"$work/$name.txt" 2>&1 ||
    fail "submission $name: $(cat "$work/$name.txt")"
  sed -n 's/^Submitted batch job \([0-9][0-9]*\).*/\1/p' "$work/$name.txt" | tee -a "$work/jobs"
}
# waits (at most 300 s) until the job has left the queue, then checks that its COUNT
# array tasks completed with exit code 0
wait_job() {
  local job=$1 count=$2 t=$SECONDS
  while [[ -n $(squeue -h -j "$job" 2>/dev/null) ]]; do
    ((SECONDS - t < 300)) || fail "job $job still queued after 300 s: $(squeue -j "$job")"
    sleep 1
  done
  scontrol show job "$job" >"$work/job-$job.txt" 2>&1 || true
  local completed
  completed=$(grep -c "JobState=COMPLETED" "$work/job-$job.txt" || true)
  [[ $completed == "$count" ]] ||
    fail "job $job: $completed of $count array tasks completed: $(grep -E 'JobState|ExitCode' "$work/job-$job.txt")"
  echo "job $job: $count array tasks completed in $((SECONDS - t)) s"
}

# held in the queue (sbatch --hold), its tasks are pending with no status yet: submitting
# again sends nothing twice; released, all four run
job=$(submit first --sbatch --hold)
cat "$work/first.txt"
[[ -n $job ]] || fail "sbatch did not report a job"
grep -q "^#SBATCH --array=0,1,2,3$" "$sweep/slurm/array.sbatch" || fail "array.sbatch: $(cat "$sweep/slurm/array.sbatch")"
[[ $(squeue -h -r -j "$job" -t PENDING | wc -l) == 4 ]] || fail "4 held tasks expected: $(squeue -r -j "$job")"
again=$(submit queued)
[[ -z $again ]] || fail "the queued runs were submitted again as job $again"
grep -q "4 queued" "$work/queued.txt" || fail "resubmission while queued: $(cat "$work/queued.txt")"
scontrol release "$job"
wait_job "$job" 4

"$xplore" sweep status "$sweep" >"$work/status.txt"
cat "$work/status.txt"
grep -q "4 runs:  4 done$" "$work/status.txt" || fail "every run should be done"
for run in gaussian/seed1 gaussian/seed2 uniform/seed1 uniform/seed2; do
  metrics=$sweep/$run/metrics.csv
  [[ -f $metrics ]] || fail "$run has no metrics.csv"
  rows=$(($(wc -l <"$metrics") - 1))
  [[ $rows == 2 ]] || fail "$run has $rows metrics rows, expected 2"
done
grep -q "sigma = 0.2" "$sweep/gaussian/seed1/manifest.resolved.toml" || fail "the variant was not applied"
for index in 0 1 2 3; do [[ -f $sweep/slurm/task-$index.out ]] || fail "no Slurm output for array task $index"; done

"$xplore" plot "$sweep" -o "$work/fig.png" >"$work/plot.txt" 2>&1 || fail "plot: $(cat "$work/plot.txt")"
[[ -s $work/fig.png && -s $work/fig.csv ]] || fail "plot files"
echo "sweep folder plotted: $work/fig.png"

# again: every run is done, so nothing is submitted
job=$(submit second)
[[ -z $job ]] || fail "a sweep whose runs are all done submitted job $job"
grep -q "nothing to submit" "$work/second.txt" || fail "resubmission: $(cat "$work/second.txt")"

# one run lost (its folder and status gone) and one marked running on a node whose task
# is no longer in the queue (killed with its node): only those two go to Slurm
rm -rf "$sweep/uniform/seed2" "$sweep/status/uniform_seed2"
echo "running 4242 node-that-died $(date +%s)" >"$sweep/status/gaussian_seed1"
grep -q "4 runs:  2 done  1 running  1 pending$" <<<"$("$xplore" sweep status "$sweep")" || fail "status: $("$xplore" sweep status "$sweep")"
job=$(submit third)
[[ -n $job ]] || fail "the lost runs were not submitted: $(cat "$work/third.txt")"
grep -q "2 runs to start (1 of them marked running but gone from Slurm's queue" "$work/third.txt" || fail "resubmission: $(cat "$work/third.txt")"
grep -q "^#SBATCH --array=0,3$" "$sweep/slurm/array.sbatch" || fail "array.sbatch: $(grep array "$sweep/slurm/array.sbatch")"
wait_job "$job" 2
grep -q "4 runs:  4 done$" <<<"$("$xplore" sweep status "$sweep")" || fail "every run should be done again"
for log in uniform_seed2:2 gaussian_seed1:2 gaussian_seed2:1 uniform_seed1:1; do
  name=${log%:*} want=${log#*:}
  [[ $(grep -c "^=== " "$sweep/logs/$name.log") == "$want" ]] || fail "$name.log should hold $want attempts"
done

# a task cancelled (scancel) after its run's first checkpoint: the run shows as
# interrupted, and the next submission resumes it from that checkpoint
long=$work/slurm_long
job=$("$xplore" sweep "$here/slurm_long.toml" --backend slurm --output "$work" 2>&1 | tee "$work/long1.txt" |
  sed -n 's/^Submitted batch job \([0-9][0-9]*\).*/\1/p' | tee -a "$work/jobs")
[[ -n $job ]] || fail "long sweep: $(cat "$work/long1.txt")"
t=$SECONDS
until compgen -G "$long/long/seed3/checkpoints/*.ckpt" >/dev/null; do
  ((SECONDS - t < 300)) || fail "no checkpoint after 300 s: $(tail -n 5 "$long/logs/long_seed3.log" 2>&1)"
  sleep 0.1
done
scancel "$job"
t=$SECONDS
while [[ -n $(squeue -h -j "$job" 2>/dev/null) ]]; do
  ((SECONDS - t < 120)) || fail "job $job still queued 120 s after scancel"
  sleep 0.2
done
grep -q "1 runs:  1 interrupted$" <<<"$("$xplore" sweep status "$long")" ||
  fail "the cancelled run should show as interrupted (did it finish first?): $("$xplore" sweep status "$long")"
job=$("$xplore" sweep "$here/slurm_long.toml" --backend slurm --output "$work" 2>&1 | tee "$work/long2.txt" |
  sed -n 's/^Submitted batch job \([0-9][0-9]*\).*/\1/p' | tee -a "$work/jobs")
[[ -n $job ]] || fail "long sweep resubmission: $(cat "$work/long2.txt")"
wait_job "$job" 1
grep -q "^resume .* from step-" "$long/logs/long_seed3.log" || fail "the cancelled run did not resume from its checkpoint"
grep -q "1 runs:  1 done$" <<<"$("$xplore" sweep status "$long")" || fail "the resumed run should be done"
rows=$(($(wc -l <"$long/long/seed3/metrics.csv") - 1))
[[ $rows == 8 ]] || fail "the resumed run has $rows metrics rows, expected 8"
echo "cancelled, shown as interrupted, resumed from its checkpoint through Slurm: 8 metrics rows"
echo "slurm sweep: submitted, completed, plotted, resubmitted only what was missing, in $((SECONDS - t0)) s"
