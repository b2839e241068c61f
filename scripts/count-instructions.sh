#!/usr/bin/env bash
# Deterministic instruction counts per frame of the benchmark's work (tests/bench/easecam_count.cpp:
# the same gesture as scripts/bench.sh, its steady-state frames marked), and from them projected
# frames per second on the boards (docs/performance.md, "Instruction counts and the board
# projection"). A benchmark, not a test: a full run takes several minutes.
#   x86-64:  valgrind --tool=callgrind (Debian's valgrind) on the default preset's easecam_count
#   aarch64: the aarch64 preset's easecam_count under qemu-aarch64 with an instruction-counting
#            plugin (tests/bench/qemu_insn_count.cpp, built here with the host g++)
#   DIS ULTRAFAST: OpenCV's, counted the same way on x86-64 when the default build found OpenCV
#            (scripts/install-deps.sh --with-opencv); not on aarch64 (no arm64 OpenCV here)
# Usage: scripts/count-instructions.sh [--sizes "160x120 320x240 640x480"] [--flows "patch dense"]
#        [--frames N] [--no-aarch64] [--no-dis] [--write-docs]
#   --flows        window mode's flow evaluations to count (FlowConfig::evaluation), a row each
#   --frames N     count N steady-state frames a size instead of all of them (faster, rougher)
#   --no-aarch64   skip the aarch64 build and count (it is built on first use: the aarch64 preset)
#   --write-docs   also put the table in docs/performance.md (block "counts")
# Projection: fps = clock x IPC / (aarch64 instructions per frame); see ipc_* below.
set -euo pipefail
cd "$(dirname "$0")/.."

sizes="160x120 320x240 640x480" flows="patch dense" frames=0 aarch64=1 dis=1 write_docs=0
while [ $# -gt 0 ]; do
  case "$1" in
    --sizes) sizes="$2"; shift ;;
    --flows) flows="$2"; shift ;;
    --frames) frames="$2"; shift ;;
    --no-aarch64) aarch64=0 ;;
    --no-dis) dis=0 ;;
    --write-docs) write_docs=1 ;;
    -h|--help) sed -n '2,18p' "$0"; exit 0 ;;
    *) echo "count-instructions: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[[ "$frames" =~ ^[0-9]+$ ]] || { echo "count-instructions: --frames $frames: expected a count" >&2; exit 2; }

# The projection's assumptions (docs/performance.md says where they come from). IPC: sustained
# instructions per cycle on this integer, load-heavy code; the range is printed too.
ipc_a53=0.8 ipc_a53_lo=0.6 ipc_a53_hi=1.0 clock_a53=1.0e9   # Pi Zero 2 W: 4x Cortex-A53, 1 GHz
ipc_a72=1.5 ipc_a72_lo=1.2 ipc_a72_hi=1.8 clock_a72=1.5e9   # Pi 4: 4x Cortex-A72, 1.5 GHz
# aarch64/x86-64 instruction ratio used when there is no aarch64 count: measured on the first
# window row when the aarch64 count ran, else this (window mode at 160x120 on main at a55fa87:
# patch 34.14 M / 43.34 M = 0.79, dense 45.62 M / 55.36 M = 0.82).
default_ratio=0.80

command -v valgrind >/dev/null || { echo "count-instructions: valgrind missing (scripts/install-deps.sh)" >&2; exit 2; }
cmake --preset default >/dev/null
cmake --build --preset default -j2 --target easecam_count >/dev/null
native=build/tests/easecam_count
frame_args=()
[ "$frames" -eq 0 ] || frame_args=(--frames "$frames")

