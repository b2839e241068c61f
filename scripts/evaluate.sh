#!/usr/bin/env bash
# The one command that regenerates docs/evaluation.md and its figures (docs/evaluation/) from
# the third-party data in ../shared/data (read-only; override with
# EASECAM_DATA=/path). Videos and image sequences are converted by ffmpeg into build/eval-cache
# (outside the tracked tree) once and reused. Whatever is absent is skipped with a message, and
# listed in the report. Takes about half an hour on a busy 2-core machine.
#   scripts/evaluate.sh                       everything
#   scripts/evaluate.sh --sections flow       one part (synthetic flow pendulum clips); other
#                                             arguments go to easecam_eval (--help)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --with-opencv --with-eval
cmake --preset default >/dev/null
cmake --build --preset default -j2 --target easecam_eval
build/tests/easecam_eval --doc docs/evaluation.md --figures docs/evaluation \
    --cache build/eval-cache --headline build/eval-headline.md "$@"
echo "evaluate.sh: docs/evaluation.md and docs/evaluation/ are up to date (the README's one line on them is by hand)"
