#!/usr/bin/env bash
# Benchmarks (not tests): builds, then runs the Google Benchmark programs and times the CLI on the
# 48 fault scenarios. Figures go to doc/performance.md.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bash "$here/scripts/build.sh"
"$here/build/tests/bench/bench_simulator"
"$here/build/tests/bench/bench_observers"
"$here/build/tests/bench/observer_bank_table" --table
"$here/build/tests/bench/bench_identification" "$(mktemp -d)"  # with the scipy peer
"$here/build/tests/bench/bench_features" "$(mktemp -d)"  # with the numpy peer
"$here/build/tests/bench/bench_classifier"  # with the PyTorch peer
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "emadiag simulate --scenario faults --threads 2 (CSV written to $out):"
/usr/bin/time -f "wall %e s, peak RSS %M kB" "$here/build/apps/emadiag" simulate --scenario faults \
  --threads 2 --out "$out" | tail -1
