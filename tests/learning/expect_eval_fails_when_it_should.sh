#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The learning checks' judge, tried on broken inputs first: expect_eval.sh must refuse
# (exit 2) a missing or empty metrics.csv, a header without data, a missing column and an
# empty or non-numeric cell; fail (exit 1) a value under the bar; and pass only a real one.
#   expect_eval_fails_when_it_should.sh WORK_DIR
set -uo pipefail
expect=$(dirname "${BASH_SOURCE[0]}")/expect_eval.sh
work=$1
rm -rf "$work" && mkdir -p "$work"
header=step,env_steps,eval_return
failures=0
try() {  # try NAME WANTED_STATUS CONTENT [ARGS...]   (CONTENT "-" means: no file)
  local name=$1 want=$2 content=$3; shift 3
  local file=$work/$name.csv
  [ "$content" = - ] || printf '%b' "$content" >"$file"
  "$expect" --read "$file" "$@" >"$work/$name.out" 2>&1
  local got=$?
  if [ "$got" -eq "$want" ]; then echo "ok   $name: exit $got"
  else echo "FAIL $name: exit $got, wanted $want"; cat "$work/$name.out"; failures=$((failures + 1)); fi
}
try absent          2 -                                         eval_return -200
try empty           2 ''                                        eval_return -200
try header_only     2 "$header\n"                               eval_return -200
try no_column       2 "step,env_steps,train_return\n1,1,5\n"    eval_return -200
try empty_cell      2 "$header\n1000,1000,-150\n2000,2000,\n"   eval_return -200
try nan_cell        2 "$header\n1000,1000,nan\n"                eval_return -200
try below_bar       1 "$header\n1000,1000,-900\n2000,2000,-300\n" eval_return -200
try best_below_bar  1 "$header\n1000,1000,-900\n2000,2000,-300\n" eval_return -200 --best
try last_counts     1 "$header\n1000,1000,-150\n2000,2000,-300\n" eval_return -200
try passes          0 "$header\n1000,1000,-900\n2000,2000,-150.5\n" eval_return -200
try best_passes     0 "$header\n1000,1000,480\n2000,2000,9.5e1\n" eval_return 475 --best
[ "$failures" -eq 0 ] || { echo "$failures case(s) judged wrongly"; exit 1; }
