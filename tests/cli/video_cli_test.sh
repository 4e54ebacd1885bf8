#!/usr/bin/env bash
# tdes-eval policy --video and tdes-eval render, headless: the eval JSON is the same with and
# without --video, the MP4 is H.264 (yuv420p) with one frame per env step, the PNG is a picture of
# the asked size, bad input exits 2 with one line and leaves no file, a missing encoder or EGL
# vendor exits 1 naming the Debian package.
# Usage: video_cli_test.sh <build_dir> <source_dir>
set -euo pipefail
EVAL=$1/tdes-eval
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "video_cli_test: $*" >&2; exit 1; }
run=(policy --task lift_cube --policy scripted --episodes 3 --seed 5 --threads 1 --diagnose)

"$EVAL" "${run[@]}" --json "$tmp/plain.json" > /dev/null
"$EVAL" "${run[@]}" --json "$tmp/video.json" --video "$tmp/v.mp4" --video-episodes 2 \
  --size 128x96 > "$tmp/out.txt"
grep -q "^video: $tmp/v.mp4 (500 frames)$" "$tmp/out.txt" || fail "video line: $(cat "$tmp/out.txt")"
/usr/bin/python3 - "$tmp/plain.json" "$tmp/video.json" <<'PY' || fail "the eval JSON changed with --video"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for r in (a, b):  # timing is the one thing that differs between any two runs
    del r["wall_seconds"], r["steps_per_second"]
assert a == b, (a, b)
assert a["env_steps"] == 750 and "diagnostics" in a, a
PY
probe=$(ffprobe -v error -select_streams v:0 -count_frames \
  -show_entries stream=codec_name,pix_fmt,width,height,nb_read_frames,avg_frame_rate \
  -of default=noprint_wrappers=1 "$tmp/v.mp4")
for want in codec_name=h264 pix_fmt=yuv420p width=128 height=96 nb_read_frames=500 avg_frame_rate=50/1; do
  grep -qx "$want" <<<"$probe" || fail "ffprobe: want $want, got: $probe"
done

# a picture of the expert's last step
"$EVAL" render --task reach --policy scripted --size 160x120 --out "$tmp/s.png" > /dev/null
probe=$(ffprobe -v error -show_entries stream=codec_name,width,height -of default=noprint_wrappers=1 "$tmp/s.png")
[[ $probe == $'codec_name=png\nwidth=160\nheight=120' ]] || fail "render PNG: $probe"

# bad input: exit 2, one line, nothing written
expect_usage() {
  local out=$1
  shift
  set +e
  "$EVAL" "$@" > /dev/null 2> "$tmp/err.txt"
  local rc=$?
  set -e
  [[ $rc == 2 ]] || fail "$* exited $rc, expected 2: $(cat "$tmp/err.txt")"
  [[ $(wc -l < "$tmp/err.txt") == 1 ]] || fail "$* printed more than one line: $(cat "$tmp/err.txt")"
  [[ ! -e $out ]] || fail "$* left $out behind"
}
quick=(policy --task reach --policy zero --episodes 1)
expect_usage "$tmp/b.mp4" "${quick[@]}" --video "$tmp/b.mp4" --camera nope
grep -q "unknown camera 'nope' (valid: overview)" "$tmp/err.txt" || fail "camera message: $(cat "$tmp/err.txt")"
expect_usage "$tmp/b.mp4" "${quick[@]}" --video "$tmp/b.mp4" --size 0x480
expect_usage "$tmp/b.mp4" "${quick[@]}" --video "$tmp/b.mp4" --size 8192x480
expect_usage "$tmp/b.mp4" "${quick[@]}" --video "$tmp/b.mp4" --size 321x240
expect_usage "$tmp/b.mp4" "${quick[@]}" --video "$tmp/b.mp4" --video-episodes 0
expect_usage "$tmp/no/b.mp4" "${quick[@]}" --video "$tmp/no/b.mp4"
expect_usage "$tmp/b.png" render --task reach --out "$tmp/b.png" --camera nope
expect_usage "$tmp/b.png" render --task reach --out "$tmp/b.png" --size 0x0
expect_usage "$tmp/b.png" render --task reach --out "$tmp/b.png" --step 999
expect_usage "$tmp/no/b.png" render --task reach --out "$tmp/no/b.png"
[[ -z $(ls -A "$tmp" | grep -v -E '^(plain.json|video.json|v.mp4|s.png|out.txt|err.txt)$') ]] ||
  fail "stray files: $(ls -A "$tmp")"

# no encoder, no EGL vendor: exit 1 naming the package
set +e
PATH=/nonexistent "$EVAL" "${quick[@]}" --video "$tmp/c.mp4" > /dev/null 2> "$tmp/err.txt"
rc=$?
__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json "$EVAL" render --task reach --out "$tmp/c.png" \
  > /dev/null 2> "$tmp/err2.txt"
rc2=$?
set -e
[[ $rc == 1 ]] && grep -q "install Debian's ffmpeg" "$tmp/err.txt" || fail "no ffmpeg: rc $rc, $(cat "$tmp/err.txt")"
[[ $rc2 == 1 ]] && grep -q "install Debian's libegl-mesa0" "$tmp/err2.txt" ||
  fail "no EGL vendor: rc $rc2, $(cat "$tmp/err2.txt")"
[[ ! -e $tmp/c.mp4 && ! -e $tmp/c.png ]] || fail "a failed run left a file"
echo "video_cli_test: ok"
