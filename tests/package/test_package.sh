#!/usr/bin/env bash
# Installs the build tree BUILD into a temporary prefix, then configures, builds and runs the
# outside project beside this script against it (find_package(emadiag)).
#   bash tests/package/test_package.sh BUILD
set -euo pipefail
build=$1
here=$(cd "$(dirname "$0")" && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cmake --install "$build" --prefix "$dir/prefix" > "$dir/install.log"
test -f "$dir/prefix/include/emadiag/workbench/compare.h"
test -f "$dir/prefix/lib/cmake/emadiag/emadiagConfigVersion.cmake"
cmake -S "$here" -B "$dir/consumer" -DCMAKE_PREFIX_PATH="$dir/prefix" -DCMAKE_BUILD_TYPE=Release \
  > "$dir/configure.log" || { cat "$dir/configure.log"; exit 1; }
cmake --build "$dir/consumer" > "$dir/build.log" 2>&1 || { cat "$dir/build.log"; exit 1; }
"$dir/consumer/consumer"
