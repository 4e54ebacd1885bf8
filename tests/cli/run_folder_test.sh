#!/usr/bin/env bash
# Run folders end to end: --force replaces only a run folder of the same kind, never the working
# directory, never the folder holding tdes-refine's --from, and only once the new run has
# validated (a failing run leaves the old folder as it was); a live run owns its folder (a second
# run into it exits 2 naming the holder's pid); --out under a file, too long a name and --resume
# of the other tool's folder exit 2 with one line.
# usage: run_folder_test.sh BUILD_DIR SOURCE_DIR
set -uo pipefail
build=$1
src=$2
train=$build/tdes-train
refine=$build/tdes-refine
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cfg=$src/configs/smoke/reach.yaml

# every bad case: exit 2, one stderr line holding $2
expect2() {
  local name=$1 want=$2; shift 2
  "$@" > "$work/out.txt" 2> "$work/err.txt"
  local rc=$?
  [ $rc -eq 2 ] || fail "$name: exit $rc, expected 2 ($(cat "$work/err.txt"))"
  [ "$(wc -l < "$work/err.txt")" -eq 1 ] || fail "$name: expected one stderr line, got: $(cat "$work/err.txt")"
  grep -q -- "$want" "$work/err.txt" || fail "$name: message: $(cat "$work/err.txt")"
}

# a folder of someone's own files is never replaced
mkdir -p "$work/mine"
echo precious > "$work/mine/thesis.tex"
expect2 "force on a user folder" "is not a tdes-train run folder" \
  "$train" --config "$cfg" --out "$work/mine" --force
[ "$(cat "$work/mine/thesis.tex")" = precious ] || fail "--force touched a user folder"

"$train" --config "$cfg" --out "$work/ppo" --log-level warn > /dev/null || fail "tdes-train"
[ -f "$work/ppo/tdes-run.json" ] || fail "no marker in the run folder"
ckpt=$work/ppo/checkpoints/final.ckpt

# the working directory (or a folder holding it) is never replaced
(cd "$work/ppo" && expect2 "force on ." "is the working directory" "$train" --config "$cfg" --out . --force) || exit 1
(cd "$work/ppo/checkpoints" && expect2 "force on .." "is the working directory or holds it" \
  "$train" --config "$cfg" --out .. --force) || exit 1
[ -f "$ckpt" ] || fail "--force on the working directory deleted it"

# the new run's inputs are validated before the old folder is touched
expect2 "force with a bad config" "ppo.epochs" \
  "$train" --config "$cfg" --set ppo.epochs=0 --out "$work/ppo" --force
[ -f "$ckpt" ] || fail "a failing --force run deleted the old run"
TDES_ASSET_DIR=$work/nowhere expect2 "force with missing assets" "missing asset" \
  "$train" --config "$cfg" --out "$work/ppo" --force
[ -f "$ckpt" ] || fail "a --force run that failed to start deleted the old run"
ls -a "$work" | grep -q replaced && fail "a failed --force left the old folder aside"

# a refine run never replaces the folder of its own --from, nor a train run folder
"$refine" --config "$cfg" --from "$ckpt" --out "$work/es" --log-level warn > /dev/null || fail "tdes-refine"
mkdir -p "$work/es/parent"
cp "$ckpt" "$work/es/parent/p.ckpt"
expect2 "refine force over its --from" "which this run reads" \
  "$refine" --config "$cfg" --from "$work/es/parent/p.ckpt" --out "$work/es" --force
[ -f "$work/es/parent/p.ckpt" ] || fail "--force deleted the checkpoint being refined"
expect2 "refine force over a train folder" "it is a tdes-train run folder" \
  "$refine" --config "$cfg" --from "$ckpt" --out "$work/ppo" --force
[ -f "$ckpt" ] || fail "tdes-refine --force replaced a train run folder"
# --resume of the other tool's folder
expect2 "train --resume of a refine folder" "is a tdes-refine run folder, not a tdes-train one" \
  "$train" --resume --out "$work/es"
expect2 "refine --resume of a train folder" "is a tdes-train run folder, not a tdes-refine one" \
  "$refine" --resume --out "$work/ppo"
# the same without the markers (folders made before them): the checkpoints tell
cp -r "$work/es" "$work/es_old" && rm "$work/es_old/tdes-run.json" "$work/es_old/refine.log"
expect2 "train --resume of an unmarked refine folder" "is a 'es' checkpoint, not a PPO one" \
  "$train" --resume --out "$work/es_old"
cp -r "$work/ppo" "$work/ppo_old" && rm "$work/ppo_old/tdes-run.json" "$work/ppo_old/train.log"
expect2 "refine --resume of an unmarked train folder" "is not a refinement checkpoint" \
  "$refine" --resume --out "$work/ppo_old"

# --force on a run folder of the same kind replaces it and leaves nothing beside it
echo stale > "$work/ppo/stale.txt"
"$train" --config "$cfg" --out "$work/ppo" --force --log-level warn > /dev/null || fail "--force rerun"
[ ! -e "$work/ppo/stale.txt" ] || fail "--force kept the old folder's files"
[ -f "$ckpt" ] || fail "--force rerun wrote no checkpoint"
ls -a "$work" | grep -q replaced && fail "--force left the old folder beside the new one"

# a live run owns its folder
cat > "$work/long.yaml" <<'YAML'
task: reach
threads: 1
env: {num_envs: 8}
budget: {total_env_steps: 100000000, handoff: {enabled: false}}
ppo: {epochs: 1, minibatches: 1, actor: {hidden: [8]}, critic: {hidden: [8]}, checkpoint_every: 1}
YAML
"$train" --config "$work/long.yaml" --out "$work/live" --log-level warn > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 400); do
  [ -f "$work/live/checkpoints/latest.ckpt" ] && break
  sleep 0.05
done
for flags in "" "--force" "--resume"; do
  # shellcheck disable=SC2086
  expect2 "second run ($flags) into a live run's folder" "in use by a live run (pid $pid" \
    "$train" --config "$work/long.yaml" --out "$work/live" $flags
done
kill -TERM $pid
wait $pid
rc=$?
[ $rc -eq 143 ] || fail "the live run exited $rc after SIGTERM"
[ -f "$work/live/checkpoints/latest.ckpt" ] || fail "a refused second run damaged the live run"

# --out that cannot be a folder
echo x > "$work/file"
expect2 "out under a file" "which is a file, not a folder" "$train" --config "$cfg" --out "$work/file/run"
expect2 "out name too long" "bytes long" "$train" --config "$cfg" --out "$work/$(printf 'a%.0s' $(seq 1 300))"
echo "run folder checks passed"
