#!/usr/bin/env bash
# tdes-train end to end: config errors exit 2 and create nothing, SIGINT/SIGTERM exit 130/143
# after a checkpoint, --resume ends bit-identical to an uninterrupted run, an existing folder is
# refused, and tdes-eval policy --checkpoint evaluates the result.
set -euo pipefail
BUILD=$1
TRAIN=$BUILD/tdes-train
EVAL=$BUILD/tdes-eval
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cat > "$tmp/cfg.yaml" <<'YAML'
task: reach
seed: 4
threads: 2
env: {num_envs: 8}
budget:
  total_env_steps: 7680
  handoff: {enabled: false}
ppo:
  epochs: 2
  minibatches: 2
  actor: {hidden: [16], activation: elu}
  critic: {hidden: [16], activation: elu}
  checkpoint_every: 7
YAML

# a bad key: exit 2, one line naming file, line and key, nothing created
printf 'task: reach\nppo:\n  learning_rat: 1\n' > "$tmp/bad.yaml"
set +e
"$TRAIN" --config "$tmp/bad.yaml" --out "$tmp/bad" 2> "$tmp/err"
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "bad config exit $rc"
grep -q "bad.yaml:3:3: ppo.learning_rat: unknown key" "$tmp/err" || fail "message: $(cat "$tmp/err")"
[ ! -e "$tmp/bad" ] || fail "a failed validation created the run folder"
set +e
"$TRAIN" --config "$tmp/cfg.yaml" --set task=nope --out "$tmp/bad" 2> "$tmp/err"
rc=$?
"$TRAIN" --config "$tmp/missing.yaml" --out "$tmp/bad" 2>> "$tmp/err"
rc2=$?
set -e
[ "$rc" -eq 2 ] && [ "$rc2" -eq 2 ] || fail "unknown task / missing file exit $rc $rc2"
grep -q "unknown task 'nope'" "$tmp/err" || fail "unknown task message"
grep -q "missing.yaml: cannot read config file" "$tmp/err" || fail "missing file message"
# more envs than memory holds: refused before any is made, naming the figure
set +e
"$TRAIN" --config "$tmp/cfg.yaml" --set env.num_envs=1048576 --set ppo.steps_per_env=1 --set budget.total_env_steps=1e9 --out "$tmp/bad" 2> "$tmp/err"
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "env.num_envs 2^20 exit $rc: $(cat "$tmp/err")"
# (the envs' simulation state or the rollout storage, whichever is checked first)
grep -qE "(1048576 envs \(.* of simulation state each\)|env.num_envs x ppo.steps_per_env = 1048576 samples\)) needs about .*, more than the" "$tmp/err" \
  || fail "num_envs message: $(cat "$tmp/err")"
[ "$(wc -l < "$tmp/err")" -eq 1 ] || fail "num_envs: more than one line: $(cat "$tmp/err")"
[ ! -e "$tmp/bad" ] || fail "a refused num_envs created the run folder"

"$TRAIN" --config "$tmp/cfg.yaml" --out "$tmp/a" --log-level warn > /dev/null

# interrupt with SIGINT once a few iterations are logged
interrupt() {  # folder signal expected_rc
  "$TRAIN" --config "$tmp/cfg.yaml" --out "$1" --log-level warn > /dev/null 2>&1 &
  local pid=$!
  for _ in $(seq 1 600); do
    [ -f "$1/metrics.jsonl" ] && [ "$(wc -l < "$1/metrics.jsonl")" -ge 2 ] && break
    sleep 0.05
  done
  kill "-$2" "$pid"
  set +e
  wait "$pid"
  local rc=$?
  set -e
  [ "$rc" -eq "$3" ] || fail "$2 gave exit $rc, expected $3"
  [ -f "$1/checkpoints/latest.ckpt" ] || fail "no checkpoint after $2"
}
interrupt "$tmp/b" INT 130
set +e
"$TRAIN" --config "$tmp/cfg.yaml" --out "$tmp/b" 2> "$tmp/err"
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "reusing a run folder without --resume exit $rc"
grep -q "already exists" "$tmp/err" || fail "reuse message: $(cat "$tmp/err")"
"$TRAIN" --resume --out "$tmp/b" --log-level warn > /dev/null
cmp "$tmp/a/checkpoints/final.ckpt" "$tmp/b/checkpoints/final.ckpt" || fail "resumed run differs"

interrupt "$tmp/c" TERM 143

# the same SIGINT delivered twice within a second (what `timeout -s INT` and a terminal's Ctrl-C
# can do) is one request: the run still checkpoints and says so (iterations of about half a
# second here, so that the second signal lands inside one)
"$TRAIN" --config "$tmp/cfg.yaml" --out "$tmp/d" --log-level warn --set env.num_envs=64 \
  --set ppo.steps_per_env=200 --set budget.total_env_steps=100000000 > "$tmp/d.err" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [ -f "$tmp/d/metrics.jsonl" ] && [ "$(wc -l < "$tmp/d/metrics.jsonl")" -ge 2 ] && break
  sleep 0.05
