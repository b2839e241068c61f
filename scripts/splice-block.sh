#!/usr/bin/env bash
# Replaces the lines between "<!-- NAME:begin -->" and "<!-- NAME:end -->" in FILE with the
# contents of BLOCK_FILE (markers kept). Used by bench.sh and count-instructions.sh to refresh the
# tables they measured in docs/ without touching anything else.
# Usage: scripts/splice-block.sh FILE NAME BLOCK_FILE
set -euo pipefail
file="$1" name="$2" block="$3"
grep -q "<!-- $name:begin -->" "$file" || { echo "splice-block: $file has no <!-- $name:begin --> marker" >&2; exit 2; }
awk -v name="$name" -v block="$block" '
  $0 == "<!-- " name ":begin -->" { print; while ((getline line < block) > 0) print line; skip = 1; next }
  $0 == "<!-- " name ":end -->" { skip = 0 }
  !skip { print }
' "$file" > "$file.tmp"
mv "$file.tmp" "$file"
