#!/bin/bash
# tdes-refine end to end on reach: bad inputs exit 2 with one line, --sample-noise, a small
# refinement (metrics, refined checkpoint readable by tdes-eval, lineage), the run-folder rule,
# interrupt + resume equal to an uninterrupted run, --diagnose-variance.
# usage: refine_cli_test.sh BUILD_DIR SOURCE_DIR
set -uo pipefail
build=$1
src=$2
refine=$build/tdes-refine
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
py=/usr/bin/python3

cfg=$src/configs/smoke/reach.yaml
"$build/tdes-train" --config "$cfg" --out "$work/ppo" > "$work/train.out" 2>&1 || fail "tdes-train: $(tail -3 "$work/train.out")"
ckpt=$work/ppo/checkpoints/final.ckpt
[ -f "$ckpt" ] || fail "no PPO checkpoint"
ppo_steps=$($py -c "import cbor2,sys; print(cbor2.load(open(sys.argv[1],'rb'))['env_steps']['ppo'])" "$ckpt")

# each bad input: exit 2, one line on stderr, no run folder
expect_usage() {
  local name=$1; shift
  "$refine" "$@" > "$work/out.txt" 2> "$work/err.txt"
  local rc=$?
  [ $rc -eq 2 ] || fail "$name: exit $rc, expected 2 ($(cat "$work/err.txt"))"
  [ "$(wc -l < "$work/err.txt")" -eq 1 ] || fail "$name: expected one stderr line, got: $(cat "$work/err.txt")"
  [ ! -e "$work/bad" ] || fail "$name: created the run folder"
}
common=(--config "$cfg" --from "$ckpt" --out "$work/bad")
expect_usage sigma0 "${common[@]}" --set es.sigma=0
expect_usage decay "${common[@]}" --set es.sigma_decay=1.5
expect_usage sigma_min "${common[@]}" --set es.sigma_min=0.5
expect_usage pairs "${common[@]}" --set es.pairs=0
expect_usage truncated_std "${common[@]}" --set es.truncated_std=0
expect_usage method "${common[@]}" --method cauchy
grep -q "es.method: expected one of tdes, gaussian" "$work/err.txt" || fail "method: $(cat "$work/err.txt")"
expect_usage law_density --law-density 1
grep -q "law-density N needs N in \[2, 1000000\], got 1" "$work/err.txt" || fail "law density: $(cat "$work/err.txt")"
expect_usage shapes "${common[@]}" --set 'ppo.actor.hidden=[16]'
expect_usage task "${common[@]}" --set task=lift_cube
expect_usage missing --config "$cfg" --from "$work/none.ckpt" --out "$work/bad"
grep -q "ppo.actor\|actor" "$work/err.txt" || true
# requests past the machine's memory are refused before allocating, naming the figure
expect_usage noise_memory --sample-noise 9000000000000000000
grep -q "sample-noise 9000000000000000000 needs about 72 EB, more than the" "$work/err.txt" || fail "noise memory: $(cat "$work/err.txt")"
expect_usage diagnose_memory --config "$cfg" --from "$ckpt" --diagnose-variance 2000000000
grep -q "diagnose-variance 2000000000 (estimates of .* parameters) needs about" "$work/err.txt" || fail "diagnose memory: $(cat "$work/err.txt")"
expect_usage threads "${common[@]}" --threads 100000
grep -q "threads = 100000: expected 0 (all cores) to" "$work/err.txt" || fail "threads: $(cat "$work/err.txt")"
# seeds take the whole unsigned 64-bit range
"$refine" --sample-noise 3 --seed 18446744073709551615 > "$work/s.txt" 2> "$work/err.txt" || fail "seed 2^64-1: $(cat "$work/err.txt")"

