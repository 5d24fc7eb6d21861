#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# `xplore render` end to end on a headless machine: a short HalfCheetah run, then its
# final policy drawn offscreen (EGL) to .mp4, .gif and a .png strip. ffprobe (an
# independent decoder) checks each file's frames and size; the rendered episode's return
# must equal the run's final evaluation return (same policy, same episode seed). Then its
# --values CSV, checked against the rewards and the learner's gamma.
#   render_run.sh XPLORE MANIFEST WORK_DIR
set -euo pipefail
xplore=$1 manifest=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

"$xplore" run "$manifest" --set run.output="$work/runs" --set trainer.progress=false >"$work/run.log"
run_dir=$(dirname "$(find "$work/runs" -name metrics.csv)")
eval_return=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "eval_return") c = i } END { printf "%.1f", $c }' "$run_dir/metrics.csv")

probe() {  # file -> "codec,width,height,frames"
  ffprobe -v error -count_frames -select_streams v:0 \
    -show_entries stream=codec_name,width,height,nb_read_frames -of csv=p=0 "$1"
}

# a whole 1000-step episode, every 100th step drawn: 11 frames
"$xplore" render "$run_dir" -o "$work/episode.mp4" --size 160x120 --every 100 >"$work/mp4.log"
cat "$work/mp4.log"
[[ $(probe "$work/episode.mp4") == "h264,160,120,11" ]] || fail "mp4: $(probe "$work/episode.mp4")"
rendered=$(awk '/episode 0/ { print $4 }' "$work/mp4.log")
[[ $rendered == "$eval_return" ]] || fail "rendered return $rendered, final evaluation $eval_return"
echo "rendered return $rendered equals the final evaluation return"
# ... and its episode measures the evaluation's (one evaluation episode: its own x_max)
eval_x_max=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "eval_x_max") c = i } END { printf "%.4g", $c }' "$run_dir/metrics.csv")
rendered_x_max=$(awk '/episode 0/ { for (i = 1; i < NF; i++) if ($i == "x_max") print $(i + 1) }' "$work/mp4.log")
[[ -n $rendered_x_max && $rendered_x_max == "$eval_x_max" ]] || fail "rendered x_max '$rendered_x_max', final evaluation $eval_x_max"
echo "rendered x_max $rendered_x_max equals the final evaluation's"

"$xplore" render "$run_dir" -o "$work/start.gif" --size 96x72 --steps 20 --fps 10 >/dev/null
[[ $(probe "$work/start.gif") == "gif,96,72,21" ]] || fail "gif: $(probe "$work/start.gif")"

"$xplore" render "$run_dir" -o "$work/strip.png" --size 96x72 --steps 40 --frames 5 >/dev/null
[[ $(probe "$work/strip.png") == "png,480,72,1" ]] || fail "png strip: $(probe "$work/strip.png")"
echo "mp4, gif and png strip decode with the expected frames and sizes"

# --values, without drawing: a row a step of the learner's Q of the action played, Q of
# its own greedy action there (the same, as it played them) and the discounted return to
# go, whose recursion (the learner's gamma) and rewards must add up to the episode's return
"$xplore" render "$run_dir" --values "$work/values.csv" >"$work/values.log"
cat "$work/values.log"
gamma=$(awk -F' = ' '/^\[learner\]/ { l = 1 } /^\[/ && !/^\[learner\]/ { l = 0 } l && $1 == "gamma" { print $2 }' "$run_dir/manifest.resolved.toml")
[[ -n $gamma ]] || fail "no learner gamma in the resolved manifest"
[[ $(head -n 1 "$work/values.csv") == "episode,step,reward,return_to_go,q_played,q_greedy" ]] || fail "values header: $(head -n 1 "$work/values.csv")"
awk -F, -v gamma="$gamma" -v ret="$eval_return" '
  NR > 1 { n++; r[n] = $3; g[n] = $4; q[n] = $5; qg[n] = $6; step[n] = $2 }
  END {
    if (n != 1000) { print "rows: " n ", expected 1000 steps"; exit 1 }
    for (i = 1; i <= n; i++) {
      if (step[i] != i - 1) { print "row " i ": step " step[i]; exit 1 }
      if (q[i] != qg[i]) { print "row " i ": q_played " q[i] " != q_greedy " qg[i] " for the learner itself"; exit 1 }
      if (q[i] !~ /^-?[0-9]/) { print "row " i ": q_played " q[i] " not a finite number"; exit 1 }
      want = r[i] + (i < n ? gamma * g[i + 1] : 0)
      if ((g[i] - want) ^ 2 > (1e-6 * (1 + (want < 0 ? -want : want))) ^ 2) { print "row " i ": return_to_go " g[i] ", recursion gives " want; exit 1 }
      sum += r[i]
    }
    if (sprintf("%.1f", sum) != ret) { print "rewards sum to " sum ", the final evaluation return is " ret; exit 1 }
  }' "$work/values.csv" || fail "values.csv"