if [ "$aarch64" -eq 1 ]; then
  if ! command -v qemu-aarch64 >/dev/null || ! command -v aarch64-linux-gnu-g++ >/dev/null; then
    echo "count-instructions: no qemu-aarch64 or aarch64 g++ (scripts/install-deps.sh --with-cross): aarch64 skipped" >&2
    aarch64=0
  else
    cmake --preset aarch64 >/dev/null
    cmake --build --preset aarch64 --target easecam_count >/dev/null
    plugin=build/qemu-insn-count.so
    if [ ! -f "$plugin" ] || [ tests/bench/qemu_insn_count.cpp -nt "$plugin" ]; then
      g++ -std=c++17 -O2 -shared -fPIC -Wall -Wextra -Werror -o "$plugin" tests/bench/qemu_insn_count.cpp
    fi
    qemu_prefix=/
    [ -e /lib/ld-linux-aarch64.so.1 ] || qemu_prefix=/usr/aarch64-linux-gnu
  fi
fi
have_dis=0
if [ "$dis" -eq 1 ]; then
  if "$native" --method dis --frames 1 >/dev/null 2>&1; then have_dis=1
  else echo "count-instructions: DIS skipped: $("$native" --method dis --frames 1 2>&1 | tail -1)" >&2; fi
fi

out_dir=$(mktemp -d)
trap 'rm -rf "$out_dir"' EXIT
# counted_frames LOG: the frame count easecam_count printed.
counted_frames() { sed -n 's/^counted: \([0-9]*\) frames.*/\1/p' "$1"; }
# x86 METHOD SIZE [FLOW]: instructions per frame under callgrind.
x86() {
  local log="$out_dir/$1-$2-${3:-default}.log" cg="$out_dir/$1-$2-${3:-default}.cg"
  valgrind --tool=callgrind --instr-atstart=no --collect-atstart=no --callgrind-out-file="$cg" \
    "$native" --method "$1" --size "$2" --flow "${3:-default}" "${frame_args[@]}" > "$log" 2> "$log.err" ||
    { cat "$log.err" >&2; echo "count-instructions: callgrind run failed ($1 $2)" >&2; exit 1; }
  local total n
  total=$(sed -n 's/^totals: *\([0-9]*\).*/\1/p' "$cg")
  n=$(counted_frames "$log")
  [ -n "$total" ] && [ -n "$n" ] || { echo "count-instructions: no count from callgrind ($1 $2)" >&2; exit 1; }
  echo $((total / n))
}
# a64 METHOD SIZE [FLOW]: instructions per frame under qemu-aarch64 with the plugin.
a64() {
  local log="$out_dir/a64-$1-$2-${3:-default}.log"
  qemu-aarch64 -L "$qemu_prefix" -plugin "$plugin" -d plugin build-aarch64/tests/easecam_count \
    --method "$1" --size "$2" --flow "${3:-default}" "${frame_args[@]}" > "$log" 2> "$log.err" ||
    { cat "$log.err" >&2; echo "count-instructions: qemu run failed ($1 $2)" >&2; exit 1; }
  local total n
  total=$(sed -n 's/^insn_count: counted \([0-9]*\) instructions.*/\1/p' "$log.err")
  n=$(counted_frames "$log")
  [ -n "$total" ] && [ -n "$n" ] || { cat "$log.err" >&2; echo "count-instructions: no count from the plugin ($1 $2)" >&2; exit 1; }
  echo $((total / n))
}
fmt_m() { awk -v n="$1" 'BEGIN { printf "%.2f M", n / 1e6 }'; }
fps() { awk -v c="$1" -v ipc="$2" -v n="$3" 'BEGIN { printf "%.0f", c * ipc / n }'; }

