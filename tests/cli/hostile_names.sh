#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# No name a user or a run folder supplies reaches a shell or a gnuplot command (issue 17):
# figures, data, videos and run labels named with quotes, spaces, $(...), ; and newlines
# are written under exactly those names, and none of the commands hidden in them runs.
# gnuplot, ffmpeg and sbatch are started without a shell; gnuplot's labels are quoted.
#   hostile_names.sh XPLORE MANIFEST WORK_DIR
set -euo pipefail
xplore=$1 manifest=$2 work=$3
rm -rf "$work" && mkdir -p "$work/out"
cd "$work"
fail() { echo "FAIL: $*"; exit 1; }

"$xplore" run "$manifest" --set run.output="$work/runs" --set trainer.checkpoint_every=150 >/dev/null
# a copy of the run whose task and method names carry gnuplot and shell commands
evil="$work/runs/evil/seed3"
mkdir -p "$evil" && cp "$work/runs/tiny/seed3/metrics.csv" "$evil/"
sed -e "s|^id = \"classic/Pendulum-v1\"|id = \"x' ; system('touch $work/PWNED_GNUPLOT') ; print '\"|" \
    -e "s|^id = \"epsilon_greedy-v1\"|id = \"\$(touch $work/PWNED_SHELL)\\\\n'; \`touch $work/PWNED_TICK\`\"|" \
    "$work/runs/tiny/seed3/manifest.resolved.toml" > "$evil/manifest.resolved.toml"
grep -q "PWNED_GNUPLOT" "$evil/manifest.resolved.toml" || fail "the hostile manifest was not written"

# (relative targets: the names hold no '/', so each is one file name in the current folder)
names=("x'; touch PWNED_Q; echo '" "\$(touch PWNED_D)" "semi; touch PWNED_S" "with space" $'new\nline')
for name in "${names[@]}"; do
  "$xplore" plot "$work/runs" -o "$work/out/$name.png" >/dev/null || fail "plot -o '$name.png' failed"
  [[ -s "$work/out/$name.png" && -s "$work/out/$name.csv" ]] || fail "no figure or data named '$name'"
  "$xplore" report "$work/runs" -o "$work/out/report $name" >/dev/null || fail "report -o '$name' failed"
  [[ -s "$work/out/report $name/REPORT.md" ]] || fail "no report under '$name'"
done
grep -q "touch $work/PWNED_GNUPLOT" "$work/out/with space.csv" || fail "the hostile task name is not in the data"

# videos through ffmpeg, of a MinAtar game (it draws itself)
"$xplore" run "$manifest" --set run.output="$work/games" --set env.id=minatar/Breakout-v0 \
  --set 'learner={ id = "ddqn-v1", hidden = 16, conv_filters = 4 }' --set trainer.checkpoint_every=150 >/dev/null
if command -v ffmpeg >/dev/null; then
  for name in "${names[@]}"; do
    "$xplore" render "$work/games/tiny/seed3" -o "$work/out/$name.mp4" --steps 5 >/dev/null || fail "render -o '$name.mp4' failed"
    [[ -s "$work/out/$name.mp4" ]] || fail "no video named '$name.mp4'"
  done
else
  echo "note: no ffmpeg here, the video names are not tried"
fi

# a sweep folder whose name would end a #SBATCH line is refused before anything is
# submitted (sweep names are already letters, digits, '.', '-' and '_')
printf '[sweep]\nname = "s"\nbase = "%s"\nseeds = [1]\n' "$manifest" > "$work/sweep.toml"
set +e
out=$("$xplore" sweep "$work/sweep.toml" --backend slurm --output "$work/"$'a\nb' 2>&1)
code=$?
set -e
[[ $code != 0 ]] || fail "a sweep folder with a newline was submitted: $out"
# refused first, with or without Slurm here (before squeue, which takes 9 s to find no controller)
grep -q "the sweep folder holds a control character" <<<"$out" || fail "the refusal does not say why: $out"

pwned=$(find "$work" /tmp -maxdepth 1 -name 'PWNED*' 2>/dev/null; find "$work" -name 'PWNED*' 2>/dev/null)
[[ -z $pwned ]] || fail "a hidden command ran: $pwned"
echo "ok: ${#names[@]} hostile names written as they are, no command ran"