done
kill -INT "$pid"; sleep 0.2; kill -INT "$pid"
set +e
wait "$pid"
rc=$?
set -e
[ "$rc" -eq 130 ] || fail "double SIGINT gave exit $rc, expected 130"
grep -q "interrupted after iteration" "$tmp/d.err" || fail "double SIGINT killed the run: $(cat "$tmp/d.err")"
# a damaged metrics line (not a torn final one) stops the resume, naming the line, changing nothing
cp -r "$tmp/c" "$tmp/c2"
sed -i '1s/.*/{"iteration": 1, "trunc/' "$tmp/c2/metrics.jsonl"
cp "$tmp/c2/metrics.jsonl" "$tmp/c2.metrics"
set +e
"$TRAIN" --config "$tmp/cfg.yaml" --resume --out "$tmp/c2" 2> "$tmp/err"
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "damaged metrics resume exit $rc"
grep -q "c2/metrics.jsonl:1: damaged metrics line" "$tmp/err" || fail "damaged metrics message: $(cat "$tmp/err")"
cmp "$tmp/c2/metrics.jsonl" "$tmp/c2.metrics" || fail "a refused resume rewrote metrics.jsonl"
# a torn final line (a write cut short) is dropped and the resume is still bit-identical
printf '{"iteration": 99, "mean_ret' >> "$tmp/c/metrics.jsonl"
"$TRAIN" --config "$tmp/cfg.yaml" --resume --out "$tmp/c" --log-level warn > "$tmp/out" 2>&1
grep -q "metrics.jsonl:.*: dropping a torn final line" "$tmp/out" || fail "torn final line: no warning: $(cat "$tmp/out")"
cmp "$tmp/a/checkpoints/final.ckpt" "$tmp/c/checkpoints/final.ckpt" || fail "SIGTERM-resumed run differs"
[ "$(wc -l < "$tmp/c/metrics.jsonl")" -eq 40 ] || fail "metrics lines $(wc -l < "$tmp/c/metrics.jsonl")"

"$EVAL" policy --checkpoint "$tmp/a/checkpoints/final.ckpt" --episodes 4 --threads 2 --json "$tmp/e.json" > /dev/null
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['task']=='reach' and j['episodes']==4 and j['policy']=='checkpoint', j" "$tmp/e.json"
"$EVAL" policy --checkpoint "$tmp/a/checkpoints/final.ckpt" --stochastic --episodes 2 --threads 2 > /dev/null
# --action-std-scale: 0 leaves the mean actions (the plain evaluation, exactly), 1 the plain sampling
"$EVAL" policy --checkpoint "$tmp/a/checkpoints/final.ckpt" --stochastic --action-std-scale 0 --episodes 4 \
  --threads 2 --json "$tmp/e0.json" > /dev/null
"$EVAL" policy --checkpoint "$tmp/a/checkpoints/final.ckpt" --stochastic --episodes 4 --threads 2 --json "$tmp/s1.json" > /dev/null
"$EVAL" policy --checkpoint "$tmp/a/checkpoints/final.ckpt" --stochastic --action-std-scale 0.5 --episodes 4 \
  --threads 2 --json "$tmp/s05.json" > /dev/null
python3 - "$tmp/e.json" "$tmp/e0.json" "$tmp/s1.json" "$tmp/s05.json" <<'PY' || fail "--action-std-scale"
import json, sys
mean, zero, sampled, half = (json.load(open(f)) for f in sys.argv[1:])
assert zero["mean_return"] == mean["mean_return"] and zero["policy"] == "checkpoint-stochastic-std-x0", zero
assert half["policy"] == "checkpoint-stochastic-std-x0.5" and half["mean_return"] != sampled["mean_return"], half
PY
set +e
"$EVAL" policy --checkpoint "$tmp/a/checkpoints/final.ckpt" --action-std-scale 0.5 --episodes 2 2> "$tmp/err"
rc=$?
set -e
[ $rc -eq 2 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q -- "--action-std-scale needs --stochastic" "$tmp/err" \
  || fail "--action-std-scale without --stochastic: exit $rc, $(cat "$tmp/err")"
head -c 100 "$tmp/a/checkpoints/final.ckpt" > "$tmp/torn.ckpt"
set +e
"$EVAL" policy --checkpoint "$tmp/torn.ckpt" --episodes 2 2> "$tmp/err"
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "torn checkpoint exit $rc"
grep -q "truncated or corrupt" "$tmp/err" || fail "torn message: $(cat "$tmp/err")"
# under a file-size limit the write fails as an error (exit 1, one line), not SIGXFSZ; no .tmp is
# left and the last checkpoint written stays readable
set +e
(ulimit -f 24; exec "$TRAIN" --config "$tmp/cfg.yaml" --set ppo.checkpoint_every=1 --out "$tmp/fsz" --log-level warn) > /dev/null 2> "$tmp/err"
rc=$?
set -e
[ "$rc" -eq 1 ] || fail "file-size limit exit $rc: $(cat "$tmp/err")"
[ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q "error: cannot write .*: File too large" "$tmp/err" \
  || fail "file-size limit message: $(cat "$tmp/err")"
[ -z "$(find "$tmp/fsz" -name '*.tmp')" ] || fail "a failed write left a .tmp: $(find "$tmp/fsz" -name '*.tmp')"
if [ -f "$tmp/fsz/checkpoints/latest.ckpt" ]; then
  "$EVAL" policy --checkpoint "$tmp/fsz/checkpoints/latest.ckpt" --episodes 1 > /dev/null \
    || fail "the checkpoint before the failed write is unreadable"
fi
echo "ok"
