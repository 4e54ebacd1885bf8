#!/usr/bin/env bash
# The cost of tdes-eval policy --video: the same evaluation with and without a video, repeated and
# interleaved, and the frames per second rendered and encoded (frames / extra wall time).
# Usage: benchmarks/video_benchmark.sh [build_dir] [reps] [size] [task] [episodes]
set -euo pipefail
build=${1:-build}
reps=${2:-3}
size=${3:-640x480}
task=${4:-lift_cube}
episodes=${5:-10}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run=("$build/tdes-eval" --log-level warn policy --task "$task" --policy scripted
     --episodes "$episodes" --seed 5 --threads 1)
now() { date +%s.%N; }
plain=() video=()
for ((r = 0; r < reps; ++r)); do
  t0=$(now)
  "${run[@]}" --json "$tmp/plain.json" > /dev/null
  t1=$(now)
  "${run[@]}" --json "$tmp/video.json" --video "$tmp/v.mp4" --size "$size" > "$tmp/out.txt"
  t2=$(now)
  plain+=("$t0:$t1")
  video+=("$t1:$t2")
done
frames=$(sed -n 's/^video: .* (\([0-9]*\) frames)$/\1/p' "$tmp/out.txt")
/usr/bin/python3 - "$frames" "$size" "$task" "$episodes" "${plain[*]}" "${video[*]}" <<'PY'
import statistics as st, sys
frames, size, task, episodes = int(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4]
span = lambda x: float(x.split(":")[1]) - float(x.split(":")[0])
plain = [span(x) for x in sys.argv[5].split()]
video = [span(x) for x in sys.argv[6].split()]
extra = [v - p for p, v in zip(plain, video)]
fps = [frames / e for e in extra]
sd = lambda xs: st.stdev(xs) if len(xs) > 1 else 0.0
print(f"{task}, {episodes} episodes, 1 thread; video: the first episode, {frames} frames at {size}")
print(f"without --video: {st.mean(plain):.2f} +- {sd(plain):.2f} s; with: {st.mean(video):.2f} +- {sd(video):.2f} s "
      f"({len(plain)} reps)")
print(f"rendered and encoded: {st.mean(fps):.1f} +- {sd(fps):.1f} frames/s; "
      f"--video costs {st.mean(video) / st.mean(plain):.2f}x the evaluation's wall time")
PY
