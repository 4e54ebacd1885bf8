#!/usr/bin/env bash
# The main job: installs and builds tdes, proves every task is solvable (scripted expert vs zero
# policy), then runs a small version of the paper's study on reach: PPO pretraining until handoff
# once per seed, that checkpoint refined by Gaussian ES, TD-ES and variance-matched Gaussian ES
# with the rest of the budget, PPO alone trained to the same budget, every policy evaluated on the
# same eval seeds, then the statistics tables and figures, and a video of a refined policy.
# Usage: scripts/quickstart.sh [--ci]
#   --ci: the smoke version (configs/smoke/, 2 seeds, seconds per run) that CI runs; it checks that
#         results, stats and figures were produced. Not a learning result.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
ci=0
[[ ${1:-} == --ci ]] && ci=1
"$root/scripts/install-deps.sh" >/dev/null
"$root/scripts/build.sh" "$root/build" >/dev/null
eval_bin=$root/build/tdes-eval
out=$root/runs/quickstart
rm -rf "$out"
mkdir -p "$out/sanity"

episodes=$(( ci ? 10 : 30 ))
echo "== every task: scripted expert vs zero policy, $episodes randomized episodes each"
printf '%-12s %-9s %9s %9s %11s %12s %9s\n' task policy success any_step mean_return steps/s unstable
for task in $("$eval_bin" tasks --json | /usr/bin/python3 -c 'import json,sys; print(" ".join(t["name"] for t in json.load(sys.stdin)))'); do
  for policy in scripted zero; do
    json=$out/sanity/$task-$policy.json
    "$eval_bin" policy --task "$task" --policy "$policy" --episodes "$episodes" --json "$json" --log-level warn >/dev/null
    /usr/bin/python3 - "$json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"{r['task']:<12} {r['policy']:<9} {r['success_rate']:>9.3f} {r['success_any_rate']:>9.3f} "
      f"{r['mean_return']:>11.3f} {r['steps_per_second']:>12.0f} {r['unstable_resets']:>9d}")
PY
  done
done

study=$out/study
if (( ci )); then
  echo "== smoke study (configs/smoke/reach.yaml): 2 seeds, all methods"
  "$root/scripts/sweep" --smoke --tasks reach --seeds 0-1 --out "$study" -j 2 --threads 1
  for f in results.csv stats.json stats.md stats-all-pairs.md figures/performance_profiles.png \
           figures/per_run_success.png figures/learning_curves.png; do
    [[ -s $study/$f ]] || { echo "quickstart: the smoke study did not produce $f" >&2; exit 1; }
  done
  rows=$(( $(wc -l < "$study/results.csv") - 1 ))
  (( rows == 8 )) || { echo "quickstart: expected 8 result rows (2 seeds x 4 methods), got $rows" >&2; exit 1; }
else
  # configs/reach.yaml at a smaller budget: handoff at 30% rolling success (about 0.8M steps),
  # 1.2M steps per arm in all, fewer evaluations during the runs
  echo "== study (configs/reach.yaml, 1.2M env steps per arm): 3 seeds, all methods"
  "$root/scripts/sweep" --tasks reach --seeds 0-2 --out "$study" -j 2 --threads 1 \
    --set budget.total_env_steps=1200000 --set budget.handoff.success_rate=0.3 \
    --set ppo.eval_every=200 --set es.eval_every=10
fi
# one look at a refined policy: seed 0's TD-ES policy on the first test episode, headless
refined=$study/reach/seed0/tdes
ckpt=$refined/$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["checkpoint"])' "$refined/summary.json")
"$eval_bin" --log-level warn policy --checkpoint "$ckpt" --episodes 1 --seed 2000000 --threads 1 \
  --json "$refined/video-episode.json" --video "$refined/eval.mp4" --size 320x240 >/dev/null
[[ -s $refined/eval.mp4 ]] || { echo "quickstart: no video at $refined/eval.mp4" >&2; exit 1; }
echo "sanity JSON in $out/sanity; study in $study (results.csv, stats.md, figures/)"
echo "video of the refined reach policy (seed 0, TD-ES): $refined/eval.mp4"
