#!/usr/bin/env bash
# Mechanical proof that algo/ stays pure (docs/algorithm.md, "Purity"):
#  1. the built archive references no symbol outside itself except an allowlist of compiler
#     helpers (memcpy/memset/memmove, 128-bit division, stack protector): so no allocator
#     (malloc/free/operator new/delete), no exceptions, no OS call, no libm;
#  2. no floating-point instruction on the board: every algo/ source, plus a translation unit
#     that instantiates the whole per-frame pipeline and the timing maths, compiles for aarch64
#     with the library's flags, and its disassembly (aarch64-linux-gnu-objdump) holds no
#     floating-point arithmetic, compare or conversion instruction. Vector registers are allowed:
#     integer NEON (add v0.4s, sqdmulh, ld1, movi, dup, umov ...) passes.
#     The rule is fp_filter below. It covers all of algo/, set-up included: algo/ has no
#     floating point anywhere, so nothing needs scoping by function.
# Usage:
#   scripts/check-algo-purity.sh BUILD_DIR [--cross-build DIR]
#       both checks; with --cross-build, check 2 also disassembles the easecam_algo objects that
#       the aarch64 preset built in DIR (the real flags and source list)
#   scripts/check-algo-purity.sh --fp-only [--algo-dir DIR] [FILE.cpp|FILE.o ...]
#       check 2 alone: on DIR/src (default algo/src) and the pipeline unit compiled against
#       DIR/include, or on the given files only (tests/purity/test_purity_check.cpp uses this)
set -euo pipefail
cd "$(dirname "$0")/.."

usage() { sed -n '13,19p' "$0" >&2; exit 2; }
build="" cross_build="" fp_only=0 algo_dir=algo files=()
while [ $# -gt 0 ]; do
  case "$1" in
    --fp-only) fp_only=1 ;;
    --algo-dir) [ $# -ge 2 ] || usage; algo_dir="$2"; shift ;;
    --cross-build) [ $# -ge 2 ] || usage; cross_build="$2"; shift ;;
    -h|--help) usage ;;
    -*) echo "purity: unknown option '$1'" >&2; usage ;;
    *) if [ "$fp_only" -eq 1 ]; then files+=("$1"); elif [ -z "$build" ]; then build="$1"; else usage; fi ;;
  esac
  shift
done

# --- 1. symbols ---
if [ "$fp_only" -eq 0 ]; then
  build="${build:-build}"
  lib="$build/algo/libeasecam_algo.a"
  [ -f "$lib" ] || { echo "purity: $lib not found (build first)" >&2; exit 2; }
  allow='^(memcpy|memset|memmove|__divti3|__udivti3|__modti3|__umodti3|__stack_chk_fail|__stack_chk_guard|_GLOBAL_OFFSET_TABLE_)$'
  defined=$(nm --defined-only -j "$lib" 2>/dev/null | grep -v ':$' | sort -u)
  undefined=$(nm -u -j "$lib" 2>/dev/null | grep -v ':$' | grep -v '^$' | sort -u)
  bad=$(comm -23 <(echo "$undefined") <(echo "$defined") | grep -Ev "$allow" || true)
  if [ -n "$bad" ]; then
    echo "purity: FAIL: libeasecam_algo.a references symbols outside algo/:" >&2
    echo "$bad" | c++filt | sed 's/^/  /' >&2
    exit 1
  fi
  echo "purity: libeasecam_algo.a references no allocator, OS or libm symbol ($(echo "$undefined" | grep -c . || true) undefined symbols, all internal or allowlisted)"
fi

# --- 2. floating-point instructions in the aarch64 code ---
cxx=aarch64-linux-gnu-g++
objdump=aarch64-linux-gnu-objdump
for tool in "$cxx" "$objdump"; do
  command -v "$tool" >/dev/null || { echo "purity: $tool missing (scripts/install-deps.sh installs it)" >&2; exit 2; }
