#!/usr/bin/env bash
# scripts/refine_experiment.py end to end on reach at a tiny budget: variants refine one fixed
# handoff checkpoint (never retrained), the report scores both selection rules of each run on the
# test episodes against the handoff policy, and a variant that makes the policy worse is caught by
# the best-validation rule. Usage: refine_experiment_test.sh <build_dir> <source_dir>
set -euo pipefail
build=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "refine_experiment_test: $*" >&2; exit 1; }
# the smoke config: reach at a tiny budget, ES at 6.25e-5 (lr-x4 runs at 2.5e-4)
configs=$src/configs/smoke
"$build/tdes-train" --config "$configs/reach.yaml" --seed 0 --out "$tmp/pre/reach/seed0/pretrain" \
  --threads 1 --log-level warn --set ppo.eval_every=2 || fail "pretraining failed"
before=$(stat -c %Y "$tmp/pre/reach/seed0/pretrain/checkpoints/handoff.ckpt")
run() {
  /usr/bin/python3 "$src/scripts/refine_experiment.py" --task reach --seeds 0 --pretrain "$tmp/pre" \
    --out "$tmp/exp" --build "$build" --configs "$configs" --eval-episodes 20 -j 1 \
    --set ppo.eval_every=2 --set threads=1 "$@"
}
run --variants base,lr-x4,ppo > "$tmp/run.log" 2>&1 || { cat "$tmp/run.log"; fail "experiment failed"; }
[[ $(stat -c %Y "$tmp/pre/reach/seed0/pretrain/checkpoints/handoff.ckpt") == "$before" ]] ||
  fail "the handoff checkpoint was rewritten"
/usr/bin/python3 - "$tmp" <<'PY' || fail "report does not match the runs: $(cat "$tmp/exp/report.md")"
import csv, json, sys
from pathlib import Path
tmp = Path(sys.argv[1])
exp = tmp / "exp"
rows = list(csv.DictReader(open(exp / "results.csv")))
assert {(r["variant"], r["rule"]) for r in rows} == {
    (v, rule) for v in ("base", "lr-x4", "ppo") for rule in ("best_validation", "last")}, rows
handoff = json.load(open(tmp / "pre/reach/seed0/pretrain/handoff-eval.json"))
assert handoff["seed"] == 2000000 and handoff["episodes"] == 20
for r in rows:
    assert float(r["handoff_success"]) == handoff["success_rate"]
    method = "ppo" if r["variant"] == "ppo" else "tdes"
    run = exp / r["variant"] / "reach/seed0" / method
    # the best-validation rule is the run's final.ckpt, the last rule its latest.ckpt
    want = "final.ckpt" if r["rule"] == "best_validation" else "latest.ckpt"
    assert r["checkpoint"].endswith(want), r
    ev = json.load(open(run / f"test-{r['rule']}.json"))
    assert float(r["success_rate"]) == ev["success_rate"] and ev["episodes"] == 20
# the variant's override reached the run: lr-x4 ran at 4 x the config's rate
cfg = (exp / "lr-x4/reach/seed0/tdes/config.yaml").read_text()
assert "learning_rate: 0.00025" in cfg, cfg
assert json.load(open(exp / "base/reach/seed0/tdes/summary.json"))["select"]["rule"] == "best_validation"
text = (exp / "report.md").read_text()
assert "| handoff |" in text and "| lr-x4 | last |" in text, text
# the per-seed interval pairs the arm and the handoff policy episode by episode (the handoff's
# test evaluation repeats the sweep's exactly and adds the per-episode outcomes)
test = json.load(open(tmp / "pre/reach/seed0/pretrain/handoff-test.json"))
assert test["success_rate"] == handoff["success_rate"] and len(test["per_episode"]["success"]) == 20
ev = json.load(open(exp / "ppo/reach/seed0/ppo/test-best_validation.json"))
d = [a - b for a, b in zip(ev["per_episode"]["success"], test["per_episode"]["success"])]
mean = sum(d) / len(d)
half = 1.96 * (sum((x - mean) ** 2 for x in d) / (len(d) - 1) / len(d)) ** 0.5
line = next(l for l in text.splitlines() if l.startswith("| ppo | best_validation |"))
assert f"({mean:+.3f} +- {half:.3f})" in line, (line, mean, half)
PY
# an unknown variant is refused with one line and exit 2, before anything runs
rc=0
run --variants nope > "$tmp/bad.log" 2>&1 || rc=$?
[[ $rc -eq 2 && $(wc -l < "$tmp/bad.log") -eq 1 ]] || fail "unknown variant: rc $rc, $(cat "$tmp/bad.log")"
echo "refine_experiment_test: ok"
