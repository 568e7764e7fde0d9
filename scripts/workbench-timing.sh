#!/usr/bin/env bash
# Times the workbench's commands on 60 s recordings at 3 kHz, one core each (taskset -c 0), and
# prints a markdown table: CPU time (user + sys, which a loaded machine inflates less than the
# wall time), wall time and peak memory, against the goals of doc/performance.md.
#   bash scripts/workbench-timing.sh          (doc-tables.sh workbench-timing writes it to doc/tables/)
# EMADIAG= and FOREIGN= pick the binaries (default build/apps/emadiag, build/tests/foreign_stand_sim).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
emadiag=${EMADIAG:-$here/build/apps/emadiag}
foreign=${FOREIGN:-$here/build/tests/foreign_stand_sim}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

# our stand: SCENARIO TRUTH-EFFECT (or none) -> $dir/NAME.csv
own() {
  local truth=()
  [ "$2" != none ] && truth=(--truth-effect "$2")
  "$emadiag" simulate --scenario "$1-nominal" --seconds 60 --seed 1 "${truth[@]}" \
    --out "$dir/$1.$2" > /dev/null
  echo "$dir/$1.$2/$1-nominal.3k.csv"
}
# the foreign stand's reference variation, spring load, sine: HIDDEN -> CSV path
foreign_recording() {
  "$foreign" --variation reference --hidden "$1" --profile sine --load spring --seconds 60 \
    --seed 1 --out "$dir/foreign.$1.csv" > /dev/null
  echo "$dir/foreign.$1.csv"
}
# COMMAND-LABEL RECORDING-LABEL GOAL emadiag ARGS...: one table row
row() {
  local label=$1 recording=$2 goal=$3
  shift 3
  /usr/bin/time -f "%U %S %e %M" -o "$dir/time" taskset -c 0 "$emadiag" "$@" > /dev/null 2>&1 ||
    { echo "| \`$label\` | $recording | failed | | | |"; return; }
  read -r user sys wall rss < "$dir/time"
  local cpu
  cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.2f", u + s }')
  local met=met
  awk -v c="$cpu" -v g="$goal" 'BEGIN { exit !(c >= g) }' && met="**not met**"
  printf '| `%s` | %s | %s s | %s s | %d MB | < %s s: %s |\n' "$label" "$recording" "$cpu" "$wall" \
    $((rss / 1024)) "$goal" "$met"
}

spring_cog=$(own sine-spring-high cogging_torque)
spring_none=$(own sine-spring-high none)
spring_stribeck=$(own sine-spring-high stribeck_friction)
spring_coulomb=$(own sine-spring-high coulomb_friction)
triangle_none=$(own triangle-constant-high none)
foreign_none=$(foreign_recording none)
foreign_coulomb=$(foreign_recording coulomb_friction)
for f in none coulomb; do
  src=foreign_$f
  "$emadiag" identify --data "${!src}" --model base --add power_flow_switch \
    --out "$dir/foreign.$f.toml" > /dev/null
done

echo "| command | recording (60 s at 3 kHz, seed 1) | CPU time | wall | peak memory | goal (one core) |"
echo "|---|---|---|---|---|---|"
row "compare" "our stand, sine-spring-high, cogging hidden" 1 compare --data "$spring_cog" --model base
row "identify" "our stand, sine-spring-high, cogging hidden, base model" 5 \
  identify --data "$spring_cog" --model base --out "$dir/m.toml"
row "explain" "our stand, sine-spring-high, cogging hidden" 10 explain --data "$spring_cog" --model base
row "explain" "our stand, sine-spring-high, nothing hidden" 10 explain --data "$spring_none" --model base
row "explain" "our stand, sine-spring-high, Stribeck friction hidden" 10 \
  explain --data "$spring_stribeck" --model base
row "explain" "our stand, sine-spring-high, Coulomb friction hidden" 10 \
  explain --data "$spring_coulomb" --model base
row "explain" "our stand, triangle-constant-high, nothing hidden" 10 \
  explain --data "$triangle_none" --model base
row "explain" "foreign reference, nothing hidden, after identify --add power_flow_switch" 10 \
  explain --data "$foreign_none" --model "$dir/foreign.none.toml"
row "explain" "foreign reference, Coulomb friction hidden, after identify --add power_flow_switch" 10 \
  explain --data "$foreign_coulomb" --model "$dir/foreign.coulomb.toml"
