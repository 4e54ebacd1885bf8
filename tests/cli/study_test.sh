#!/usr/bin/env bash
# scripts/sweep --study end to end at a tiny budget: a study folder in a git repository of its own,
# two pieces (reach hands off on its criterion and is compared; lift_cube's cap fires first: a
# pretraining failure), each piece committed compact the moment it lands with the report of the
# pieces so far and the docs' generated blocks of it (not a doc being edited), a rerun that skips the
# committed pieces, --report-only from the committed folder alone regenerating every table and
# figure byte for byte, and the refusals (another build's binaries or rows).
# Usage: study_test.sh <build_dir> <source_dir>
set -euo pipefail
build=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "study_test: $*" >&2; exit 1; }
mkdir -p "$tmp/configs"
common='
env: {num_envs: 8}
ppo:
  steps_per_env: 24
  learning_rate: 1.0e-3
  init_std: 0.5
  epochs: 2
  minibatches: 2
  actor:  {hidden: [16, 16], activation: elu}
  critic: {hidden: [16, 16], activation: elu}
  checkpoint_every: 5
es: {pairs: 2, eval_every: 2}
eval: {episodes: 4}'
# reach: the rolling-return plateau fires within a few iterations; refinement gets 3000 env steps
cat > "$tmp/configs/reach.yaml" <<YAML
task: reach
budget:
  total_env_steps: 20000
  refine_env_steps: 3000
  handoff: {enabled: true, success_rate: 0, plateau_iterations: 1, window: 8, max_fraction: 1.0}
$common
YAML
# lift_cube: a criterion no smoke policy meets, so the 2000-step cap fires
cat > "$tmp/configs/lift_cube.yaml" <<YAML
task: lift_cube
budget:
  total_env_steps: 2000
  refine_env_steps: 3000
  handoff: {enabled: true, success_rate: 0.99, window: 8, max_fraction: 1.0}
$common
YAML
revision=$("$build/tdes-train" --version | awk '{print $2}')
study=$tmp/repo/study
mkdir -p "$study"
git -C "$tmp/repo" init -q
git -C "$tmp/repo" config user.email t@t
git -C "$tmp/repo" config user.name t
write_study() {  # study.json naming the given commit
  cat > "$study/study.json" <<JSON
{"study_commit": "$1", "tasks": ["reach", "lift_cube"], "seeds": [0], "methods": ["ppo", "tdes"],
 "eval": {"seed": 2000000, "episodes": 6}, "order": [["reach", 0], ["lift_cube", 0]]}
JSON
}
run_sweep() {
  "$src/scripts/sweep" --study "$study" --out "$tmp/scratch" --build "$build" --configs "$tmp/configs" \
    --threads 1 "$@"
}

# binaries of another revision are refused before anything runs
write_study 0123456789abcdef
rc=0
run_sweep --commit > "$tmp/wrong.log" 2>&1 || rc=$?
[[ $rc -ne 0 ]] && grep -q "not of the study commit" "$tmp/wrong.log" || fail "another build ran: $(cat "$tmp/wrong.log")"
[[ ! -e $tmp/scratch/reach ]] || fail "a refused study started a run"

write_study "$revision"
# the repository's docs carry the headline as a generated block; docs/results.md is being edited
mkdir -p "$tmp/repo/docs"
printf '# Study\n<!-- generated from study/headline.md -->\n<!-- end generated -->\n' > "$tmp/repo/README.md"
cp "$tmp/repo/README.md" "$tmp/repo/docs/results.md"
git -C "$tmp/repo" add study/study.json README.md docs/results.md
git -C "$tmp/repo" commit -q -m protocol
echo "a line being written" >> "$tmp/repo/docs/results.md"
cp "$tmp/repo/docs/results.md" "$tmp/edited"
run_sweep --commit -j 2 --report-build "$build" > "$tmp/first.log" 2>&1 || { cat "$tmp/first.log"; fail "the study failed"; }
# each piece is its own commit, compact: no checkpoint, metrics gzip-compressed
[[ $(git -C "$tmp/repo" log --oneline | grep -c "study: ") -eq 2 ]] || fail "not one commit per piece: $(git -C "$tmp/repo" log --oneline)"
[[ -z $(git -C "$tmp/repo" status --porcelain study README.md) ]] || fail "a piece or its report left uncommitted files: $(git -C "$tmp/repo" status --porcelain)"
# each commit's report holds exactly the pieces of that commit, and the README its headline
for c in $(git -C "$tmp/repo" log --format=%h --grep "^study: "); do
  pieces=$(git -C "$tmp/repo" ls-tree -r --name-only "$c" study | sed -n 's|^study/\([a-z_]*\)/seed0/piece.json$|\1|p' | sort)
  reported=$(git -C "$tmp/repo" show "$c:study/results.csv" | tail -n +2 | cut -d, -f1 | sort -u)
  [[ -n $pieces && $pieces == "$reported" ]] || fail "commit $c reports '$reported' but holds the pieces '$pieces'"
  # a study of only pretraining failures has no headline yet, and its README no block to fill
  git -C "$tmp/repo" show "$c:study/headline.md" > "$tmp/headline" 2>/dev/null || : > "$tmp/headline"
  git -C "$tmp/repo" show "$c:README.md" | sed '1,2d;$d' | cmp -s - "$tmp/headline" \
    || fail "commit $c: README.md's block is not its headline.md"
