#!/usr/bin/env bash
# The workbench's hidden-effect confusion table (doc/workbench.md): recordings simulated with one
# catalog effect in the truth that the starting model (base) lacks, over conditions and seeds, and
# with nothing missing; `emadiag explain` on each; prints hidden effect vs named effect.
#   bash scripts/workbench-confusion.sh [SECONDS] [SEEDS] [CONDITIONS]
# The last line counts only the cases where explain does not say the recording cannot show the
# hidden effect (its candidate's evidence: "cannot show"; nominal cases always count).
# With DETAILS=1 it also lists every case: the effect named, its dBIC and explained fraction;
# RATE=6000 (any rate `emadiag simulate --rate` takes) records the slow channels at that rate;
# EMADIAG=PATH runs that binary instead of build/apps/emadiag (a table keeps running while you rebuild);
# IDENTIFY=1 follows doc/workbench.md's loop: identify the base model on the recording first (the
# thermal parameters and the lead held at the datasheet's), then explain from that model;
# WARM_UP=SECONDS:FACTOR starts the stand cold and steps the load by FACTOR at SECONDS (the
# excitation of winding_resistance_temperature: doc/workbench.md, the warm-up table);
# EXPLAIN_FLAGS="--compensated-refits" passes flags to explain;
# REFIT=1 also adds the hidden effect and refits (step 3 of doc/workbench.md: identify with the
# datasheet's thermal parameters and lead, then identify --add EFFECT from that model, then
# compare --before) and prints, per case, the affected channel's fit and whiteness before and
# after (the kinematic parity for backlash, temp_motor for the winding's coefficient, else the
# speed: its one-step fit and its fit over compare's prediction horizon, 0.1 s).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
emadiag=${EMADIAG:-$here/build/apps/emadiag}
seconds=${1:-10}
seeds=${2:-"1 2"}
conditions=${3:-"sine-spring-high sine-spring-low"}
rate=${RATE:-3000}
warm_up=()
[ -n "${WARM_UP:-}" ] && warm_up=(--cold-start --load-step "$WARM_UP")
datasheet=()
for p in screw_lead_m ambient_temperature_K nut_heat_capacity_J_K nut_thermal_resistance_K_W \
  winding_heat_capacity_J_K winding_resistance_ohm winding_thermal_resistance_K_W; do
  datasheet+=(--fix "$p")
