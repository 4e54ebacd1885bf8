#!/bin/bash
# docs/config-keys.md is what `tdes-train --config-keys` prints: the key table cannot drift from
# the schema it is generated from.
# usage: config_keys_test.sh <build_dir> <source_dir>
set -u
build=$1
src=$2
out=$(mktemp)
trap 'rm -f "$out"' EXIT
"$build/tdes-train" --config-keys >"$out" || { echo "FAIL tdes-train --config-keys"; exit 1; }
grep -q '^| `es.method` | `tdes` |' "$out" || { echo "FAIL no es.method row"; exit 1; }
if ! diff -u "$src/docs/config-keys.md" "$out"; then
  echo "FAIL docs/config-keys.md differs from the schema: regenerate it with"
  echo "  tdes-train --config-keys > docs/config-keys.md"
  exit 1
fi
echo "config keys: docs/config-keys.md matches the schema"
