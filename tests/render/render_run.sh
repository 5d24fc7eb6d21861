#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# `xplore render` end to end on a headless machine: a short HalfCheetah run, then its
# final policy drawn offscreen (EGL) to .mp4, .gif and a .png strip. ffprobe (an
# independent decoder) checks each file's frames and size; the rendered episode's return
# must equal the run's final evaluation return (same policy, same episode seed).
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

"$xplore" render "$run_dir" -o "$work/start.gif" --size 96x72 --steps 20 --fps 10 >/dev/null
[[ $(probe "$work/start.gif") == "gif,96,72,21" ]] || fail "gif: $(probe "$work/start.gif")"

"$xplore" render "$run_dir" -o "$work/strip.png" --size 96x72 --steps 40 --frames 5 >/dev/null
[[ $(probe "$work/strip.png") == "png,480,72,1" ]] || fail "png strip: $(probe "$work/strip.png")"
echo "mp4, gif and png strip decode with the expected frames and sizes"

# refusals: a bad extension and a bad size are usage errors; a policy that does not exist
# names the ones that do; nothing half-written is left behind
set +e
"$xplore" render "$run_dir" -o "$work/x.avi" 2>"$work/err1.txt"; code1=$?
"$xplore" render "$run_dir" -o "$work/x.gif" --size 10x10 2>"$work/err2.txt"; code2=$?
"$xplore" render "$run_dir" -o "$work/x.gif" --policy qx 2>"$work/err3.txt"; code3=$?
set -e
[[ $code1 == 2 ]] && grep -q "expected .mp4, .gif or .png" "$work/err1.txt" || fail "avi: exit $code1: $(cat "$work/err1.txt")"
[[ $code2 == 2 ]] && grep -q -- "--size: expects WIDTHxHEIGHT" "$work/err2.txt" || fail "size: exit $code2: $(cat "$work/err2.txt")"
[[ $code3 == 1 ]] && grep -q "this run has: learner, random" "$work/err3.txt" || fail "policy: exit $code3: $(cat "$work/err3.txt")"
[[ ! -e $work/x.gif && ! -e $work/x.gif.partial.gif ]] || fail "a refused render left a file"
echo "refusals: exit codes 2, 2, 1 with clear messages"
