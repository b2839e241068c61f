#!/usr/bin/env bash
# Rewrites the msg lines of tests/protocol/vectors.txt from the samples and the vectors block
# of docs/protocol.md from the file. Only for a deliberate protocol change (bump the version).
#   tests/protocol/refresh_vectors.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/../.."
build="${1:-build}"
vec=tests/protocol/vectors.txt
{ grep -v '^msg ' "$vec"; "$build/tests/easecam_protocol_vectors"; } > "$vec.new"
mv "$vec.new" "$vec"
doc=docs/protocol.md
marker='## Test vectors'
head_end=$(grep -n '^```$' "$doc" | awk -F: -v m="$(grep -n "^$marker" "$doc" | cut -d: -f1)" '$1 > m {print $1; exit}')
{ head -n "$head_end" "$doc"; cat "$vec"; echo '```'; } > "$doc.new"
mv "$doc.new" "$doc"
echo "refreshed $vec and $doc"
