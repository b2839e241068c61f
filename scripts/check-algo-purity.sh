#!/usr/bin/env bash
# Mechanical proof that algo/ stays pure (docs/algorithm.md, "Purity"):
#  1. the built archive references no symbol outside itself except an allowlist of compiler
#     helpers (memcpy/memset/memmove, 128-bit division, stack protector): so no allocator
#     (malloc/free/operator new/delete), no exceptions, no OS call, no libm;
#  2. every algo/ source, plus a translation unit that instantiates the whole per-frame pipeline
#     and the timing maths, compiles for aarch64 with -mgeneral-regs-only, which rejects any
#     floating-point or SIMD register use.
# Usage: scripts/check-algo-purity.sh BUILD_DIR
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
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

cxx=aarch64-linux-gnu-g++
command -v "$cxx" >/dev/null || { echo "purity: $cxx missing (scripts/install-deps.sh installs it)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
n=0
for src in algo/src/*.cpp tests/purity/pipeline_tu.cpp; do
  "$cxx" -std=c++20 -O2 -mgeneral-regs-only -fno-exceptions -fno-rtti -Werror -Wall -Wextra \
    -Ialgo/include -c "$src" -o "$tmp/$(basename "$src").o"
  n=$((n + 1))
done
echo "purity: $n translation units compile for aarch64 with -mgeneral-regs-only (no floating point)"