done
[ -d "$algo_dir/include" ] || { echo "purity: $algo_dir/include not found" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The library's own flags (algo/CMakeLists.txt, RelWithDebInfo's -O2). Warnings are the main
# build's business, so a planted line fails here on its instructions, not on a warning.
flags=(-std=c++20 -O2 -fPIC -fno-exceptions -fno-rtti -fno-threadsafe-statics "-I$algo_dir/include")
if [ ${#files[@]} -eq 0 ]; then
  mapfile -t files < <(find "$algo_dir/src" -name '*.cpp' | sort)
  [ ${#files[@]} -gt 0 ] || { echo "purity: no sources under $algo_dir/src" >&2; exit 2; }
  files+=(tests/purity/pipeline_tu.cpp)
fi
objects=()
for f in "${files[@]}"; do
  case "$f" in
    *.o) objects+=("$f") ;;
    *) mkdir -p "$tmp/${#objects[@]}"; objects+=("$tmp/${#objects[@]}/$(basename "$f").o") ;;
  esac
done
# Compile the sources two at a time (this machine has two cores); stop on the first error.
pids=()
for i in "${!files[@]}"; do
  case "${files[$i]}" in *.o) continue ;; esac
  "$cxx" "${flags[@]}" -c "${files[$i]}" -o "${objects[$i]}" 2> "${objects[$i]}.log" &
  pids+=("$!:$i")
  if [ ${#pids[@]} -ge 2 ]; then
    p="${pids[0]}"; pids=("${pids[@]:1}")
    wait "${p%%:*}" || { cat "${objects[${p#*:}]}.log" >&2; echo "purity: ${files[${p#*:}]} does not compile for aarch64" >&2; exit 2; }
  fi
done
for p in "${pids[@]}"; do
  wait "${p%%:*}" || { cat "${objects[${p#*:}]}.log" >&2; echo "purity: ${files[${p#*:}]} does not compile for aarch64" >&2; exit 2; }
done
if [ -n "$cross_build" ]; then
  objdir="$cross_build/algo/CMakeFiles/easecam_algo.dir"
  [ -d "$objdir" ] || { echo "purity: $objdir not found (cmake --build --preset aarch64 first)" >&2; exit 2; }
  mapfile -t -O "${#objects[@]}" objects < <(find "$objdir" -name '*.o' | sort)
fi

# fp_filter: reads `objdump -d --no-show-raw-insn -C` and prints "function: instruction" for every
# floating-point instruction. The rule:
#  - every A64 mnemonic that starts with f (fadd fsub fmul fdiv fmadd fmsub fnmadd fnmul fsqrt
#    fabs fneg fcmp fcmpe fccmp fcsel fcvt* frint* fmla fmls fmax fmin fmaxnm fminnm faddp fcm*
#    frecpe ...) is floating point, and so are scvtf/ucvtf and the bfloat16 ops (bfcvt*, bfdot,
#    bfmlal*, bfmmla; bfi/bfxil/bfm/bfc are integer bitfield moves and pass);
#  - except fmov between registers (fmov d0, x1; fmov w0, s0; fmov s0, s1; fmov v0.d[1], x2):
#    a bit copy, which GCC uses to move 64-bit integer data into vector registers; it interprets
#    nothing. fmov with an immediate (fmov s0, #1.5; fmov v0.4s, #1.0) is a floating-point
#    constant and fails.
fp_filter() {
  awk -F'\t' '
    /^[0-9a-f]+ <.*>:$/ { fn = $0; sub(/^[0-9a-f]+ </, "", fn); sub(/>:$/, "", fn); next }
    NF >= 2 {
      m = $2; sub(/ .*/, "", m); ops = (NF >= 3 ? $3 : "")
      fp = (m ~ /^f/ && m != "fmov") || (m == "fmov" && ops ~ /#/) || m ~ /^[su]cvtf$/ ||
           m ~ /^bf(cvt|dot|mlal|mmla)/
      if (fp) print fn ": " m " " ops
    }'
}
found="$tmp/found"
: > "$found"
for o in "${objects[@]}"; do
  "$objdump" -d --no-show-raw-insn -C "$o" | fp_filter | sed "s|^|$(basename "$o" .o): |" >> "$found"
done
if [ -s "$found" ]; then
  echo "purity: FAIL: floating-point instructions in the aarch64 code of $(cut -d: -f1 "$found" | sort -u | tr '\n' ' ')($(wc -l < "$found") instructions):" >&2
  head -n 40 "$found" | sed 's/^/  /' >&2
  exit 1
fi
echo "purity: ${#objects[@]} aarch64 objects hold no floating-point instruction (objdump; integer NEON allowed)"
