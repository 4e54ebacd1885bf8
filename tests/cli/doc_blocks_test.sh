#!/usr/bin/env bash
# scripts/doc_blocks.py: fills a generated block with its file's bytes, --check names a stale
# block (exit 1) and writes nothing, malformed blocks are refused (exit 2) with nothing written;
# and the repository's own README.md and docs/results.md carry their reports' current bytes.
# Usage: doc_blocks_test.sh <build_dir> <source_dir>
set -euo pipefail
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "doc_blocks_test: $*" >&2; exit 1; }
tool=$src/scripts/doc_blocks.py
mkdir -p "$tmp/r/docs/results"
printf '| a | b |\n|---|---|\n| 1 | 2 |\n' > "$tmp/r/docs/results/t.md"
cat > "$tmp/r/doc.md" <<'MD'
# Title
<!-- generated from docs/results/t.md -->
stale line
<!-- end generated -->
after
MD
rc=0; /usr/bin/python3 "$tool" --check --root "$tmp/r" "$tmp/r/doc.md" 2> "$tmp/err" || rc=$?
[[ $rc -eq 1 ]] && grep -q "the block of docs/results/t.md differs" "$tmp/err" || fail "a stale block passed (rc $rc)"
grep -q "stale line" "$tmp/r/doc.md" || fail "--check wrote"
/usr/bin/python3 "$tool" --root "$tmp/r" "$tmp/r/doc.md" > /dev/null
want=$(printf '# Title\n<!-- generated from docs/results/t.md -->\n| a | b |\n|---|---|\n| 1 | 2 |\n<!-- end generated -->\nafter\n')
[[ $(cat "$tmp/r/doc.md") == "$want" ]] || fail "the block is not the file's bytes: $(cat "$tmp/r/doc.md")"
/usr/bin/python3 "$tool" --check --root "$tmp/r" "$tmp/r/doc.md" || fail "a filled block is stale"
# malformed: exit 2, the file as it was
for bad in '<!-- generated from docs/results/t.md -->\nno end\n' \
           '<!-- generated from docs/results/missing.md -->\n<!-- end generated -->\n' \
           'x\n<!-- end generated -->\n' \
           '<!-- generated from docs/results/t.md -->\n<!-- generated from docs/results/t.md -->\n<!-- end generated -->\n'; do
  printf "$bad" > "$tmp/r/bad.md"
  cp "$tmp/r/bad.md" "$tmp/before"
  rc=0; /usr/bin/python3 "$tool" --root "$tmp/r" "$tmp/r/doc.md" "$tmp/r/bad.md" 2> "$tmp/err" || rc=$?
  [[ $rc -eq 2 && $(wc -l < "$tmp/err") -eq 1 ]] || fail "malformed block not refused with one line (rc $rc): $bad"
  cmp -s "$tmp/r/bad.md" "$tmp/before" || fail "a refused file was written"
done
ls -A "$tmp/r" | grep -q tmp && fail "a temporary file was left"
# the repository's docs carry the committed reports' bytes
/usr/bin/python3 "$tool" --check --root "$src" || fail "README.md or docs/results.md is not its reports' bytes"
echo "doc_blocks_test: ok"
