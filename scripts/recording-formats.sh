#!/usr/bin/env bash
# Recording formats side by side: one 180 s scenario of the test stand (3 kHz and 24 kHz, the
# paper's units) written and read back as CSV and as MAT-files v5 and v7.3, with and without
# zlib; prints tests/bench/bench_recording_formats' markdown table (best of three, one process).
#   bash scripts/recording-formats.sh [SECONDS]   (doc-tables.sh recording-formats writes it to doc/tables/)
# BENCH= picks the binary (default build/tests/bench/bench_recording_formats).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bench=${BENCH:-$here/build/tests/bench/bench_recording_formats}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$bench" "$dir" "${1:-180}"