done
git -C "$tmp/repo" show HEAD:README.md | grep -q "^| reach | 1 | 0 of 1 | " || fail "the last commit's README has no headline"
# a doc with changes of its own is neither filled nor committed, and the log says so
cmp -s "$tmp/repo/docs/results.md" "$tmp/edited" || fail "the sweep wrote into a doc being edited"
grep -q "docs/results.md has uncommitted changes" "$tmp/first.log" || fail "the stale doc was not named: $(cat "$tmp/first.log")"
[[ -z $(find "$study" -name '*.ckpt') ]] || fail "a checkpoint was committed"
for f in reach/seed0/piece.json reach/seed0/pretrain/metrics.jsonl.gz reach/seed0/tdes/eval-sampled.json \
         reach/seed0/ppo/eval.json lift_cube/seed0/piece.json lift_cube/seed0/pretrain/handoff-eval-sampled.json; do
  [[ -s $study/$f ]] || fail "missing $f"
done
[[ ! -e $study/lift_cube/seed0/tdes ]] || fail "a pretraining failure was refined"
/usr/bin/python3 - "$study" <<'PY' || fail "results.csv does not hold the pieces: $(cat "$study/results.csv")"
import csv, gzip, json, sys
from pathlib import Path
study = Path(sys.argv[1])
rows = list(csv.DictReader(open(study / "results.csv")))
reach = {r["method"]: r for r in rows if r["task"] == "reach"}
lift = [r for r in rows if r["task"] == "lift_cube"]
assert set(reach) == {"handoff", "ppo", "tdes"}, reach
assert [r["method"] for r in lift] == ["handoff"] and lift[0]["status"] == "pretraining_failure", lift
assert lift[0]["handoff_criterion_fired"] == "0" and lift[0]["handoff_stop_reason"] == "max_fraction"
h = reach["handoff"]
assert h["status"] == "compared" and h["handoff_criterion_fired"] == "1", h
for arm in ("ppo", "tdes"):
    r = reach[arm]
    # the same fixed refinement budget from the same handoff, up to one PPO batch (8 x 24)
    assert 3000 - 192 < int(r["refine_env_steps"]) <= 3000, r
    assert r["handoff_env_steps"] == h["env_steps"] and r["source_revision"] and r["build_isa"], r
    # each row's own wall time: PPO continued carries the pretraining's clock on, less the handoff's
    wall = json.load(open(study / "reach/seed0" / arm / "summary.json"))["wall_seconds"]
    pre_wall = json.load(open(study / "reach/seed0/pretrain/summary.json"))["wall_seconds"]
    own = wall - pre_wall if arm == "ppo" else wall
    assert abs(float(r["wall_seconds"]) - own) < 1e-5 and 0 < own < wall + 1e-9, (r, wall, pre_wall)
    ev = json.load(open(study / "reach/seed0" / arm / "eval.json"))
    assert abs(float(r["success_rate"]) - ev["success_rate"]) < 1e-6 and ev["episodes"] == 6
    sampled = json.load(open(study / "reach/seed0" / arm / "eval-sampled.json"))
    assert abs(float(r["success_rate_sampled"]) - sampled["success_rate"]) < 1e-6
# the compressed metrics are the run's lines
lines = gzip.open(study / "reach/seed0/tdes/metrics.jsonl.gz", "rt").read().splitlines()
assert lines and all("generation" in json.loads(l) for l in lines)
compared = list(csv.DictReader(open(study / "results-compared.csv")))
assert sorted(r["method"] for r in compared) == ["ppo", "tdes"], compared
PY
for f in runs.md changes.md differences.md steps.md stats.json stats.md stats-sampled.md stats-all-pairs.md headline.md headline-sampled.md \
         figures/performance_profiles.png figures/changes.png figures/learning_curves_reach.png figures/learning_curves_lift_cube.svg; do
  [[ -s $study/$f ]] || fail "missing report file $f"
