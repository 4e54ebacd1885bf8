#!/usr/bin/env bash
# tdes-eval tasks / policy: the task listing, the eval JSON, and bad input (one line, exit 2).
# Usage: eval_cli_test.sh <build_dir> <source_dir>
set -euo pipefail
EVAL=$1/tdes-eval
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "eval_cli_test: $*" >&2; exit 1; }

# --version needs no subcommand and names what the numbers depend on
[[ $("$EVAL" --version) == "tdes-eval "*" (MuJoCo 2.2.2, built for x86_64"*")" ]] || fail "--version: $("$EVAL" --version)"

"$EVAL" tasks > "$tmp/tasks.txt"
"$EVAL" tasks --json > "$tmp/tasks.json"
/usr/bin/python3 - "$tmp/tasks.json" <<'PY' || fail "tasks --json"
import json, sys
tasks = {t["name"]: t for t in json.load(open(sys.argv[1]))}
assert {"reach", "lift_cube", "open_drawer", "peg_insert"} <= set(tasks), tasks.keys()
assert (tasks["lift_cube"]["obs_dim"], tasks["open_drawer"]["obs_dim"], tasks["peg_insert"]["obs_dim"]) == (36, 31, 19)
assert tasks["lift_cube_rel"]["obs_dim"] == 39
for t in tasks.values():
    for key in ("physics_dt", "decimation", "control_dt", "episode_steps", "action_dim"):
        assert key in t, key
    assert abs(t["control_dt"] - t["physics_dt"] * t["decimation"]) < 1e-12
    assert sum(x["dim"] for x in t["observation_terms"]) == t["obs_dim"]
    assert sum(x["dim"] for x in t["action_terms"]) == t["action_dim"]
PY

"$EVAL" policy --task reach --policy scripted --episodes 6 --seed 3 --threads 2 --json "$tmp/r.json" > /dev/null
/usr/bin/python3 - "$tmp/r.json" <<'PY' || fail "policy --json fields"
import json, sys
r = json.load(open(sys.argv[1]))
keys = ["task", "policy", "episodes", "seed", "success_rate", "success_any_rate", "mean_return",
        "std_return", "mean_length", "env_steps", "wall_seconds", "steps_per_second", "unstable_resets"]
assert all(k in r for k in keys), set(keys) - set(r)
assert r["episodes"] == 6 and r["env_steps"] == 6 * 250 and r["success_rate"] == 1.0, r
per = r["per_episode"]
assert per["success"] == [1] * 6 and len(per["success_any"]) == 6, per
assert abs(sum(per["return"]) / 6 - r["mean_return"]) < 1e-12, per
PY

# --diagnose: the task's quantities in the JSON and a table on stdout
"$EVAL" policy --task reach --policy scripted --episodes 4 --seed 3 --threads 2 --diagnose \
  --json "$tmp/d.json" > "$tmp/d.out"
grep -q "tcp_target_distance_m" "$tmp/d.out" || fail "--diagnose printed no table: $(cat "$tmp/d.out")"
/usr/bin/python3 - "$tmp/d.json" "$tmp/r.json" <<'PY' || fail "policy --diagnose JSON"
import json, sys
d, plain = (json.load(open(f)) for f in sys.argv[1:])
assert "diagnostics" not in plain
t = d["diagnostics"]["tcp_target_distance_m"]
assert set(t) == {"mean", "min", "max", "final_mean"}, t
assert d["success_rate"] == 1.0 and t["final_mean"] < 0.02 <= t["max"], t
PY

# bad input: exit 2, exactly one line on stderr, naming the problem
expect_usage() {
  local what=$1 pattern=$2
  shift 2
  set +e
  "$@" > /dev/null 2> "$tmp/err"
  local rc=$?
  set -e
  [[ $rc -eq 2 ]] || fail "$what: exit $rc, expected 2"
  [[ $(wc -l < "$tmp/err") -eq 1 ]] || fail "$what: expected one line, got: $(cat "$tmp/err")"
  grep -q -- "$pattern" "$tmp/err" || fail "$what: '$pattern' not in: $(cat "$tmp/err")"
}
expect_usage "unknown task" "valid: reach, lift_cube" "$EVAL" policy --task nope --policy zero
expect_usage "unknown policy" "valid: scripted, zero" "$EVAL" policy --task reach --policy magic
expect_usage "zero episodes" "episodes" "$EVAL" policy --task reach --episodes 0
expect_usage "no subcommand" "error" "$EVAL"
TDES_ASSET_DIR=$tmp/nowhere expect_usage "missing asset" "missing asset" \
  "$EVAL" policy --task reach --policy zero --episodes 1
# bounded threads, finite noise scale, files that are not checkpoints
expect_usage "too many threads" "--threads = 10000: expected 0 (all cores) to" \
  "$EVAL" policy --task reach --policy zero --episodes 1 --threads 10000
expect_usage "infinite noise scale" "finite value" \
  "$EVAL" policy --task reach --stochastic --action-std-scale inf
expect_usage "a folder as checkpoint" "is a folder, expected a checkpoint file" \
  "$EVAL" policy --checkpoint "$tmp"
/usr/bin/python3 -c "import sys; sys.stdout.buffer.write(b'\\xa1\\x61x' + b'\\x81' * 300000 + b'\\x00')" > "$tmp/deep.ckpt"
expect_usage "a deeply nested checkpoint" "nested deeper than 64 levels" \
  "$EVAL" policy --checkpoint "$tmp/deep.ckpt"
echo "eval_cli_test: ok"