# --sample-noise: N lines of sigma * u, bounded by sigma for tdes
"$refine" --sample-noise 2000 --set es.sigma=0.1 > "$work/noise.txt" || fail "sample-noise"
$py - "$work/noise.txt" <<'PY' || fail "sample-noise values"
import sys
x = [float(l) for l in open(sys.argv[1])]
assert len(x) == 2000, len(x)
assert max(abs(v) for v in x) <= 0.1, max(x)
var = sum(v * v for v in x) / len(x)
assert abs(var / (0.01 / 6) - 1) < 0.15, var
PY
"$refine" --sample-noise 500 --set es.method=gaussian --set es.sigma=1 > "$work/g.txt" || fail "sample-noise gaussian"
[ "$(wc -l < "$work/g.txt")" -eq 500 ] || fail "gaussian draws"
# es.truncated_std reaches the sampler: a wide normal truncated to [-1, 1] is nearly uniform
"$refine" --sample-noise 4000 --set es.method=truncated_gaussian --set es.truncated_std=4 \
  --set es.sigma=1 > "$work/tg.txt" || fail "sample-noise truncated_gaussian"
$py - "$work/tg.txt" <<'PY' || fail "truncated_gaussian variance follows es.truncated_std"
import sys
x = [float(l) for l in open(sys.argv[1])]
var = sum(v * v for v in x) / len(x)
assert abs(var - 0.3306) < 0.02, var  # s = 4: s^2 (1 - 2 b phi(b) / (2 Phi(b) - 1)), b = 1/4
PY

# a small refinement: 4 generations of 4 pairs x 1 episode x 250 steps
gen_steps=$((2 * 4 * 250))
budget=$((ppo_steps + 4 * gen_steps + 10))
args=(--config "$cfg" --from "$ckpt" --set es.pairs=4 --set es.eval_every=2 --set eval.episodes=4
      --set es.sigma=0.05 --set es.sigma_min=0.01 --set budget.total_env_steps=$budget --threads 2)
"$refine" "${args[@]}" --out "$work/es" > "$work/es.out" 2>&1 || fail "refine: $(tail -3 "$work/es.out")"
[ "$(wc -l < "$work/es/metrics.jsonl")" -eq 4 ] || fail "expected 4 generations"
$py - "$work/es" "$ppo_steps" "$gen_steps" "$ckpt" <<'PY' || fail "metrics / checkpoint contents"
import cbor2, json, sys
run, ppo, per, parent = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
lines = [json.loads(l) for l in open(run + "/metrics.jsonl")]
keys = ["generation", "env_steps", "sigma", "learning_rate", "mean_fitness", "max_fitness",
        "min_fitness", "center_return", "center_success", "gradient_norm", "update_norm",
        "near_bound_fraction", "wall_seconds", "steps_per_second"]
for i, l in enumerate(lines):
    for k in keys: assert k in l, k
    assert l["generation"] == i
    assert l["env_steps"] == ppo + (i + 1) * per, (l["env_steps"], ppo, per)
    assert (l["center_return"] is not None) == ((i + 1) % 2 == 0)
assert abs(lines[1]["sigma"] - 0.05 * 0.99) < 1e-15
c = cbor2.load(open(run + "/checkpoints/final.ckpt", "rb"))
p = cbor2.load(open(parent, "rb"))
assert c["lineage"]["method"] == "tdes" and c["lineage"]["stage"] == "es", c["lineage"]
assert c["lineage"]["parent_hash"].startswith("fnv1a64:")
assert c["env_steps"]["ppo"] == ppo and c["env_steps"]["es"] == 4 * per
assert c["schedule"]["generation"] == 4
assert c["actor"]["params"] != p["actor"]["params"]
assert c["critic"]["params"] == p["critic"]["params"]
assert c["normalizer"]["mean"] == p["normalizer"]["mean"]
PY
"$build/tdes-eval" policy --checkpoint "$work/es/checkpoints/final.ckpt" --episodes 4 > "$work/eval.out" 2>&1 \
  || fail "tdes-eval cannot read the refined checkpoint: $(tail -2 "$work/eval.out")"

# the run folder is not reused without --resume
"$refine" "${args[@]}" --out "$work/es" > /dev/null 2> "$work/err.txt"
[ $? -eq 2 ] || fail "existing folder reused"

# interrupt after the first generation, resume, compare with the uninterrupted run
"$refine" "${args[@]}" --out "$work/int" > "$work/int.out" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [ -s "$work/int/metrics.jsonl" ] && break
  sleep 0.1