done
effects=${EFFECTS:-"none coulomb_friction stribeck_friction backlash efficiency_asymmetry cogging_torque winding_resistance_temperature churning_drag spall"}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
jobs=()
for effect in $effects; do
  for cond in $conditions; do
    for seed in $seeds; do
      tag=$effect.$cond.$seed
      truth=""
      [ "$effect" != none ] && truth="--truth-effect $effect"
      (
        "$emadiag" simulate --scenario "$cond-nominal" --seconds "$seconds" --seed "$seed" $truth \
          --rate "$rate" "${warm_up[@]}" --out "$dir/$tag" > /dev/null
        data="$dir/$tag/$cond-nominal.$((rate / 1000))k.csv"
        model=base
        if [ "${IDENTIFY:-0}" = 1 ]; then
          model="$dir/$tag/m1.toml"
          "$emadiag" identify --data "$data" --model base "${datasheet[@]}" --out "$model" \
            > "$dir/$tag.identify.log" 2>&1 || echo "identify failed: $tag" >&2
        fi
        "$emadiag" explain --data "$data" --model "$model" ${EXPLAIN_FLAGS:-} \
          --json "$dir/$tag.json" > "$dir/$tag.log" 2>&1 || echo "explain failed: $tag" >&2
        if [ "${REFIT:-0}" = 1 ] && [ "$effect" != none ]; then
          refit="$dir/refit/$tag"
          mkdir -p "$refit"
          { "$emadiag" identify --data "$data" --model base "${datasheet[@]}" --out "$refit/m1.toml" &&
            "$emadiag" identify --data "$data" --model "$refit/m1.toml" --add "$effect" \
              "${datasheet[@]}" --out "$refit/m2.toml" &&
            "$emadiag" compare --data "$data" --model "$refit/m1.toml" --json "$refit/before.json" &&
            "$emadiag" compare --data "$data" --model "$refit/m2.toml" --json "$refit/after.json"
          } > "$refit/log" 2>&1 || echo "refit failed: $tag" >&2
        fi
      ) &
      jobs+=($!)
      if [ ${#jobs[@]} -ge "$(nproc)" ]; then wait "${jobs[0]}"; jobs=("${jobs[@]:1}"); fi
    done
  done
done
wait
DETAILS=${DETAILS:-0} /usr/bin/python3 - "$dir" $effects <<'PY'
import json, sys, glob, os, collections
d, effects = sys.argv[1], sys.argv[2:]
table = collections.defaultdict(collections.Counter)
right = total = hedged = 0
shown_right = shown = 0  # cases whose recording explain does not call unable to show the effect
for f in sorted(glob.glob(os.path.join(d, "*.json"))):
    hidden = os.path.basename(f).split(".")[0]
    j = json.load(open(f))
    named = j.get("missing_effect") or "none"
    table[hidden][named] += 1
    total += 1
    right += named == hidden
    hedged += bool(j.get("look_alikes"))
    own = next((c for c in j["candidates"] if c["effect"] == hidden), None)
    if not own or "cannot show" not in own.get("evidence", ""):
        shown += 1
        shown_right += named == hidden
    if os.environ.get("DETAILS") == "1":
        c = next((c for c in j["candidates"] if c["effect"] == named), j["candidates"][0])
        print(f"{os.path.basename(f)[:-5]:<55} named {named:<22} dBIC {c.get('delta_bic')} "
              f"explained {c['explained_fraction']:.5f} look-alikes {','.join(j.get('look_alikes', [])) or '-'}")
names = sorted({n for row in table.values() for n in row} | set(effects))
print("| hidden \\ named | " + " | ".join(names) + " |")
print("|---" * (len(names) + 1) + "|")
for h in effects:
    print(f"| {h} | " + " | ".join(str(table[h][n]) if table[h][n] else "" for n in names) + " |")
print(f"\n{right} of {total} right ({100 * right / max(1, total):.0f} %)")
print(f"{shown_right} of the {shown} cases whose recording explain does not call unable to show "
      f"the hidden effect ({100 * shown_right / max(1, shown):.0f} %)")
print(f"{hedged} of {total} verdicts list look-alikes the recording cannot tell from the named effect")

refits = sorted(glob.glob(os.path.join(d, "refit", "*", "after.json")))
if refits:
    def channel(j, name):
        return j["kinematic_parity"] if name == "kinematic_parity" else j["channels"][name]
    def outside(c):  # share of lags 1-25 outside the 99 % band
        ac = c["autocorrelation"][1:]
        return sum(abs(a) > c["band99"] for a in ac) / len(ac)
    def horizon(c):  # the fit over compare's prediction horizon (speed and position only)
        return c.get("horizon_fit_percent")
    def ljung_box(c):  # Q = N (N + 2) sum rho_k^2 / (N - k), lags 1-25; N from the 99 % band
        n = (2.5758 / c["band99"]) ** 2
        return n * (n + 2) * sum(a * a / (n - k) for k, a in enumerate(c["autocorrelation"][1:], 1))
    print("\n| case | channel | fit before | fit after | over the horizon, before -> after "
          "| lags outside the 99 % band, before -> after | Ljung-Box Q (25 lags), before -> after |")
    print("|---|---|---|---|---|---|---|")
    raised = whitened = horizon_raised = horizon_cases = affected_raised = q_fell = 0
    for f in refits:
        tag = os.path.basename(os.path.dirname(f))
        hidden = tag.split(".")[0]
        name = {"backlash": "kinematic_parity",
                "winding_resistance_temperature": "temp_motor"}.get(hidden, "velocity")
        b = channel(json.load(open(os.path.join(os.path.dirname(f), "before.json"))), name)
        a = channel(json.load(open(f)), name)
        raised += a["fit_percent"] > b["fit_percent"]
        whitened += outside(a) < outside(b) or (a["white"] and b["white"])
        q_fell += ljung_box(a) < ljung_box(b)
        over = "-"
        if horizon(a) is not None and horizon(b) is not None:
            horizon_cases += 1
            horizon_raised += horizon(a) > horizon(b)
            over = f"{horizon(b):.3f} % -> {horizon(a):.3f} %"
            affected_raised += horizon(a) > horizon(b)
        else:
            affected_raised += a["fit_percent"] > b["fit_percent"]
        print(f"| {tag} | {name} | {b['fit_percent']:.4f} % | {a['fit_percent']:.4f} % | {over} | "
              f"{100 * outside(b):.0f} % -> {100 * outside(a):.0f} %{' (white)' if a['white'] else ''} | "
              f"{ljung_box(b):.0f} -> {ljung_box(a):.0f} |")
    print(f"\none-step fit raised in {raised} of {len(refits)}; over the horizon in {horizon_raised} "
          f"of the {horizon_cases} speed cases; the affected channel's fit (over the horizon where "
          f"it has one) in {affected_raised} of {len(refits)}; residual whiter (fewer lags outside "
          f"the band, or white before and after) in {whitened} of {len(refits)}; Ljung-Box Q fell in "
          f"{q_fell} of {len(refits)} (the chi2 at 25 dof is 44.3 at 1 %)")
PY