done
grep -q "pretraining failures (the cap fired before the criterion): 1 (seeds 0)" "$study/runs.md" \
  || fail "runs.md does not name the pretraining failure: $(cat "$study/runs.md")"
grep -q "^| reach | 1 | 0 of 1 | " "$study/headline.md" && grep -q "^| lift_cube | 0 | 1 of 1 (seed 0) | - | - | " "$study/headline.md" \
  || fail "headline.md does not count the pretraining failures: $(cat "$study/headline.md")"
# changes.json: each arm's per-seed changes are results.csv's, the failure is not among them; with
# several seeds the mean's bootstrap interval holds the mean (synthetic rows through the same code)
/usr/bin/python3 - "$study" "$src/scripts" <<'PY' || fail "changes.json is not the arms' changes: $(cat "$study/changes.md")"
import csv, json, sys
from pathlib import Path
study = Path(sys.argv[1])
sys.path.insert(0, sys.argv[2])
import study_report
rows = {(r["task"], r["method"]): r for r in csv.DictReader(open(study / "results.csv"))}
changes = json.load(open(study / "changes.json"))
assert sorted((e["task"], e["method"]) for e in changes) == [("reach", "ppo"), ("reach", "tdes")], changes
for e in changes:
    r = rows[(e["task"], e["method"])]
    for name, key in study_report.CHANGES:
        assert e[name]["per_seed"] == [float(r[key])] and e[name]["ci"] is None, (e, r)
fake = [{"task": "t", "method": m, "seed": s, "status": st, "change": c, "change_sampled": c / 2,
         "change_last": c - 0.1} for m, s, st, c in
        (("a", 0, "compared", 0.1), ("a", 1, "compared", 0.3), ("a", 2, "compared", -0.1),
         ("a", 3, "pretraining_failure", 0.9), ("b", 0, "compared", 0.0))]
out = study_report.change_summary({"tasks": ["t"], "methods": ["a", "b"]}, fake)
a = out[0]["selected"]
assert out[0]["n"] == 3 and abs(a["mean"] - 0.1) < 1e-12 and a["raised"] == 2 and a["lowered"] == 1, out
assert -0.1 - 1e-9 <= a["ci"][0] < 0.1 < a["ci"][1] <= 0.3 + 1e-9, a
assert out[0]["last"]["per_seed"] == [0.1 - 0.1, 0.3 - 0.1, -0.1 - 0.1] and out[1]["selected"]["ci"] is None
PY
# differences.json: the pair's per-seed difference is results.csv's; on synthetic rows the SD and
# the resolvable difference follow their formulas, and seeds missing an arm are left out
/usr/bin/python3 - "$study" "$src/scripts" <<'PY' || fail "differences.json is not the arms' differences: $(cat "$study/differences.md")"
import csv, json, math, sys
from pathlib import Path
study = Path(sys.argv[1])
sys.path.insert(0, sys.argv[2])
import study_report
rows = {r["method"]: r for r in csv.DictReader(open(study / "results.csv")) if r["task"] == "reach"}
d = json.load(open(study / "differences.json"))
assert [(e["task"], e["x"], e["y"], e["n"]) for e in d] == [("reach", "ppo", "tdes", 1)], d
want = float(rows["ppo"]["success_rate"]) - float(rows["tdes"]["success_rate"])
assert abs(d[0]["per_seed"][0] - want) < 1e-6 and d[0]["sd"] is None and d[0]["resolvable"] is None, d
fake = [{"task": "t", "method": m, "seed": s, "status": "compared", "success_rate": v}
        for m, s, v in (("a", 0, 0.5), ("a", 1, 0.7), ("a", 2, 0.9), ("b", 0, 0.4), ("b", 1, 0.7),
                        ("b", 2, 0.6), ("c", 0, 0.1))]
