#!/bin/bash
# scripts/plot.py on small fixtures: every figure is written as a non-empty PNG and SVG, and a
# bad input exits 2 with one line.
# usage: plot_test.sh <build_dir> <source_dir>
set -u
build=$1
src=$2
py=/usr/bin/python3
plot=$src/scripts/plot.py
data=$src/tests/data/stats
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
export MPLCONFIGDIR=$tmp/mpl

# stats JSON from the real tool, small reps
"$build/tdes-eval" --log-level warn stats --results "$data/fixture.csv" --baseline ppo \
  --reps 500 --profile-reps 200 --json "$tmp/stats.json" >/dev/null || { echo "FAIL stats"; exit 1; }

# sampler draws and exact densities of each method from the real tool (the laws live in C++ only)
draws=()
for m in tdes gaussian gaussian_matched uniform truncated_gaussian beta raised_cosine; do
  "$build/tdes-refine" --sample-noise 3000 --set es.method=$m >"$tmp/$m.txt" &&
    "$build/tdes-refine" --law-density 401 --set es.method=$m >"$tmp/$m.json" ||
    { echo "FAIL draws $m"; exit 1; }
  draws+=(--draws "$tmp/$m.txt" --density "$tmp/$m.json")
done

"$py" "$plot" all --out-dir "$tmp/figs" --stats "$tmp/stats.json" --results "$data/fixture.csv" \
  --ppo "$data/ppo_metrics_seed0.jsonl" --es "$data/es_metrics_seed0.jsonl" \
  --ppo "$data/ppo_metrics_seed1.jsonl" --es "$data/es_metrics_seed1.jsonl" \
  "${draws[@]}" --diagnostic "$data/variance_diagnostic.json" \
  >"$tmp/out" 2>"$tmp/err" || { echo "FAIL plot.py all:"; cat "$tmp/err"; fail=1; }
for fig in performance_profiles per_run_success learning_curves sampler_histograms \
    variance_reduction; do
  for ext in png svg; do
    f=$tmp/figs/$fig.$ext
    if [[ ! -s $f ]]; then
      echo "FAIL missing or empty $fig.$ext"; fail=1
    fi
  done
  # a real PNG, not just bytes
  head -c 8 "$tmp/figs/$fig.png" 2>/dev/null | od -An -tx1 | grep -q "89 50 4e 47" ||
    { echo "FAIL $fig.png is not a PNG"; fail=1; }
done

# a single subcommand with its own stem, and PPO-only curves
"$py" "$plot" curves --ppo "$data/ppo_metrics_seed0.jsonl" --out "$tmp/one/curves" >/dev/null ||
  { echo "FAIL curves PPO only"; fail=1; }
[[ -s $tmp/one/curves.png && -s $tmp/one/curves.svg ]] || { echo "FAIL curves files"; fail=1; }

# study curves of a committed study piece (pretraining, four arms, their test evaluations) and of
# a pretraining failure (no arm)
piece=$src/docs/results/study/open_drawer/seed0
mkdir -p "$tmp/failed/seed9"
cp -r "$piece/pretrain" "$tmp/failed/seed9/"
"$py" "$plot" study-curves --piece "$piece" --piece "$tmp/failed/seed9" --out "$tmp/one/study" >/dev/null ||
  { echo "FAIL study-curves"; fail=1; }
[[ -s $tmp/one/study.png && -s $tmp/one/study.svg ]] || { echo "FAIL study-curves files"; fail=1; }
grep -q "test success at its end" "$tmp/one/study.svg" && grep -q "pretraining failure" "$tmp/one/study.svg" ||
  { echo "FAIL study-curves draws no arm's test success or no failure panel"; fail=1; }

# bad inputs: exit 2, one line
expect_bad() {
  local name=$1 want=$2
  shift 2
  "$py" "$plot" "$@" >/dev/null 2>"$tmp/err"
  local rc=$?
  if [[ $rc -ne 2 || $(wc -l <"$tmp/err") -ne 1 ]] || ! grep -qF -- "$want" "$tmp/err"; then
    echo "FAIL $name: rc $rc, wanted '$want':"; cat "$tmp/err"; fail=1
  fi
}
printf '0.001\n0.5\n' >"$tmp/wide.txt"
expect_bad too_wide "exceeds sigma" sampler --draws "$tmp/wide.txt" --density "$tmp/tdes.json" \
  --out "$tmp/x"
expect_bad no_density "1 --draws files but 0 --density files" sampler --draws "$tmp/wide.txt" \
  --out "$tmp/x"
expect_bad not_density "expected 'tdes-law-density'" sampler --draws "$tmp/tdes.txt" \
  --density "$tmp/stats.json" --out "$tmp/x"
expect_bad missing "cannot read $tmp/none.json" variance --diagnostic "$tmp/none.json" --out "$tmp/x"
expect_bad mismatch "2 --ppo files but 1 --es files" curves --ppo "$data/ppo_metrics_seed0.jsonl" \
  --ppo "$data/ppo_metrics_seed1.jsonl" --es "$data/es_metrics_seed0.jsonl" --out "$tmp/x"
printf '{"generation": 0, "env_steps": 10, "sigma": 0.01}\n' >"$tmp/local_es.jsonl"
expect_bad stage_local "ES env_steps must count the whole pipeline" curves \
  --ppo "$data/ppo_metrics_seed0.jsonl" --es "$tmp/local_es.jsonl" --out "$tmp/x"

expect_bad no_pretrain "$tmp/failed/pretrain: no metrics.jsonl(.gz)" study-curves --piece "$tmp/failed" --out "$tmp/x"
cp -r "$piece" "$tmp/broken"
echo '{}' >"$tmp/broken/tdes/eval.json"
expect_bad no_success "$tmp/broken/tdes/eval.json: missing 'success_rate'" study-curves --piece "$tmp/broken" \
  --out "$tmp/x"

[[ $fail -eq 0 ]] && echo "plot.py: all checks passed"
exit $fail
