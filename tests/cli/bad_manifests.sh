#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The bad-manifest corpus (tests/cli/bad_manifests/): `xplore run` on every case must exit
# with status 2, print exactly one `error:` line holding every `# expect:` fragment of the
# case (the first names file:line:column wherever the error has a position), and leave no
# run folder behind.
#   bad_manifests.sh XPLORE CORPUS_DIR WORK_DIR
# A case is CORPUS_DIR/*.toml (inc/ holds the files they include). Its header comments:
#   # expect: TEXT      one or more; fragments the error line must contain, in any order
#   # position: none    the error has no line and column (a missing file, an include cycle,
#                       a whole-file problem, a --set override)
# NAME.args, when there is one, holds the command line's arguments after the manifest, one
# a line ({out} stands for the output folder), instead of the default `--set run.output={out}`.
# The corpus is copied into WORK_DIR, so a run that wrongly started (even with its
# run.output left at the default, relative to the manifest) shows as a changed tree.
set -uo pipefail
xplore=$1 corpus=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cp -r "$corpus" "$work/corpus"
out=$work/out
tree() { (cd "$work" && find . -path ./logs -prune -o -print | sort); }
mkdir -p "$work/logs"
before=$(tree)

cases=0 failed=()
for manifest in "$work"/corpus/*.toml; do
  name=$(basename "$manifest" .toml)
  cases=$((cases + 1))
  expects=() position=yes
  while IFS= read -r line; do
    case $line in
      "# expect: "*) expects+=("${line#\# expect: }") ;;
      "# position: none"*) position=no ;;
    esac
  done < <(grep -a '^# ' "$manifest")
  args=(--set "run.output={out}")
  if [[ -f $work/corpus/$name.args ]]; then
    mapfile -t args <"$work/corpus/$name.args"
  fi
  args=("${args[@]//\{out\}/$out}")
  log=$work/logs/$name.log
  timeout 60 "$xplore" run "$manifest" "${args[@]}" >"$log" 2>&1
  code=$?
  why=()
  ((${#expects[@]} > 0)) || why+=("the case has no '# expect:' line")
  ((code == 2)) || why+=("exit status $code, expected 2")
  errors=$(grep -c '^error:' "$log")
  ((errors == 1)) || why+=("$errors 'error:' lines, expected exactly one")
  error_line=$(grep -m1 '^error:' "$log")
  for e in "${expects[@]}"; do
    [[ $error_line == *"$e"* ]] || why+=("the error does not say: $e")
  done
  if [[ $position == yes ]]; then
    [[ ${expects[0]:-} =~ ^[^\ ]+:[0-9]+:[0-9]+ ]] || why+=("the first '# expect:' must name file:line:column (or mark '# position: none')")
    [[ $error_line =~ \.toml:[0-9]+:[0-9]+:\  ]] || why+=("the error names no file:line:column")
  fi
  [[ ! -e $out ]] || why+=("a run folder was left in run.output: $(find "$out" | head -n 3 | tr '\n' ' ')")
  after=$(tree)
  if [[ $after != "$before" ]]; then
    why+=("files appeared or vanished: $(diff <(echo "$before") <(echo "$after") | grep '^[<>]' | head -n 3 | tr '\n' ' ')")
    # start the next case from a clean copy
    find "$work" -mindepth 1 -maxdepth 1 ! -name logs -exec rm -rf {} +
    cp -r "$corpus" "$work/corpus"
  fi
  rm -rf "$out"
  if ((${#why[@]})); then
    failed+=("$name")
    echo "FAIL $name"
    printf '    %s\n' "${why[@]}"
    sed 's/^/    | /' "$log" | head -n 20
  else
    echo "ok   $name: ${error_line#error: }"
  fi
done
echo
if ((${#failed[@]})); then
  echo "${#failed[@]} of $cases bad manifests were not refused as they should be: ${failed[*]}"
  exit 1
fi
echo "$cases bad manifests: each exits 2 with one error naming what it must, and leaves no run folder"
