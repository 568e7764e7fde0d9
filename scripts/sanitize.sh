#!/usr/bin/env bash
# The whole ctest suite under AddressSanitizer and UndefinedBehaviorSanitizer: configures
# build-sanitize/ with -DEMADIAG_SANITIZE=ON (-O2, -g1, every UB report fatal), builds it and runs
# ctest there. Extra arguments go to ctest (e.g. -R Csv). CI runs it as a step of its own
# (.ci/sanitize): its tests run about 11 times slower than in Release (doc/performance.md).
# Build from a clean tree and leave the sources alone while it builds: an object compiled against
# a header changed meanwhile is not rebuilt, and a type whose size differs between objects shows
# as a false stack-buffer-overflow.
#   bash scripts/sanitize.sh [CTEST-ARGS...]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bash "$here/scripts/install-deps.sh"
build=$here/build-sanitize
werror=OFF
if [ "${CI:-}" = "true" ]; then werror=ON; fi
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DEMADIAG_SANITIZE=ON \
  -DEMADIAG_BUILD_BENCHMARKS=OFF -DEMADIAG_WERROR=$werror > /dev/null
cmake --build "$build" -j "$(nproc)"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
cd "$build"
ctest --output-on-failure -j "$(nproc)" "$@"