first_q=$(awk -F, 'NR == 2 { printf "%.4g", $5 }' "$work/values.csv")
grep -q "first step: Q $first_q (its own greedy action $first_q)" "$work/values.log" || fail "summary does not show the first row's Q $first_q"
echo "values.csv: 1000 steps, returns to go by gamma $gamma adding up to the evaluation return, Q at the learner's own actions"

# another policy's actions: Q of those beside Q of the learner's own choice at the same
# states; two episodes, each its own steps from 0 and its own return to go (none carried
# over the boundary)
"$xplore" render "$run_dir" --values "$work/random.csv" --policy random --steps 25 --episodes 2 >/dev/null
awk -F, 'NR > 1 && $5 != $6 { d++ } END { exit !(NR == 51 && d > 0) }' "$work/random.csv" ||
  fail "random policy: expected 50 rows with Q of the random actions apart from Q of the learner's own"
awk -F, 'NR == 26 { last0 = ($1 == 0 && $2 == 24 && $4 == $3) } NR == 27 { first1 = ($1 == 1 && $2 == 0) }
  END { exit !(last0 && first1) }' "$work/random.csv" ||
  fail "episode boundary: rows 25-26 $(sed -n 26,27p "$work/random.csv" | tr '\n' ' ')"
echo "values under --policy random: Q of the actions played and of the learner's own action differ; episodes apart"

# refusals: a bad extension and a bad size are usage errors; a policy that does not exist
# names the ones that do; nothing half-written is left behind
set +e
"$xplore" render "$run_dir" 2>"$work/err0.txt"; code0=$?
"$xplore" render "$run_dir" -o "$work/x.avi" 2>"$work/err1.txt"; code1=$?
"$xplore" render "$run_dir" -o "$work/x.gif" --size 10x10 2>"$work/err2.txt"; code2=$?
"$xplore" render "$run_dir" -o "$work/x.gif" --policy qx 2>"$work/err3.txt"; code3=$?
"$xplore" render "$run_dir" --values "$work/values.csv/q.csv" 2>"$work/err4.txt"; code4=$?
set -e
[[ $code0 == 2 ]] && grep -q "nothing to write: give -o" "$work/err0.txt" || fail "no output: exit $code0: $(cat "$work/err0.txt")"
[[ $code1 == 2 ]] && grep -q "expected .mp4, .gif or .png" "$work/err1.txt" || fail "avi: exit $code1: $(cat "$work/err1.txt")"
[[ $code2 == 2 ]] && grep -q -- "--size: expects WIDTHxHEIGHT" "$work/err2.txt" || fail "size: exit $code2: $(cat "$work/err2.txt")"
[[ $code3 == 1 ]] && grep -q "this run has: learner, random" "$work/err3.txt" || fail "policy: exit $code3: $(cat "$work/err3.txt")"
[[ $code4 == 1 ]] && grep -q -- "--values: cannot write .*values.csv" "$work/err4.txt" || fail "values under a file: exit $code4: $(cat "$work/err4.txt")"
[[ ! -e $work/x.gif && ! -e $work/x.gif.partial.gif ]] || fail "a refused render left a file"
[[ -z $(find "$work" -name '*.partial*') ]] || fail "partial files left: $(find "$work" -name '*.partial*')"
echo "refusals: exit codes 2, 2, 2, 1, 1 with clear messages; no partial file left"
