#!/usr/bin/env bash
# Every MJCF file in assets/franka loads in MuJoCo 2.2.2 (mujoco-testxml) with no error or warning.
# Usage: assets_test.sh <build_dir> <source_dir>
set -euo pipefail
src=$(cd "$2" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"  # testxml writes its round-trip files into the working directory
status=0
for xml in "$src"/assets/franka/*.xml; do
  if ! mujoco-testxml "$xml" > out.txt 2>&1 || grep -qiE "error|warning" out.txt || [[ -s MUJOCO_LOG.TXT ]]; then
    echo "assets_test: $(basename "$xml") does not load cleanly:" >&2
    cat out.txt MUJOCO_LOG.TXT 2>/dev/null >&2
    status=1
  fi
  rm -f MUJOCO_LOG.TXT
done
[[ $status -eq 0 ]] && echo "assets_test: ok"
exit $status
