#!/bin/bash
# scripts/compare_runs.py: two folders whose results agree compare equal whatever their wall times,
# revisions and paths; a changed number, in any file kind, or a missing file is reported (exit 1).
# usage: compare_runs_test.sh <build_dir> <source_dir>
set -u
src=$2
py=/usr/bin/python3
tool=$src/scripts/compare_runs.py
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
# a run folder: summary JSON, metrics JSONL, results CSV, a CBOR checkpoint, a config
make_run() {  # dir wall revision return
  "$py" - "$@" <<'PY'
import cbor2, json, os, sys
d, wall, rev, ret = sys.argv[1], float(sys.argv[2]), sys.argv[3], float(sys.argv[4])
os.makedirs(f"{d}/seed0/checkpoints", exist_ok=True)
json.dump({"return": ret, "wall_seconds": wall, "source_revision": rev,
           "checkpoint": f"{os.path.abspath(d)}/seed0/checkpoints/final.ckpt"},
          open(f"{d}/seed0/summary.json", "w"))
with open(f"{d}/seed0/metrics.jsonl", "w") as f:
    for g in range(3):
        f.write(json.dumps({"generation": g, "center_return": ret + g, "update_norm": ret,
                            "generation_seconds": wall, "steps_per_second": 1 / wall}) + "\n")
with open(f"{d}/results.csv", "w") as f:
    f.write(f"task,seed,mean_return,wall_seconds\nreach,0,{ret},{wall}\n")
open(f"{d}/seed0/checkpoints/final.ckpt", "wb").write(cbor2.dumps(
    {"actor": {"params": [ret, 2.0]}, "build": {"revision": rev}, "checksum": hash(rev) & 0xffff}))
open(f"{d}/seed0/config.yaml", "w").write("task: reach\nseed: 0\n")
PY
}
expect() {  # name want_rc want_text args...
  local name=$1 want=$2 text=$3; shift 3
  "$py" "$tool" "$@" >"$tmp/out" 2>&1
  local rc=$?
  if [[ $rc -ne $want ]] || ! grep -qF -- "$text" "$tmp/out"; then
    echo "FAIL $name: rc $rc (wanted $want), wanted '$text':"; cat "$tmp/out"; fail=1
  fi
}
make_run "$tmp/a" 1.5 aaaa 3.25
make_run "$tmp/b" 9.0 bbbb-dirty 3.25
expect same 0 "5 files compared" "$tmp/a" "$tmp/b"
expect same_count 0 ": 0 differ" "$tmp/a" "$tmp/b"
make_run "$tmp/c" 1.5 aaaa 3.5
expect changed 1 ": 4 differ" "$tmp/a" "$tmp/c"
expect changed_ckpt 1 "seed0/checkpoints/final.ckpt: /actor/params[0]" "$tmp/a" "$tmp/c"
expect changed_jsonl 1 "seed0/metrics.jsonl: [0]/center_return" "$tmp/a" "$tmp/c"
# a key is volatile by its whole words only: update_norm holds no date, nor episodes_per_candidate a pid
expect changed_words 1 "[0]/update_norm" "$tmp/a" "$tmp/c"
rm "$tmp/b/seed0/config.yaml"
expect missing 1 "seed0/config.yaml: missing from NEW" "$tmp/a" "$tmp/b"
expect not_a_folder 2 "is not a folder" "$tmp/a" "$tmp/none"
[[ $fail -eq 0 ]] && echo "compare_runs.py: all checks passed"
exit $fail
