#!/usr/bin/env bash
# The main job: builds tdes, then evaluates the scripted expert and the zero policy of every
# registered task and prints a table of success rates.
# Usage: scripts/quickstart.sh [--ci]   (--ci: fewer episodes, for CI smoke runs)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
episodes=100
[[ ${1:-} == --ci ]] && episodes=20
"$root/scripts/install-deps.sh" >/dev/null
"$root/scripts/build.sh" "$root/build" >/dev/null
eval_bin=$root/build/tdes-eval
out=$root/runs/quickstart
mkdir -p "$out"
printf '%-12s %-9s %9s %9s %11s %12s %9s\n' task policy success any_step mean_return steps/s unstable
for task in $("$eval_bin" tasks --json | /usr/bin/python3 -c 'import json,sys; print(" ".join(t["name"] for t in json.load(sys.stdin)))'); do
  for policy in scripted zero; do
    json=$out/$task-$policy.json
    "$eval_bin" policy --task "$task" --policy "$policy" --episodes "$episodes" --json "$json" --log-level warn >/dev/null
    /usr/bin/python3 - "$json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"{r['task']:<12} {r['policy']:<9} {r['success_rate']:>9.3f} {r['success_any_rate']:>9.3f} "
      f"{r['mean_return']:>11.3f} {r['steps_per_second']:>12.0f} {r['unstable_resets']:>9d}")
PY
  done
done
echo "episodes per row: $episodes; eval JSON in $out"
