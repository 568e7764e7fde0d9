#!/usr/bin/env bash
# The main job: installs, builds and runs the default comparative study (hybrid vs data-driven on
# the embedded dataset), writing out/study/report.html and summary.json (or under $1). Run again,
# it resumes from what it finished (out/study/cache).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$here/out/study}
bash "$here/scripts/build.sh"
"$here/build/apps/emadiag" study --out "$out" --threads "$(nproc)"
