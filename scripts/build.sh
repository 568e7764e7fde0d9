#!/usr/bin/env bash
# Installs the dependencies, configures and builds emadiag (Release) into build/.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bash "$here/scripts/install-deps.sh"
werror=OFF
if [ "${CI:-}" = "true" ]; then werror=ON; fi
cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release -DEMADIAG_WERROR=$werror >/dev/null
cmake --build "$here/build" -j "$(nproc)"
