#!/usr/bin/env bash
# Fuzzes every target of tests/fuzz/ with libFuzzer (clang, AddressSanitizer + UBSan) for a fixed
# time each, starting from its seed corpus (tests/fuzz/corpus/<target>/), and fails on any
# finding: a crash, a sanitizer report, a leak, a timeout or an allocation over the limit.
#   scripts/fuzz.sh                      every target, 30 s each (FUZZ_SECONDS overrides)
#   scripts/fuzz.sh -t 600 y4m_reader    one target for 10 minutes
#   scripts/fuzz.sh --no-build ...       use build-fuzz/ as it is
# Working corpora grow in build-fuzz/fuzz-corpus/<target>/ (never in the repo); findings land in
# build-fuzz/fuzz-findings/<target>/. Reproduce one with build-fuzz/tests/fuzz/fuzz_<target> FILE;
# then fix it and add the file to tests/fuzz/regressions/<target>/ (docs/reliability.md).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${FUZZ_SECONDS:-30}"
build=1
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    -t|--seconds) seconds="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done

if [ "$build" -eq 1 ]; then
  scripts/install-deps.sh --with-fuzz
  cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz -j"$(nproc)" --target easecam_fuzz
fi
bin=build-fuzz/tests/fuzz
[ ${#targets[@]} -gt 0 ] || mapfile -t targets < build-fuzz/fuzz-targets.txt

# Limits: an input of at most 8 KB may not hang (10 s), make a parser allocate more than 64 MB
# at once (what it allocates must be backed by bytes it was given) or hold 1 GB in all.
flags=(-max_total_time="$seconds" -timeout=10 -malloc_limit_mb=64 -rss_limit_mb=1024 -max_len=8192
       -print_final_stats=1 -detect_leaks=1 -close_fd_mask=3)
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:allocator_may_return_null=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

failed=()
printf '%-14s %8s %12s %9s %7s %8s\n' target seconds executions exec/s cov corpus
for t in "${targets[@]}"; do
  [ -x "$bin/fuzz_$t" ] || { echo "fuzz.sh: no target '$t' (have: $(tr '\n' ' ' < build-fuzz/fuzz-targets.txt))" >&2; exit 2; }
  corpus=build-fuzz/fuzz-corpus/$t
  findings=build-fuzz/fuzz-findings/$t
  mkdir -p "$corpus" "$findings"
  dict=()
  [ -f "tests/fuzz/dict/$t.dict" ] && dict=(-dict="tests/fuzz/dict/$t.dict")
  log=build-fuzz/fuzz-$t.log
  rc=0
  "$bin/fuzz_$t" "${flags[@]}" "${dict[@]}" -artifact_prefix="$findings/" "$corpus" "tests/fuzz/corpus/$t" \
    >"$log" 2>&1 || rc=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  printf '%-14s %8s %12s %9s %7s %8s\n' "$t" "$seconds" "${runs:-?}" "${rate:-?}" "${cov:-?}" "$(ls "$corpus" | wc -l)"
  if [ "$rc" -ne 0 ]; then
    failed+=("$t")
    echo "fuzz.sh: $t FOUND A PROBLEM (exit $rc); log $log:" >&2
    grep -E 'ERROR|SUMMARY|runtime error|Test unit written|==[0-9]+==' "$log" | head -20 >&2
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz.sh: findings in: ${failed[*]} (inputs in build-fuzz/fuzz-findings/)" >&2
  exit 1
fi
echo "fuzz.sh: no findings (${#targets[@]} targets, ${seconds} s each)"
