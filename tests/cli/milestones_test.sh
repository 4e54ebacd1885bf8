#!/bin/bash
# scripts/milestones.py on a hand-written metrics.jsonl: the milestone table finds the first
# iteration at each level, --time-split adds up to the run's wall time, and --at reads the curve
# at env-step marks, carrying a value over the iterations that logged none.
# usage: milestones_test.sh <build_dir> <source_dir>
set -u
src=$2
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0

# three iterations of 1M env steps, 10 s each: 6 s physics, 1 s inference, 0.5 s more of
# rollout, 2 s update, then 0.5 s of other work; the second and third also evaluate for 2 s
mkdir -p "$tmp/run"
cat > "$tmp/run/metrics.jsonl" <<'JSON'
{"iteration": 0, "env_steps": 1000000, "wall_seconds": 10.0, "mean_return": 2.0, "action_std": 0.5, "rolling_success": 0.1, "physics_seconds": 6.0, "inference_seconds": 1.0, "collect_seconds": 7.5, "update_seconds": 2.0}
{"iteration": 1, "env_steps": 2000000, "wall_seconds": 22.0, "mean_return": 7.5, "action_std": 0.45, "rolling_success": 0.3, "eval_success": 0.3, "eval_seconds": 2.0, "physics_seconds": 6.0, "inference_seconds": 1.0, "collect_seconds": 7.5, "update_seconds": 2.0}
{"iteration": 2, "env_steps": 3000000, "wall_seconds": 34.0, "mean_return": null, "action_std": 0.4, "rolling_success": 0.6, "eval_success": 0.55, "eval_seconds": 2.0, "physics_seconds": 6.0, "inference_seconds": 1.0, "collect_seconds": 7.5, "update_seconds": 2.0}
JSON

check() {  # check NAME EXPECTED ACTUAL
  if [[ "$3" != *"$2"* ]]; then echo "FAIL $1: expected '$2' in: $3"; fail=1; fi
}

out=$("$py" "$src/scripts/milestones.py" "$tmp/run") || { echo "FAIL milestones exit"; exit 1; }
# eval_success is logged, so it is the default measure: 25% at 2M steps, 50% at 3M, 75% never
check default "| eval_success | 2.00M / 0.4 min | 3.00M / 0.6 min | - | 0.55 | 3.00M | 0.6 min |" "$out"
out=$("$py" "$src/scripts/milestones.py" --key rolling_success --levels 0.3 "$tmp/run")
check rolling "| rolling_success | 2.00M / 0.4 min | 0.60 |" "$out"

# 34 s in all: physics 18 (52.9%), inference 3 (8.8%), rest of rollout 1.5 (4.4%), update 6
# (17.6%), evaluations 4 (11.8%), other 1.5 (4.4%); physics rate 3M / 18 s
out=$("$py" "$src/scripts/milestones.py" --time-split "$tmp/run") || { echo "FAIL time-split exit"; exit 1; }
check split "| 0.6 min | 52.9% | 8.8% | 4.4% | 17.6% | 11.8% | 4.4% | 166,667 |" "$out"

# 2.5M falls on the third iteration, which logged no return: the second's 7.5 is the latest
out=$("$py" "$src/scripts/milestones.py" --at 1e6,2.5e6,4e6 "$tmp/run") || { echo "FAIL at exit"; exit 1; }
check at-first "| 1M | 1.00M | 0.2 min | 2.0 | 0.500 | 0.100 | - |" "$out"
check at-carry "| 2.5M | 3.00M | 0.6 min | 7.5 | 0.400 | 0.600 | 0.55 |" "$out"
check at-past-end "| 4M | not reached |" "$out"

# a mark that is not a number: argparse's one-line error and exit code 2
err=$("$py" "$src/scripts/milestones.py" --at 2M "$tmp/run" 2>&1); rc=$?
[[ $rc == 2 ]] || { echo "FAIL bad mark: exit $rc, expected 2"; fail=1; }
check bad-mark "argument --at: expected comma-separated numbers, got '2M'" "$err"

exit $fail
