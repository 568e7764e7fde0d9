#!/usr/bin/env bash
# explain's confusion over the foreign-stand family (datasets/foreign_stand, doc/workbench.md): each
# variation x each hidden effect (and none) x loads x seeds, recorded by the foreign stand (a
# simulator independent of lib/model), then doc/workbench.md's loop as a new user runs it:
#   emadiag identify --model base --out m1.toml;  emadiag explain --model m1.toml
# and, where explain names an effect, identify --add it (with the shapes explain chose, as its
# next: line says) and compare over the 0.1 s horizon.
#   bash scripts/foreign-confusion.sh [SECONDS] [SEEDS] [VARIATIONS] [HIDDEN] [LOADS] [PROFILE]
# Defaults: 20 s, seeds "1 2", every variation, every hidden effect, "spring constant", sine.
# DETAILS=1 lists every case; MARKDOWN_OUT=FILE also writes the tables there; EMADIAG=PATH and
# FOREIGN=PATH pick the binaries (default build/apps/emadiag, build/tests/foreign_stand_sim);
# FIRST_ADD="EFFECT ..." adds effects to the first identify (the base model's structural options,
# e.g. power_flow_switch); OUT_DIR=DIR keeps every case's files there; REPORT_ONLY=DIR only tabulates what DIR holds (a
# run cut short, or one kept with OUT_DIR).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
emadiag=${EMADIAG:-$here/build/apps/emadiag}
foreign=${FOREIGN:-$here/build/tests/foreign_stand_sim}
seconds=${1:-20}
seeds=${2:-"1 2"}
variations=${3:-$("$foreign" --list | awk '/^variation/ {sub(":", "", $2); print $2}' | xargs)}
hidden=${4:-$("$foreign" --list | awk '/^hidden/ {sub(":", "", $2); print $2}' | xargs)}
loads=${5:-"spring constant"}
profile=${6:-sine}
first_add=""
for e in ${FIRST_ADD:-}; do first_add="$first_add --add $e"; done
if [ -n "${REPORT_ONLY:-}" ]; then
  dir=$REPORT_ONLY
elif [ -n "${OUT_DIR:-}" ]; then
  dir=$OUT_DIR
  mkdir -p "$dir"
else
  dir=$(mktemp -d)
  trap 'rm -rf "$dir"' EXIT