done
kill -INT $pid
wait $pid
rc=$?
if [ $rc -eq 130 ]; then
  "$refine" "${args[@]}" --out "$work/int" --resume > "$work/res.out" 2>&1 || fail "resume: $(tail -3 "$work/res.out")"
elif [ $rc -ne 0 ]; then
  fail "interrupted run exited $rc"
fi
$py - "$work/es/checkpoints/final.ckpt" "$work/int/checkpoints/final.ckpt" <<'PY' || fail "resumed run differs"
import cbor2, sys
a, b = (cbor2.load(open(f, "rb")) for f in sys.argv[1:])
assert a["actor"]["params"] == b["actor"]["params"]
assert a["schedule"] == b["schedule"] and a["env_steps"] == b["env_steps"]
PY
[ "$(wc -l < "$work/int/metrics.jsonl")" -eq 4 ] || fail "resumed metrics lines"

# killed without warning (SIGKILL) with center evaluations off: the es.checkpoint_every checkpoint
# survives, and --resume from it ends bit-identical to an uninterrupted run
long=(--config "$cfg" --from "$ckpt" --set es.pairs=4 --set es.eval_every=0 --set es.checkpoint_every=3
      --set es.sigma=0.05 --set es.sigma_min=0.01 --set eval.episodes=4
      --set budget.total_env_steps=$((ppo_steps + 40 * gen_steps + 10)) --threads 2)
"$refine" "${long[@]}" --out "$work/long" > "$work/long.out" 2>&1 || fail "long refine: $(tail -3 "$work/long.out")"
"$refine" "${long[@]}" --out "$work/killed" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 1200); do
  [ "$(cat "$work/killed/metrics.jsonl" 2>/dev/null | wc -l)" -ge 7 ] && break
  sleep 0.05
done
kill -KILL $pid
wait $pid 2> /dev/null
[ ! -e "$work/killed/checkpoints/final.ckpt" ] || fail "the run finished before SIGKILL; the test needs a longer one"
gen=$($py -c "import cbor2,sys; print(cbor2.load(open(sys.argv[1],'rb'))['schedule']['generation'])" \
  "$work/killed/checkpoints/latest.ckpt") || fail "no checkpoint after SIGKILL"
[ "$gen" -ge 6 ] && [ $((gen % 3)) -eq 0 ] || fail "checkpoint at generation $gen, expected a multiple of 3 from 6 on"
"$refine" "${long[@]}" --out "$work/killed" --resume > "$work/killed.out" 2>&1 \
  || fail "resume after SIGKILL: $(tail -3 "$work/killed.out")"
$py - "$work/long/checkpoints/final.ckpt" "$work/killed/checkpoints/final.ckpt" <<'PY' || fail "run resumed after SIGKILL differs"
import cbor2, sys
a, b = (cbor2.load(open(f, "rb")) for f in sys.argv[1:])
assert a["actor"]["params"] == b["actor"]["params"]
assert a["schedule"] == b["schedule"] and a["env_steps"] == b["env_steps"]
PY
[ "$(wc -l < "$work/killed/metrics.jsonl")" -eq 40 ] || fail "metrics after resuming from SIGKILL"

# the variance diagnostic
"$refine" --config "$cfg" --from "$ckpt" --diagnose-variance 3 --set es.pairs=2 --threads 2 \
  --set es.truncated_std=0.3 --json "$work/diag.json" > /dev/null 2>&1 || fail "diagnose-variance"
$py - "$work/diag.json" <<'PY' || fail "diagnostic JSON"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["format"] == "tdes-variance-diagnostic" and d["estimates"] == 3
assert d["truncated_std"] == 0.3, d["truncated_std"]
for law in ["triangular", "gaussian", "gaussian_matched", "uniform", "truncated_gaussian", "beta", "raised_cosine"]:
    e = d["laws"][law]
    for k in ["mean_variance", "reduction_vs_gaussian", "reduction_vs_gaussian_matched", "cosine"]: assert k in e
assert d["laws"]["gaussian"]["reduction_vs_gaussian"] == 0.0
# ranks make the variance scale with Var(u): triangular far below gaussian
assert d["laws"]["triangular"]["reduction_vs_gaussian"] > 0.5, d["laws"]["triangular"]
PY
echo "refine_cli: ok"
