#!/bin/bash
# tdes-eval stats end to end: a good run writes JSON and Markdown; every bad input exits 2 with
# exactly one line on stderr naming the file, line and problem.
# usage: stats_test.sh <build_dir> <source_dir>
set -u
build=$1
src=$2
bin=$build/tdes-eval
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0

# expect_usage NAME EXPECTED_SUBSTRING ARGS...
expect_usage() {
  local name=$1 want=$2
  shift 2
  "$bin" stats "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  local lines
  lines=$(wc -l <"$tmp/err")
  if [[ $rc -ne 2 || $lines -ne 1 ]] || ! grep -qF -- "$want" "$tmp/err"; then
    echo "FAIL $name: rc $rc, $lines stderr lines, wanted '$want':"
    cat "$tmp/err"
    fail=1
  fi
}

bad() {  # bad NAME EXPECTED CSV_TEXT
  printf '%b' "$3" >"$tmp/$1.csv"
  expect_usage "$1" "$2" --results "$tmp/$1.csv" --reps 10
}

h='task,method,seed,success_rate\n'
bad missing_column "$tmp/missing_column.csv:1: missing column 'success_rate'" \
  'task,method,seed\nreach,ppo,0\n'
bad not_numeric "$tmp/not_numeric.csv:3: success_rate 'high' is not a number" \
  "${h}reach,ppo,0,0.5\nreach,ppo,1,high\n"
bad out_of_range "$tmp/out_of_range.csv:2: success_rate 1.01 is outside [0, 1]" \
  "${h}reach,ppo,0,1.01\n"
bad duplicate "$tmp/duplicate.csv:3: duplicate row for task 'reach', method 'ppo', seed 0" \
  "${h}reach,ppo,0,0.5\nreach,ppo,0,0.6\n"
bad missing_method "$tmp/missing_method.csv:4: task 'lift' (first row here) has no rows for method 'tdes'" \
  "${h}reach,ppo,0,0.5\nreach,tdes,0,0.6\nlift,ppo,0,0.5\n"
bad ragged "$tmp/ragged.csv:2: 3 fields, expected 4" "${h}reach,ppo,0\n"
expect_usage unreadable "cannot read results file '$tmp/none.csv'" --results "$tmp/none.csv"
expect_usage no_results "--results" --reps 10
expect_usage bad_baseline "--baseline 'sac' is not a method" \
  --results "$src/tests/data/stats/fixture.csv" --baseline sac --reps 10
expect_usage bad_reps "--reps must be in [1, 10000000], got 0" \
  --results "$src/tests/data/stats/fixture.csv" --reps 0
expect_usage unwritable "cannot write $tmp/no/dir/s.json" \
  --results "$src/tests/data/stats/fixture.csv" --reps 10 --json "$tmp/no/dir/s.json"

# a good run: exit 0, both files, the design's keys, the tables on stdout
if ! "$bin" --log-level warn stats --results "$src/tests/data/stats/fixture.csv" --baseline ppo \
    --reps 2000 --seed 5 --json "$tmp/s.json" --markdown "$tmp/s.md" >"$tmp/stdout" 2>"$tmp/err"; then
  echo "FAIL good run:"; cat "$tmp/err"; fail=1
fi
for key in per_task aggregate probability_of_improvement performance_profile reps seed confidence; do
  grep -q "\"$key\"" "$tmp/s.json" || { echo "FAIL json lacks $key"; fail=1; }
done
grep -qF '| Method | IQM (95% CI) | Mean (95% CI) | P(Improvement vs ppo) |' "$tmp/s.md" ||
  { echo "FAIL markdown lacks the aggregate table"; fail=1; }
cmp -s "$tmp/s.md" "$tmp/stdout" || { echo "FAIL stdout differs from --markdown"; fail=1; }
# reproducible: the same seed gives the same file
"$bin" --log-level warn stats --results "$src/tests/data/stats/fixture.csv" --baseline ppo \
  --reps 2000 --seed 5 --json "$tmp/s2.json" >/dev/null
cmp -s "$tmp/s.json" "$tmp/s2.json" || { echo "FAIL same seed, different JSON"; fail=1; }

# a byte-order mark at the head of the file is not part of the first column name
printf '\xef\xbb\xbftask,method,seed,success_rate\nreach,ppo,0,0.5\nreach,ppo,1,0.7\n' > "$tmp/bom.csv"
"$bin" --log-level warn stats --results "$tmp/bom.csv" --reps 10 >"$tmp/out" 2>"$tmp/err" ||
  { echo "FAIL a CSV with a byte-order mark:"; cat "$tmp/err"; fail=1; }
# a cell with a single run is computed but warned about
printf 'task,method,seed,success_rate\nreach,ppo,0,0.5\nreach,tdes,0,0.7\nreach,tdes,1,0.9\n' > "$tmp/one.csv"
"$bin" stats --results "$tmp/one.csv" --reps 10 >"$tmp/out" 2>"$tmp/err" ||
  { echo "FAIL single-run cell exit"; fail=1; }
grep -q "ppo on reach has a single run" "$tmp/out" ||
  { echo "FAIL no single-run warning:"; cat "$tmp/out"; fail=1; }
grep -q "tdes on reach has a single run" "$tmp/out" && { echo "FAIL warned about a two-run cell"; fail=1; }
# a folder or a device given as the results file
expect_usage folder "is a folder, expected a results file" --results "$tmp"
expect_usage device "is not a regular file" --results /dev/zero

[[ $fail -eq 0 ]] && echo "stats CLI: all checks passed"
exit $fail
