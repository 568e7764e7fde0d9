#!/usr/bin/env bash
# A study's own table: runs `emadiag study --config CONFIG` and prints the summary.md it writes
# (study/study_markdown.h) with the study's wall time and peak memory from its summary.json.
#   bash scripts/study-table.sh CONFIG [OUT_DIR]   (doc-tables.sh study-* writes it to doc/tables/)
# OUT_DIR keeps the study's cache (default: a temporary directory, removed after); EMADIAG= picks
# the binary (default build/apps/emadiag).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
emadiag=${EMADIAG:-$here/build/apps/emadiag}
config=${1:?usage: study-table.sh CONFIG [OUT_DIR]}
[ -f "$config" ] || config=$here/$config  # doc-tables.sh names it from the repository
if [ -n "${2:-}" ]; then
  out=$2
else
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
fi
"$emadiag" study --config "$config" --out "$out" > "$out.log" 2>&1 ||
  { cat "$out.log" >&2; exit 1; }
cat "$out/summary.md"
python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
t = s["seconds"]
print(f"\nStudy: {t['total']:.0f} s on {s['config'].get('threads', 2)} threads "
      f"(data {t['data']:.0f} s, identification and model fits {t['identification']:.0f} s, "
      f"training {t['training']:.0f} s), peak memory {s['peak_memory_mb']:.0f} MB; "
      f"{s['cached']['conditions']} conditions and {s['cached']['experiments']} experiments "
      "read from a cache.")
PY
rm -f "$out.log"
