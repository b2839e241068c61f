#!/usr/bin/env bash
# Builds and runs easecam_bench (tests/bench/easecam_bench.cpp): ms per frame of the per-frame
# pipeline at 160x120, 320x240 and 640x480 (window and full-frame modes), Mpixel/s, the engine's
# footprint, and OpenCV's DIS/Farneback on the same frames in the same run when libopencv-dev is
# installed (scripts/install-deps.sh --with-opencv).
#   scripts/bench.sh                 print the tables (Markdown) to standard output
#   scripts/bench.sh --write-docs    also put them in docs/performance.md
# Other arguments go to easecam_bench (e.g. --reps 3 --sizes 160x120).
set -euo pipefail
cd "$(dirname "$0")/.."
write_docs=0
args=()
for a in "$@"; do
  if [ "$a" = --write-docs ]; then write_docs=1; else args+=("$a"); fi
done
cmake --preset default >/dev/null
cmake --build --preset default -j2 --target easecam_bench
out=build/bench.md
build/tests/easecam_bench "${args[@]}" | tee "$out"
if [ "$write_docs" -eq 1 ]; then
  scripts/splice-block.sh docs/performance.md bench "$out"
  echo "bench.sh: docs/performance.md updated (the README's one line on performance is by hand)"
fi
