#!/usr/bin/env bash
# scripts/sweep end to end on reach at a tiny budget: pretrain once per seed, every arm from the
# same handoff checkpoint at equal budgets, eval, results.csv, stats and figures; a second run
# skips everything finished. Usage: sweep_test.sh <build_dir> <source_dir>
set -euo pipefail
build=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/configs"
cat > "$tmp/configs/reach.yaml" <<'YAML'
task: reach
env: {num_envs: 8}
budget:
  total_env_steps: 12000
  handoff: {enabled: true, success_rate: 0.9, window: 20, max_fraction: 0.5}
ppo:
  steps_per_env: 24
  learning_rate: 1.0e-3
  init_std: 0.5
  epochs: 2
  minibatches: 2
  actor:  {hidden: [32, 32], activation: elu}
  critic: {hidden: [32, 32], activation: elu}
  checkpoint_every: 5
es: {pairs: 4, eval_every: 2}
eval: {episodes: 8}
YAML
fail() { echo "sweep_test: $*" >&2; exit 1; }
# bad input: exit 2 with one line naming it, before anything runs or is created
refused() {  # refused EXPECTED-TEXT ARGS...
  local want=$1 rc=0
  shift
  "$src/scripts/sweep" --configs "$tmp/configs" --build "$build" --threads 1 "$@" > "$tmp/bad.log" 2>&1 || rc=$?
  [[ $rc -eq 2 ]] && grep -q -- "$want" "$tmp/bad.log" || fail "sweep $* exited $rc: $(cat "$tmp/bad.log")"
}
refused "runs backwards" --tasks reach --seeds 9-0,3 --out "$tmp/bad"
refused "not a seed" --tasks reach --seeds 1-x --out "$tmp/bad"
refused "'foo' is not an arm" --tasks reach --seeds 0 --methods ppo,foo --out "$tmp/bad"
[[ ! -e $tmp/bad/reach ]] || fail "an unknown arm was found only after pretraining started"
echo x > "$tmp/a-file"
refused "cannot make the folder" --tasks reach --seeds 0 --out "$tmp/a-file/study"
"$src/scripts/sweep" --tasks reach --seeds 0-1 --configs "$tmp/configs" --out "$tmp/study" \
  --build "$build" -j 2 --threads 1 > "$tmp/first.log" 2>&1 || { cat "$tmp/first.log"; fail "sweep failed"; }
csv=$tmp/study/results.csv
[[ $(wc -l < "$csv") -eq 9 ]] || fail "expected 8 result rows: $(cat "$csv")"
/usr/bin/python3 - "$csv" <<'PY' || fail "unequal budgets or a missing arm"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert {r["method"] for r in rows} == {"ppo", "gaussian", "tdes", "gaussian_matched"}
for seed in ("0", "1"):
    steps = [int(r["env_steps"]) for r in rows if r["seed"] == seed]
    # every arm spends the same total budget up to one PPO batch (8 envs x 24 steps)
    assert max(steps) <= 12000 and max(steps) - min(steps) <= 192, steps
PY
for f in stats.json stats.md stats-all-pairs.md runs.md figures/performance_profiles.png \
         figures/per_run_success.png figures/learning_curves.png; do
  [[ -s $tmp/study/$f ]] || fail "missing $f"
done
# the per-seed table carries the evaluated handoff policy and every arm's success from eval.json
/usr/bin/python3 - "$tmp/study" <<'PY' || fail "runs.md does not match the runs: $(cat "$tmp/study/runs.md")"
import json, sys
from pathlib import Path
out = Path(sys.argv[1])
text = (out / "runs.md").read_text()
for seed in (0, 1):
    base = out / "reach" / f"seed{seed}"
    handoff = json.load(open(base / "pretrain" / "handoff-eval.json"))["success_rate"]
    arms = [json.load(open(base / m / "eval.json"))["success_rate"]
            for m in ("ppo", "gaussian", "tdes", "gaussian_matched")]
    row = next(l for l in text.splitlines() if l.startswith(f"| {seed} | "))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[1].startswith(f"{handoff:.3f} ("), (cells, handoff)
    assert cells[2:] == [f"{a:.3f}" for a in arms], (cells, arms)