out = study_report.pair_differences({"tasks": ["t"], "methods": ["a", "b", "c"]}, fake)
ab = out[0]
assert [(e["x"], e["y"], e["n"]) for e in out] == [("a", "b", 3), ("a", "c", 1), ("b", "c", 1)], out
assert [round(v, 12) for v in ab["per_seed"]] == [0.1, 0.0, 0.3] and abs(ab["mean"] - 0.4 / 3) < 1e-12, ab
sd = math.sqrt(sum((v - 0.4 / 3) ** 2 for v in (0.1, 0.0, 0.3)) / 2)
assert abs(ab["sd"] - sd) < 1e-12 and abs(ab["resolvable"] - 2.8 * sd / math.sqrt(3)) < 1e-12, ab
assert ab["x_higher"] == 2 and ab["y_higher"] == 0 and ab["ci"][0] <= ab["mean"] <= ab["ci"][1], ab
PY
# steps.json: the ES arm's effective step is its metrics' update norms and its law's variance
/usr/bin/python3 - "$study" <<'PY' || fail "steps.json is not the ES arm's steps: $(cat "$study/steps.md")"
import gzip, json, math, sys
from pathlib import Path
study = Path(sys.argv[1])
steps = json.load(open(study / "steps.json"))
assert [(e["task"], e["method"], e["law"], e["n"]) for e in steps] == [("reach", "tdes", "tdes", 1)], steps
e = steps[0]
gens = [g for g in map(json.loads, gzip.open(study / "reach/seed0/tdes/metrics.jsonl.gz", "rt"))]
norms = [g["update_norm"] for g in gens]
assert abs(e["variance"] - 1 / 6) < 1e-12 and e["sigma0"] == gens[0]["sigma"], e
assert abs(e["perturbation_sd"] - gens[0]["sigma"] / math.sqrt(6)) < 1e-12, e
assert abs(e["mean_update_norm"] - sum(norms) / len(norms)) < 1e-12 and abs(e["mean_path"] - sum(norms)) < 1e-12, e
assert e["per_seed"][0]["generations"] == len(gens) > 0, e
PY

# a rerun skips every committed piece, with no run folder left
rm -rf "$tmp/scratch"
run_sweep --commit > "$tmp/second.log" 2>&1 || { cat "$tmp/second.log"; fail "the rerun failed"; }
grep -q "reach seed 0: committed in" "$tmp/second.log" || fail "the rerun did not skip: $(cat "$tmp/second.log")"
[[ ! -e $tmp/scratch/reach ]] || fail "the rerun ran a committed piece"

# --report-only from the committed folder alone, moved to another path as a fresh clone would be:
# the same bytes, the JSON files included (no machine's path in them)
(cd "$study" && find . -type f ! -name '*.gz' -newer study.json | sort | xargs sha256sum) > "$tmp/before"
grep -q 'stats.json$' "$tmp/before" || fail "no report files to compare"
mkdir "$tmp/elsewhere"
cp -a "$study" "$tmp/elsewhere/study"
"$src/scripts/sweep" --study "$tmp/elsewhere/study" --report-only --build "$build" > "$tmp/report.log" 2>&1 \
  || { cat "$tmp/report.log"; fail "--report-only failed"; }
(cd "$tmp/elsewhere/study" && sha256sum -c --quiet "$tmp/before") || fail "--report-only elsewhere changed the report"

# an unreadable arm's metrics is refused before any report file is written
cp "$study/reach/seed0/tdes/metrics.jsonl.gz" "$tmp/metrics.gz"
printf 'not gzip' > "$study/reach/seed0/tdes/metrics.jsonl.gz"
rc=0
"$src/scripts/sweep" --study "$study" --report-only --build "$build" > "$tmp/corrupt.log" 2>&1 || rc=$?
[[ $rc -eq 2 ]] && grep -q "cannot read .*tdes/metrics.jsonl.gz" "$tmp/corrupt.log" \
  || fail "a corrupt metrics file was not refused (rc $rc): $(cat "$tmp/corrupt.log")"
(cd "$study" && sha256sum -c --quiet "$tmp/before") || fail "a refused report rewrote its files"
cp "$tmp/metrics.gz" "$study/reach/seed0/tdes/metrics.jsonl.gz"

# a row from another build is refused by the report, naming it
/usr/bin/python3 - "$study/reach/seed0/tdes/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); s["source_revision"] = "fedcba987654"
json.dump(s, open(sys.argv[1], "w"))
PY
rc=0
"$src/scripts/sweep" --study "$study" --report-only --build "$build" > "$tmp/tampered.log" 2>&1 || rc=$?
[[ $rc -eq 2 ]] && grep -q "tdes/summary.json: made by fedcba987654" "$tmp/tampered.log" \
  || fail "a row of another build was reported (rc $rc): $(cat "$tmp/tampered.log")"
echo "study_test: ok"
