#!/usr/bin/env bash
# The main job: installs, builds and runs the default job, writing its outputs under out/ (or $1).
# Until the comparative study exists, the default job simulates the default scenario set.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$here/out/scenarios}
bash "$here/scripts/build.sh"
"$here/build/apps/emadiag" simulate --scenario all --out "$out" --threads "$(nproc)"