assert not (out / "reach" / "seed0" / "ppo" / "handoff-eval.json").exists()  # not copied into the PPO arm
PY
# final evaluations run on the test episodes (--eval-seed, default 2000000), not on the configs'
# eval.seed that the periodic evaluations used
/usr/bin/python3 - "$csv" <<'PY' || fail "final evaluations not on the test seed"
import csv, sys
assert {r["eval_seed"] for r in csv.DictReader(open(sys.argv[1]))} == {"2000000"}
PY
# one pretraining per seed feeds every ES arm
for m in gaussian tdes gaussian_matched; do
  grep -q "seed0/pretrain/checkpoints/handoff.ckpt" "$tmp/study/reach/seed0/$m/summary.json" ||
    fail "$m did not start from the seed-0 handoff checkpoint"
done
# the binaries that ran are on record
version=$("$build/tdes-train" --version)
[[ $version == "tdes-train "*"(MuJoCo 2.2.2, built for "*")" ]] || fail "unexpected --version: $version"
[[ $(grep -cF "  $version  --build $build  sweep --tasks reach" "$tmp/study/builds.log") -eq 1 ]] ||
  fail "builds.log does not name the binaries: $(cat "$tmp/study/builds.log")"
# resumable: a second run finds everything done and reruns nothing
before=$(stat -c %Y "$tmp/study/reach/seed0/tdes/summary.json")
"$src/scripts/sweep" --tasks reach --seeds 0-1 --configs "$tmp/configs" --out "$tmp/study" \
  --build "$build" -j 2 --threads 1 > "$tmp/second.log" 2>&1 || fail "second sweep failed"
[[ $(stat -c %Y "$tmp/study/reach/seed0/tdes/summary.json") == "$before" ]] || fail "finished run was redone"
[[ $(wc -l < "$tmp/study/builds.log") -eq 2 ]] || fail "builds.log should hold one line per sweep"
# other test episodes: only the evaluations are redone
"$src/scripts/sweep" --tasks reach --seeds 0-1 --configs "$tmp/configs" --out "$tmp/study" \
  --build "$build" -j 2 --threads 1 --eval-seed 7 > "$tmp/third.log" 2>&1 || fail "re-evaluating sweep failed"
[[ $(stat -c %Y "$tmp/study/reach/seed0/tdes/summary.json") == "$before" ]] || fail "a run was redone for new eval seeds"
/usr/bin/python3 - "$tmp/study" <<'PY' || fail "evaluations not redone on the new seed"
import csv, json, sys
from pathlib import Path
out = Path(sys.argv[1])
assert {r["eval_seed"] for r in csv.DictReader(open(out / "results.csv"))} == {"7"}
assert json.load(open(out / "reach/seed1/pretrain/handoff-eval.json"))["seed"] == 7
PY
# --select: one rule for every arm, recorded per row; the PPO arm needs its periodic evaluation
"$src/scripts/sweep" --tasks reach --seeds 0 --methods ppo,tdes --configs "$tmp/configs" \
  --out "$tmp/selected" --build "$build" -j 2 --threads 1 --select best_validation \
  --set ppo.eval_every=2 > "$tmp/selected.log" 2>&1 || { cat "$tmp/selected.log"; fail "--select sweep failed"; }
/usr/bin/python3 - "$tmp/selected" "$tmp/study" <<'PY' || fail "--select not applied or not recorded"
import csv, json, sys
from pathlib import Path
out, plain = Path(sys.argv[1]), Path(sys.argv[2])
rows = list(csv.DictReader(open(out / "results.csv")))
assert {r["select"] for r in rows} == {"best_validation"}, rows
assert {r["select"] for r in csv.DictReader(open(plain / "results.csv"))} == {"last"}
for m in ("ppo", "tdes"):
    summary = json.load(open(out / "reach/seed0" / m / "summary.json"))
    assert summary["select"]["rule"] == "best_validation", summary
    assert (out / "reach/seed0" / m / "checkpoints/best.ckpt").exists()
