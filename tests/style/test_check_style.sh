#!/usr/bin/env bash
# scripts/check-style.sh held to its word (test style_check_rules, label style): it passes a file
# that keeps every rule and fails, naming the line, on each kind of breach.
set -euo pipefail
check="$(cd "$(dirname "$0")/../.." && pwd)/scripts/check-style.sh"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
failures=0
expect() {  # expect pass|fail FILE [TEXT the output must hold]
  local want="$1" file="$2" text="${3:-}" out status=0
  out=$("$check" "$file" 2>&1) || status=$?
  if [ "$want" = pass ] && [ "$status" -ne 0 ]; then
    echo "FAIL: $file should pass: $out"; failures=$((failures + 1))
  elif [ "$want" = fail ] && [ "$status" -eq 0 ]; then
    echo "FAIL: $file should fail: $out"; failures=$((failures + 1))
  elif [ -n "$text" ] && [[ "$out" != *"$text"* ]]; then
    echo "FAIL: $file: output lacks '$text': $out"; failures=$((failures + 1))
  else
    echo "ok: $want $(basename "$file")"
  fi
}
long=$(printf 'x%.0s' $(seq 1 300))
printf '#pragma once\n// fine — with a non-ASCII dash\nint f();\n' > "$dir/good.h"
printf 'int a;\n// %s\n' "$long" > "$dir/long.cpp"
printf 'int a;\n\tint b;\n' > "$dir/tab.cpp"
printf 'int a;  \n' > "$dir/trailing.cpp"
printf 'int a;\r\n' > "$dir/crlf.cpp"
printf 'int a;' > "$dir/no_newline.cpp"
printf '// no guard\nint f();\n' > "$dir/no_pragma.h"
expect pass "$dir/good.h"
expect fail "$dir/long.cpp" "long.cpp:2: 303 columns"
expect fail "$dir/tab.cpp" "tab.cpp:2: tab character"
expect fail "$dir/trailing.cpp" "trailing.cpp:1: trailing white space"
expect fail "$dir/crlf.cpp" "crlf.cpp:1: carriage return"
expect fail "$dir/no_newline.cpp" "no newline at the end"
expect fail "$dir/no_pragma.h" "without #pragma once"
[ "$failures" -eq 0 ]
