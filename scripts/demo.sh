#!/usr/bin/env bash
# The main job, end to end on this machine (README "Quick start"):
#   1. a recorded take: a rendered hand gesture with known timing (or your own: DEMO_Y4M=file.y4m);
#   2. the appliance in simulation: easecamd records it from a scripted button press, analyses
#      and stores it, and serves its pseudo-terminal link;
#   3. the operator's host tool: finds the take over the link, pulls it into a library, and
#      exports its curve (glTF for Blender and any glTF viewer, Maya .anim, CSV) plus a plot;
#   4. how to see the take in the web page (easecam serve, docs/web.md).
# Output goes to ${DEMO_OUT:-out/demo}. Installs what it needs first (scripts/install-deps.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${DEMO_OUT:-out/demo}"
scripts/install-deps.sh
cmake --preset default >/dev/null
cmake --build --preset default -j"$(nproc)" >/dev/null
B=build
rm -rf "$out"
mkdir -p "$out"
y4m="${DEMO_Y4M:-$out/gesture.y4m}"
if [ -z "${DEMO_Y4M:-}" ]; then
  $B/tests/easecam_synth -o "$y4m" --truth "$out/truth.json" --ease inout --dx 70 --frames 20,45,20
fi
printf '# press before the gesture, press again after it\nf1 press\nf2 release\nf80 press\nf81 release\n' > "$out/take.btn"
link="$out/easecam.pty"
$B/firmware/easecamd --sim --frames "$y4m" --button "$out/take.btn" --link "$link" \
    --store "$out/device-store" --stay > "$out/easecamd.log" 2>&1 &
daemon=$!
trap 'kill $daemon 2>/dev/null || true' EXIT
for _ in $(seq 100); do [ -e "$link" ] && grep -q "stored\|take" "$out/easecamd.log" && break; sleep 0.2; done
sleep 1
export EASECAM_PORT="$link"
$B/host_tool/easecam info
$B/host_tool/easecam list
$B/host_tool/easecam pull --frames -L "$out/library"
take=$(ls -d "$out"/library/takes/take-* | head -n 1)
$B/host_tool/easecam curve "$take"
$B/host_tool/easecam export "$take" --format gltf --from 0,0,0 --to 2,0.5,0 --fps 24 -o "$out/move.gltf"
$B/host_tool/easecam export "$take" --format maya --from 0 --to 10 -o "$out/move.anim"
$B/host_tool/easecam export "$take" --format csv --from 0 --to 1 -o "$out/move.csv"
$B/host_tool/easecam plot "$take" -o "$out/take.svg"
echo "demo: pulled $take; wrote $out/move.gltf, move.anim, move.csv and take.svg"
echo "demo: to see the take in a web page: $B/host_tool/easecam serve -L $out/library"
echo "demo:   then open http://127.0.0.1:8421/ (Ctrl-C stops the server; docs/web.md)"
