#!/usr/bin/env bash
# The committed studies' reports are what today's code makes of their committed pieces: every study
# folder (docs/results/*/study.json), copied to another path as a fresh clone would have it and
# regenerated there by scripts/sweep --report-only, equals the committed folder file for file, byte
# for byte (tables, statistics, figures). A change to the report code, the statistics or the plots
# therefore ships with the reports it rewrites.
# Usage: committed_reports_test.sh <build_dir> <source_dir>
set -euo pipefail
build=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "committed_reports_test: $*" >&2; exit 1; }
export MPLCONFIGDIR=$tmp/mpl
if [[ -n ${TDES_SANITIZED:-} ]]; then
  echo "committed_reports_test: skipped under the sanitizers (the default suite runs it)"
  exit 0
fi

studies=0
for spec in "$src"/docs/results/*/study.json; do
  [[ -e $spec ]] || continue
  dir=$(dirname "$spec")
  name=$(basename "$dir")
  git -C "$src" ls-files --error-unmatch "$spec" >/dev/null 2>&1 || continue  # not committed
  mkdir -p "$tmp/$name"
  # the committed files only: a piece being copied in by a running study is not the study's yet
  git -C "$src" ls-files -z -- "docs/results/$name" | (cd "$src" && xargs -0 cp --parents -t "$tmp/$name")
  copy=$tmp/$name/docs/results/$name
  "$src/scripts/sweep" --study "$copy" --report-only --build "$build" > "$tmp/$name.log" 2>&1 \
    || { cat "$tmp/$name.log"; fail "$name: --report-only failed"; }
  changed=$(cd "$copy" && git -C "$src" ls-files -- "docs/results/$name" | sed "s|^docs/results/$name/||" |
            while read -r f; do cmp -s "$f" "$src/docs/results/$name/$f" || echo "$f"; done)
  new=$(cd "$copy" && find . -type f | sed 's|^\./||' | sort |
        while read -r f; do git -C "$src" ls-files --error-unmatch "docs/results/$name/$f" >/dev/null 2>&1 || echo "$f"; done)
  if [[ -n $changed || -n $new ]]; then
    fail "docs/results/$name is not what scripts/study --dir docs/results/$name --report-only makes" \
      "of its pieces; rerun that and commit.${changed:+ Differs: ${changed//$'\n'/ }.}${new:+ Not committed: ${new//$'\n'/ }.}"
  fi
  studies=$((studies + 1))
done
((studies > 0)) || fail "no committed study folder under docs/results/"
echo "committed_reports_test: ok ($studies studies)"
