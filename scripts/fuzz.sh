#!/usr/bin/env bash
# The libFuzzer harnesses of tests/fuzz (the recording CSV reader, whole against streamed; the
# model TOML with its round trip; the study configuration; the column mapping), built with clang,
# AddressSanitizer and UndefinedBehaviorSanitizer in build-fuzz/, each run for SECONDS (default
# 600) from the seed corpus in tests/fuzz/corpus (copied: what a run finds stays in
# build-fuzz/corpus). Prints each harness's last status line (exec/s, coverage) and fails on the
# first crash, leaving libFuzzer's crash-* reproducer in build-fuzz/.
#   bash scripts/fuzz.sh [SECONDS] [HARNESS...]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-600}
shift || true
harnesses=${*:-recording_csv model_toml study_config column_mapping}
build=$here/build-fuzz
CXX=clang++ cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEMADIAG_FUZZ=ON \
  -DEMADIAG_BUILD_TESTS=OFF -DEMADIAG_BUILD_BENCHMARKS=OFF -DEMADIAG_AVX2=OFF > /dev/null
targets=()
for h in $harnesses; do targets+=("${h}_fuzz"); done
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}"
for h in $harnesses; do
  corpus=$build/corpus/$h
  mkdir -p "$corpus"
  cp -n "$here/tests/fuzz/corpus/$h"/* "$corpus/"
  echo "== $h: $seconds s"
  (cd "$build" && "./tests/fuzz/${h}_fuzz" -max_total_time="$seconds" -max_len=65536 \
    -print_final_stats=1 "$corpus" 2>&1 | tee "$build/$h.log" | grep -E "^#[0-9]+ +DONE|stat::|ERROR|SUMMARY" || true)
  if grep -q "ERROR: \|SUMMARY: " "$build/$h.log"; then
    echo "FAIL: $h found a crash (build-fuzz/$h.log, build-fuzz/crash-*)"
    exit 1
  fi
done
