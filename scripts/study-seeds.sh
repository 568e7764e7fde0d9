#!/usr/bin/env bash
# The default study's two splits over several study seeds (doc/study.md, "Over study seeds"): for
# each seed the data, the identified model and every network are drawn anew; the sweeps are off.
# Prints, per seed, split and pipeline, FP / FN / MC / NI of the networks deciding alone (means
# over the networks) and of the ensemble's committee, then their means over the seeds.
#   bash scripts/study-seeds.sh [SEEDS] [OUT]      (default "1 2 3 4 5 6", a temporary directory)
# About 45 s a seed on 2 cores; OUT/seed-N keeps each study (its report and cache: run again, it
# resumes). EMADIAG=PATH runs that binary instead of build/apps/emadiag.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
emadiag=${EMADIAG:-$here/build/apps/emadiag}
seeds=${1:-"1 2 3 4 5 6"}
out=${2:-}
if [ -z "$out" ]; then
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
fi
mkdir -p "$out"
table="$out/table.txt"
: >"$table"
for seed in $seeds; do
  dir="$out/seed-$seed"
  mkdir -p "$dir"
  printf 'seed = %s\n[sweeps]\ntc_bias = []\ntc_drift = []\naccel_z_scaling = []\n' "$seed" \
    >"$dir/study.toml"
  "$emadiag" study --config "$dir/study.toml" --out "$dir" 2>"$dir/progress.txt" |
    awk -v seed="$seed" '
      /^split / { split_name = $2; next }
      /^  (data-driven|hybrid)/ {
        name = $1; decision = "networks"
        if ($2 == "committee") decision = "committee"
        print seed, split_name, name, decision, $(NF-3), $(NF-2), $(NF-1), $NF
      }' >>"$table"
done
printf '%-5s %-12s %-12s %-10s %8s %8s %8s %8s\n' seed split pipeline decision FP FN MC NI
awk '{ printf "%-5s %-12s %-12s %-10s %8s %8s %8s %8s\n", $1, $2, $3, $4, $5, $6, $7, $8 }' "$table"
echo "means over the seeds:"
awk '{ key = $2 " " $3 " " $4; n[key]++
       for (k = 5; k <= 8; k++) { v = $k; sub(/%/, "", v); s[key, k] += v } }
     END { for (key in n) { printf "  %-35s", key
             for (k = 5; k <= 8; k++) printf " %7.2f%%", s[key, k] / n[key]
             printf "\n" } }' "$table" | sort