table="$out_dir/table.md"
{
  echo "| size | method | x86-64 instr/frame | aarch64 instr/frame | easecam / DIS (x86-64) | A53 1 GHz, 1 core: fps | A72 1.5 GHz, 1 core: fps | A72, 4 cores (ideal): fps |"
  echo "|---|---|---:|---:|---:|---:|---:|---:|"
} > "$table"
ratio=""
for size in $sizes; do
  d86=""
  if [ "$have_dis" -eq 1 ]; then
    echo "count-instructions: $size DIS ULTRAFAST (callgrind)..." >&2
    d86=$(x86 dis "$size")
  fi
  for flow in $flows; do
    echo "count-instructions: $size window, $flow (callgrind)..." >&2
    w86=$(x86 window "$size" "$flow")
    wa64=""
    if [ "$aarch64" -eq 1 ]; then
      echo "count-instructions: $size window, $flow (qemu-aarch64)..." >&2
      wa64=$(a64 window "$size" "$flow")
      [ -n "$ratio" ] || ratio=$(awk -v a="$wa64" -v x="$w86" 'BEGIN { printf "%.3f", a / x }')
    fi
    # aarch64 count: measured, else the x86-64 count times the ratio (marked ~).
    if [ -n "$wa64" ]; then n="$wa64" shown="$(fmt_m "$wa64")"
    else n=$(awk -v x="$w86" -v r="${ratio:-$default_ratio}" 'BEGIN { printf "%.0f", x * r }'); shown="~$(fmt_m "$n")"; fi
    vs_dis="-"
    [ -z "$d86" ] || vs_dis=$(awk -v a="$w86" -v b="$d86" 'BEGIN { printf "%.1f", a / b }')
    a53="$(fps $clock_a53 $ipc_a53 "$n") ($(fps $clock_a53 $ipc_a53_lo "$n")-$(fps $clock_a53 $ipc_a53_hi "$n"))"
    a72="$(fps $clock_a72 $ipc_a72 "$n") ($(fps $clock_a72 $ipc_a72_lo "$n")-$(fps $clock_a72 $ipc_a72_hi "$n"))"
    a72x4="$(fps $clock_a72 "$(awk -v i=$ipc_a72 'BEGIN { print 4 * i }')" "$n")"
    echo "| $size | easecam window, $flow | $(fmt_m "$w86") | $shown | $vs_dis | $a53 | $a72 | $a72x4 |" >> "$table"
  done
  [ -z "$d86" ] || echo "| $size | DIS ULTRAFAST | $(fmt_m "$d86") | - | - | - | - | - |" >> "$table"
done

report="build/instruction-counts.md"
{
  echo "Instructions per frame, exact (callgrind; qemu-aarch64 plugin), $( [ "$frames" -eq 0 ] && echo "every steady-state frame of the bench gesture" || echo "$frames steady-state frames a size")."
  echo "aarch64: $( [ "$aarch64" -eq 1 ] && echo "counted under qemu-aarch64 (aarch64/x86-64 = ${ratio} on the first window row)" || echo "not counted; ~ = x86-64 count x ${default_ratio}")."
  echo
  cat "$table"
  echo
  echo "Projection: fps = clock x IPC / aarch64 instructions per frame, with IPC ${ipc_a53} for the"
  echo "Cortex-A53 (range ${ipc_a53_lo}-${ipc_a53_hi} in brackets) and ${ipc_a72} for the Cortex-A72"
  echo "(${ipc_a72_lo}-${ipc_a72_hi}); 4 cores: four times one core (ideal split, no shared-cache or"
  echo "memory limits). DIS ULTRAFAST: compute() as the bench times it (calc() and its flow copy)."
  echo
  # The board's frame-rate targets as instruction budgets under the same assumptions.
  awk -v c53=$clock_a53 -v i53=$ipc_a53 -v c72=$clock_a72 -v i72=$ipc_a72 'BEGIN {
    printf "Budgets at the board'"'"'s frame-rate targets, same assumptions: 320x240 at 60 fps on one A53 core <= %.1f M aarch64\n", c53 * i53 / 60 / 1e6
    printf "instructions a frame; 640x480 at 90 fps on four A72 cores <= %.1f M a frame (%.1f M a core).\n", 4 * c72 * i72 / 90 / 1e6, c72 * i72 / 90 / 1e6 }'
} > "$report"
cat "$report"
if [ "$write_docs" -eq 1 ]; then
  scripts/splice-block.sh docs/performance.md counts "$report"
  echo "count-instructions: docs/performance.md updated" >&2
fi