PY
# seed first: on one worker, seed 0's arms run before seed 1's pretraining (a sweep stopped early
# leaves whole seeds); first-in first-out would pretrain every seed first
"$src/scripts/sweep" --tasks reach --seeds 0-1 --methods gaussian --configs "$tmp/configs" \
  --out "$tmp/ordered" --build "$build" -j 1 --threads 1 > "$tmp/ordered.log" 2>&1 ||
  { cat "$tmp/ordered.log"; fail "one-worker sweep failed"; }
order=$(grep -oE "reach seed [01] (pretrain|gaussian)" "$tmp/ordered.log" | tr '\n' ,)
[[ $order == "reach seed 0 pretrain,reach seed 0 gaussian,reach seed 1 pretrain,reach seed 1 gaussian," ]] ||
  fail "runs not in seed order: $order"
# interrupted: SIGTERM to the sweep reaches the running app once (it checkpoints and exits 143),
# no further run starts, and the sweep exits 143. A large budget keeps the first run going.
"$src/scripts/sweep" --tasks reach --seeds 0-2 --configs "$tmp/configs" --out "$tmp/stopped" \
  --build "$build" -j 1 --threads 1 --set budget.total_env_steps=50000000 > "$tmp/stopped.log" 2>&1 &
pid=$!
for _ in $(seq 100); do
  [[ -s $tmp/stopped/reach/seed0/pretrain/metrics.jsonl ]] && break
  sleep 0.1
done
kill -TERM "$pid"
rc=0
wait "$pid" || rc=$?
[[ $rc -eq 143 ]] || { cat "$tmp/stopped.log"; fail "interrupted sweep exited $rc, expected 143"; }
[[ -s $tmp/stopped/reach/seed0/pretrain/checkpoints/latest.ckpt ]] || fail "no checkpoint after the interrupt"
[[ ! -e $tmp/stopped/reach/seed0/pretrain/summary.json ]] || fail "the interrupted run finished"
[[ ! -e $tmp/stopped/reach/seed1 ]] || fail "a run started after the interrupt"
grep -q "interrupted" "$tmp/stopped/logs/reach-seed0-pretrain.log" || fail "the run did not see the signal"
# a selecting pretraining run cut off before its first validation is started over (tdes-train
# --force): resumed, the study commit's binaries let the policy it stopped at compete for selection;
# one cut off after a validation is resumed (a finished run without its summary stands in for both)
for every in 1000 1; do
  run=$tmp/restart$every/reach/seed0/pretrain
  mkdir -p "$(dirname "$run")"
  "$build/tdes-train" --config "$src/configs/smoke/reach.yaml" --set ppo.select=best_validation \
    --set ppo.eval_every=$every --out "$run" --seed 0 --threads 1 --log-level warn > /dev/null 2>&1 \
    || fail "the pretraining run (eval_every $every) failed"
  rm "$run/summary.json"
  "$src/scripts/sweep" --tasks reach --seeds 0 --methods ppo --smoke --select best_validation \
    --set ppo.eval_every=$every --out "$tmp/restart$every" --build "$build" --threads 1 \
    > "$tmp/restart$every.log" 2>&1 || { cat "$tmp/restart$every.log"; fail "the sweep over a cut-off run failed"; }
  [[ -s $run/summary.json ]] || fail "the cut-off run did not finish (eval_every $every)"
  want=--resume; ((every == 1000)) && want=--force
  grep '^\$ .*/tdes-train ' "$tmp/restart$every/logs/reach-seed0-pretrain.log" | tail -n 1 | grep -q -- " $want" \
    || fail "eval_every $every: the cut-off run was not continued with $want: $(grep '^\$ ' "$tmp/restart$every/logs/reach-seed0-pretrain.log")"
done
echo "sweep_test: ok"