fi
start=$(date +%s)
jobs=()
[ -n "${REPORT_ONLY:-}" ] && variations=""
for v in $variations; do
  for h in $hidden; do
    for load in $loads; do
      for seed in $seeds; do
        tag=$v.$h.$profile-$load.$seed
        (
          data=$dir/$tag.csv
          "$foreign" --variation "$v" --hidden "$h" --profile "$profile" --load "$load" \
            --seconds "$seconds" --seed "$seed" --out "$data"
          # shellcheck disable=SC2086
          if "$emadiag" identify --data "$data" --model base $first_add --out "$dir/$tag.m1.toml" \
            --json "$dir/$tag.id.json" > "$dir/$tag.identify.log" 2>&1; then
            "$emadiag" explain --data "$data" --model "$dir/$tag.m1.toml" \
              --json "$dir/$tag.explain.json" > "$dir/$tag.explain.log" 2>&1 ||
              echo "explain failed: $tag" >&2
            named=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["missing_effect"] or "")' \
              "$dir/$tag.explain.json" 2>/dev/null || true)
            # the shapes explain chose (a cogging's period count), held as its next: line does
            shape=$(/usr/bin/python3 -c 'import json,sys; j = json.load(open(sys.argv[1]))
print(" ".join(f"--fix {k}={v:g}" for c in j["candidates"] if c["effect"] == j["missing_effect"]
               for k, v in c.get("shape", {}).items()))' "$dir/$tag.explain.json" 2>/dev/null || true)
            if [ -n "$named" ]; then
              # shellcheck disable=SC2086
              { "$emadiag" identify --data "$data" --model "$dir/$tag.m1.toml" --add "$named" $shape \
                  --out "$dir/$tag.m2.toml" &&
                "$emadiag" compare --data "$data" --model "$dir/$tag.m1.toml" --json "$dir/$tag.before.json" &&
                "$emadiag" compare --data "$data" --model "$dir/$tag.m2.toml" --json "$dir/$tag.after.json"
              } > "$dir/$tag.refit.log" 2>&1 || echo "refit failed: $tag" >&2
            fi
          else
            echo "identify failed: $tag" >&2
          fi
          rm -f "$data"
        ) &
        jobs+=($!)
        if [ ${#jobs[@]} -ge "$(nproc)" ]; then wait "${jobs[0]}"; jobs=("${jobs[@]:1}"); fi
      done
    done
  done
done
wait
elapsed=$(($(date +%s) - start))
DETAILS=${DETAILS:-0} ELAPSED=$elapsed MARKDOWN_OUT=${MARKDOWN_OUT:-} SECONDS_=$seconds \
  /usr/bin/python3 - "$dir" "$foreign" <<'PY'
import collections, glob, json, os, subprocess, sys
d, foreign = sys.argv[1], sys.argv[2]
catalog = {}
for line in subprocess.run([foreign, "--list"], capture_output=True, text=True).stdout.splitlines():
    kind, name, *rest = line.split()
    if kind == "hidden":
        catalog[name.rstrip(":")] = "outside the catalog" not in line and name != "none:"
rows = collections.defaultdict(collections.Counter)      # hidden -> named
by_variation = collections.defaultdict(collections.Counter)
stats = collections.Counter()
details = []
for f in sorted(glob.glob(os.path.join(d, "*.explain.json"))):
    tag = os.path.basename(f)[: -len(".explain.json")]
    variation, hidden, cond, seed = tag.split(".")
    j = json.load(open(f))
    named = j.get("missing_effect") or ("sensor:" + j["sensor_fault_channel"]
                                        if j.get("sensor_fault_channel") else "none")
    own = next((c for c in j["candidates"] if c["effect"] == hidden), None)
    can_show = not own or "cannot show" not in own.get("evidence", "")
    rows[hidden][named] += 1
    v = by_variation[variation]
    if hidden == "none":
        stats["nominal"] += 1; v["nominal"] += 1
        stats["nominal_null"] += named == "none"; v["nominal_null"] += named == "none"
    elif catalog.get(hidden):
        stats["catalog"] += 1
        if can_show:
            stats["showable"] += 1; v["showable"] += 1
            look_alikes = j.get("look_alikes", [])
            stats["right"] += named == hidden; v["right"] += named == hidden
            stats["right_hedged"] += named == hidden and bool(look_alikes)
            among = named not in ("none", hidden) and hidden in look_alikes
            stats["among"] += among; v["among"] += among
            wrong = named not in ("none", hidden) and hidden not in look_alikes
            stats["wrong"] += wrong; v["wrong"] += wrong
    else:
        stats["outside"] += 1
        stats["outside_named"] += not (named == "none" or named.startswith("sensor:"))
    before, after = (os.path.join(d, f"{tag}.{k}.json") for k in ("before", "after"))
    gain = ""
    if os.path.exists(after):
        # the channel the named effect shows in: the play in the kinematic parity (the rod
        # against the screw's travel), a thermal effect in its temperature, else the speed over
        # compare's 0.1 s horizon
        b, a = json.load(open(before)), json.load(open(after))
        if named == "backlash" and "kinematic_parity" in b:
            what, hb, ha = "kinematic parity", b["kinematic_parity"]["fit_percent"], a["kinematic_parity"]["fit_percent"]
        elif named in ("winding_resistance_temperature", "thermal_coupling"):
            ch = "temp_motor" if named == "winding_resistance_temperature" else "temp_nut"
            what, hb, ha = ch, b["channels"][ch]["fit_percent"], a["channels"][ch]["fit_percent"]
        else:
            what = "speed over 0.1 s"
            hb = b["channels"]["velocity"].get("horizon_fit_percent")
            ha = a["channels"]["velocity"].get("horizon_fit_percent")
        if hb is not None and ha is not None:
            stats["refitted"] += 1
            stats["refit_raised"] += ha > hb
            gain = f"{what} {hb:.3f} -> {ha:.3f} %"
    details.append(f"{tag:<60} {named:<32} {gain}")

def pct(a, b):
    return f"{a} of {b} ({100 * a / b:.0f} %)" if b else "-"

out = []
names = sorted({n for r in rows.values() for n in r})
out.append("| hidden \\ named | " + " | ".join(names) + " |")
out.append("|---" * (len(names) + 1) + "|")
for h in catalog:
    if h in rows:
        out.append(f"| {h} | " + " | ".join(str(rows[h][n]) if rows[h][n] else "" for n in names) + " |")
out.append("")
out.append("| variation | showable hidden effect named | a look-alike named, the hidden said | wrong name | nominal null |")
out.append("|---|---|---|---|---|")
for var, v in by_variation.items():
    out.append(f"| {var} | {pct(v['right'], v['showable'])} | {pct(v['among'], v['showable'])} | "
               f"{pct(v['wrong'], v['showable'])} | {pct(v['nominal_null'], v['nominal'])} |")
out.append("")
out.append(f"- catalog effects the recording can show, named first: {pct(stats['right'], stats['showable'])} "
           f"({stats['right_hedged']} of them with look-alikes the recording cannot tell apart); "
           f"a look-alike named first, the hidden effect said as one it cannot be told from: "
           f"{pct(stats['among'], stats['showable'])}; "
           f"a wrong name (the hidden effect not among its look-alikes): {pct(stats['wrong'], stats['showable'])} "
           f"({stats['catalog'] - stats['showable']} cases explain says cannot show the effect)")
out.append(f"- nominal recordings null: {pct(stats['nominal_null'], stats['nominal'])}")
out.append(f"- effects outside the catalog named as a catalog effect: {pct(stats['outside_named'], stats['outside'])}")
out.append(f"- after identify --add of the named effect, the fit of the channel it shows in (the kinematic "
           f"parity for backlash, else the speed over 0.1 s) rose in "
           f"{pct(stats['refit_raised'], stats['refitted'])} named cases")
out.append(f"- {os.environ['SECONDS_']} s records; wall time {os.environ['ELAPSED']} s")
text = "\n".join(out)
print(text)
if os.environ.get("DETAILS") == "1":
    print("\n" + "\n".join(details))
if os.environ.get("MARKDOWN_OUT"):
    open(os.environ["MARKDOWN_OUT"], "w").write(text + "\n")
PY
