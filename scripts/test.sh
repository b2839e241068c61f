#!/usr/bin/env bash
# The README's test command: installs what the build needs, configures, builds (warnings are
# errors) and runs the whole CppUTest suite through ctest.
#   scripts/test.sh            native RelWithDebInfo build in build/
#   scripts/test.sh asan       the same suite under AddressSanitizer + UBSan in build-asan/
# Extra arguments after the preset go to ctest (e.g. scripts/test.sh default -L unit).
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-default}"
[ $# -gt 0 ] && shift
scripts/install-deps.sh
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j"$(nproc)"
ctest --preset "$preset" -j"$(nproc)" "$@"
# A test that could not do all of its work prints "SKIPPED: why" (e.g. without ../shared/data or
# an optional package) and ctest reports it as skipped (tests/CMakeLists.txt); list the reasons.
case "$preset" in default) dir=build ;; *) dir="build-$preset" ;; esac
if grep -q 'SKIPPED: ' "$dir/Testing/Temporary/LastTest.log" 2>/dev/null; then
  echo "== skipped in this run =="
  grep -o 'SKIPPED: .*' "$dir/Testing/Temporary/LastTest.log" | sort | uniq -c
fi
