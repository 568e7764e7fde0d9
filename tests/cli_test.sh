#!/usr/bin/env bash
# End-to-end tests of the emadiag command line: outputs and exit statuses (0 ok, 1 bad data or
# model, 2 usage).
set -u
emadiag=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
failures=0
expect_status() {  # expected-status description command...
  local want=$1 what=$2
  shift 2
  "$@" >"$dir/out" 2>"$dir/err"
  local got=$?
  if [ "$got" -ne "$want" ]; then
    echo "FAIL: $what: exit $got, expected $want"; cat "$dir/out" "$dir/err"; failures=$((failures + 1))
  else
    echo "ok: $what"
  fi
}
expect_in() {  # file text description
  if grep -qF -- "$2" "$1"; then echo "ok: $3"; else echo "FAIL: $3: '$2' not in $1"; cat "$1"; failures=$((failures + 1)); fi
}

expect_status 0 "help" "$emadiag" --help
expect_status 0 "version" "$emadiag" --version
expect_in "$dir/out" "emadiag 0." "--version prints the version"
expect_status 2 "no subcommand" "$emadiag"
expect_status 2 "unknown option" "$emadiag" simulate --scenario all --out "$dir" --bogus
expect_status 0 "model base" "$emadiag" model base
cp "$dir/out" "$dir/base.toml"
expect_in "$dir/base.toml" "torque_constant_Nm_A = { value = 0.5" "model base prints the base parameters"
expect_status 0 "model check of what model base printed" "$emadiag" model check "$dir/base.toml"
printf '[model]\neffects = ["warp"]\n' > "$dir/bad.toml"
expect_status 1 "unknown effect" "$emadiag" model check "$dir/bad.toml"
expect_in "$dir/err" "unknown effect 'warp'" "unknown effect is named"
expect_status 0 "model effects" "$emadiag" model effects
expect_in "$dir/out" "cannot show without a speed or angle channel measured at the motor" "each effect states what a recording needs to show it"
expect_in "$dir/out" "4 x cogging_periods_per_rev x |omega| / 2 pi" "an angle-periodic effect states the rate it needs"
expect_status 0 "model residuals" "$emadiag" model residuals
expect_in "$dir/out" "cannot show below 1000 Hz" "each residual states the rate it needs"
expect_in "$dir/out" "cannot show with a speed derived from the rod position" "the kinematic parity states it needs a measured speed"
mkdir -p "$dir/a_directory"
expect_status 1 "a directory as the model" "$emadiag" model check "$dir/a_directory"
expect_in "$dir/err" "the model file is not a regular file" "a directory is refused as a model, not read as the base"
printf '[model]\neffects = ["\xff"]\n' > "$dir/not_utf8.toml"
expect_status 1 "a model file that is not UTF-8" "$emadiag" model check "$dir/not_utf8.toml"
expect_in "$dir/err" "not_utf8.toml:2:13: byte 0xFF is not valid UTF-8" "malformed UTF-8 is refused with its line and column"
printf 'time_s,velocity_rad_s\n-1e308,0\n1e308,0\n' > "$dir/infinite_step.csv"
expect_status 1 "time stamps with an infinite step" "$emadiag" inspect --data "$dir/infinite_step.csv"
expect_in "$dir/err" "infinite_step.csv:3: column 'time_s': the time stamps give a sample rate of 0 Hz" "a zero rate names the file, row and column"
expect_status 0 "scenarios" "$emadiag" scenarios
[ "$(wc -l < "$dir/out")" -eq 56 ] && echo "ok: 56 scenarios" || { echo "FAIL: scenario count"; failures=$((failures + 1)); }
expect_status 2 "bad scenario" "$emadiag" simulate --scenario sine-spring-low-gremlins --out "$dir/sim"
expect_status 0 "simulate" "$emadiag" simulate --scenario sine-spring-low-tc_bias --seconds 1 --out "$dir/sim" --units paper
expect_status 0 "simulate with an extra sensor fault" "$emadiag" simulate --scenario sine-constant-low-nominal --seconds 1 --sensor-fault bias:load:100:lbf --out "$dir/sim"
expect_in "$dir/sim/sine-constant-low-nominal.3k.csv" "extra_sensor_fault_1: bias on load" "extra fault labelled"
expect_status 2 "bad sensor fault" "$emadiag" simulate --scenario sine-constant-low-nominal --seconds 1 --sensor-fault bias:load:1:F --out "$dir/sim2"
expect_in "$dir/err" "unit 'F' does not fit load" "bad fault unit named"
[ ! -e "$dir/sim2" ] && echo "ok: nothing written for a bad option" || { echo "FAIL: output for a bad option"; failures=$((failures + 1)); }
expect_status 2 "a run length beyond a day" "$emadiag" simulate --scenario sine-constant-low-nominal --seconds 1e300 --out "$dir/simlong"
expect_in "$dir/err" "--seconds: Value 1e300 not in range" "the run length's limit named"
[ ! -e "$dir/simlong" ] && echo "ok: nothing written for a run length beyond a day" || { echo "FAIL: output for a run length beyond a day"; failures=$((failures + 1)); }
expect_status 0 "simulate at another rate" "$emadiag" simulate --scenario sine-constant-low-nominal --seconds 1 --rate 6000 --out "$dir/sim6"
[ -e "$dir/sim6/sine-constant-low-nominal.6k.csv" ] && echo "ok: --rate 6000 writes the 6 kHz group" || { echo "FAIL: no 6k file"; failures=$((failures + 1)); }
expect_status 0 "a rate that does not divide the stand's step" "$emadiag" simulate --scenario sine-constant-low-nominal --seconds 1 --rate 10000 --out "$dir/sim10"
[ -e "$dir/sim10/sine-constant-low-nominal.10k.csv" ] && [ -e "$dir/sim10/sine-constant-low-nominal.30k.csv" ] && echo "ok: --rate 10000 steps the stand at 30 kHz" || { echo "FAIL: no 10k / 30k files"; failures=$((failures + 1)); }
expect_status 2 "a rate that is not whole kHz" "$emadiag" simulate --scenario sine-constant-low-nominal --seconds 1 --rate 2500 --out "$dir/sim5"
expect_in "$dir/err" "--rate 2500: expected a whole number of kHz from 1000 to 12000 Hz" "bad rate named"
expect_status 2 "a rate of 5500 Hz is a usage error (issue 32 item 10)" "$emadiag" simulate --scenario sine-constant-low-nominal --seconds 1 --rate 5500 --out "$dir/sim55"
expect_in "$dir/err" "--rate 5500: expected a whole number of kHz" "the rate named"
printf '[parameters]\ninertia_kg_m2 = { value = inf, min = 1e-9, max = inf }\n' > "$dir/inf_inertia.toml"
expect_status 1 "an infinite inertia in a model (issue 32 item 5)" "$emadiag" model check "$dir/inf_inertia.toml"
expect_in "$dir/err" "inf_inertia.toml:2: parameter 'inertia_kg_m2': value inf is not a finite number" "the file, row and parameter named"
printf '[parameters]\ninertia_kg_m2 = { value = 1e-300, min = 1e-300 }\n' > "$dir/tiny_inertia.toml"
expect_status 1 "an inertia of 1e-300 kg m^2" "$emadiag" model check "$dir/tiny_inertia.toml"
expect_in "$dir/err" "is more than 6 decades outside the catalog's range" "an absurd value named as such"
[ ! -e "$dir/sim5" ] && echo "ok: nothing written for a bad rate" || { echo "FAIL: output for a bad rate"; failures=$((failures + 1)); }
expect_status 0 "simulate a warm-up with a load step" "$emadiag" simulate --scenario sine-constant-low-nominal --seconds 2 --cold-start --load-step 1:0.5 --out "$dir/step"
expect_in "$dir/step/sine-constant-low-nominal.3k.csv" "# load_step: 1:0.5" "the load step is in the metadata"
expect_status 2 "a load step after the run" "$emadiag" simulate --scenario sine-constant-low-nominal --seconds 2 --load-step 3:0.5 --out "$dir/step3"
expect_in "$dir/err" "--load-step '3:0.5': the step at 3 s is after the end of the run (2 s)" "late load step named"
expect_status 2 "a malformed load step" "$emadiag" simulate --scenario sine-constant-low-nominal --seconds 2 --load-step 1:x --out "$dir/stepx"
expect_in "$dir/err" "--load-step '1:x': expected SECONDS:FACTOR" "malformed load step named"
[ ! -e "$dir/step3" ] && [ ! -e "$dir/stepx" ] && echo "ok: nothing written for a bad load step" || { echo "FAIL: output for a bad load step"; failures=$((failures + 1)); }
# Stopped by a signal mid-write, simulate leaves no NAME.*.csv.part behind (lib/io/part_files.h).
"$emadiag" simulate --scenario all --seconds 180 --threads 2 --out "$dir/killed" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 100); do compgen -G "$dir/killed/*.part" >/dev/null && break; sleep 0.1; done
compgen -G "$dir/killed/*.part" >/dev/null && echo "ok: simulate is writing" || { echo "FAIL: no .part file while simulating"; failures=$((failures + 1)); }
kill -TERM "$pid"
wait "$pid"
got=$?
[ "$got" -eq 143 ] && echo "ok: SIGTERM ends simulate with 128 + 15" || { echo "FAIL: exit $got after SIGTERM, expected 143"; failures=$((failures + 1)); }
! compgen -G "$dir/killed/*.part" >/dev/null && echo "ok: no .part file left after SIGTERM" || { echo "FAIL: .part files left: $(ls "$dir/killed")"; failures=$((failures + 1)); }
expect_status 0 "inspect" "$emadiag" inspect --data "$dir/sim/sine-spring-low-tc_bias.3k.csv" --json "$dir/inspect.json"
expect_in "$dir/inspect.json" '"sample_rate_hz": 3000.0' "inspect JSON has the rate"
expect_in "$dir/inspect.json" '"temp_nut"' "inspect JSON has the channels"
expect_in "$dir/sim/sine-spring-low-tc_bias.3k.csv" "temp_nut_F" "paper units in the header"
printf 'time_s,position_m\n0,1\n1,abc\n' > "$dir/badrec.csv"
expect_status 1 "inspect --json of an existing directory (issue 32 item 6)" "$emadiag" inspect --data "$dir/sim/sine-spring-low-tc_bias.3k.csv" --json "$dir/a_directory"
expect_in "$dir/err" "a_directory: that is a directory, not a file" "the directory named"
[ ! -e "$dir/a_directory.part" ] && echo "ok: no .part left beside the directory" || { echo "FAIL: a_directory.part left"; failures=$((failures + 1)); }
printf 'time_s,position_m\n0,1\n0.001,1\0002\n0.002,1\n' > "$dir/nul.csv"
expect_status 1 "a NUL inside a cell (issue 32 item 9)" "$emadiag" inspect --data "$dir/nul.csv"
expect_in "$dir/err" "column 'position_m': '1\\x002' is not a number" "the NUL shown, the cell not cut at it"
expect_status 1 "a device as the recording (issue 32 item 9)" "$emadiag" inspect --data /dev/zero
expect_in "$dir/err" "/dev/zero: the recording is not a regular file" "the device named"
expect_status 1 "a directory as the recording" "$emadiag" compare --data "$dir/a_directory" --model base
expect_in "$dir/err" "a_directory: the recording is not a regular file" "the directory named"
printf 'time_s,position_m\n0,1\n1,1\n2,1' > "$dir/cut.csv"
expect_status 1 "a last row without its line end (issue 32 item 11)" "$emadiag" inspect --data "$dir/cut.csv"
expect_in "$dir/err" "cut.csv:4: the last row has no line end" "the cut row named"
expect_status 1 "bad recording" "$emadiag" inspect --data "$dir/badrec.csv" --json "$dir/never.json"
expect_in "$dir/err" "badrec.csv:3: column 'position_m'" "bad cell named by row and column"
[ ! -e "$dir/never.json" ] && echo "ok: no JSON on failure" || { echo "FAIL: JSON written on failure"; failures=$((failures + 1)); }

# import: the rig's logger file, read through a mapping (doc/your-data.md), one recording a cycle.
rig="$(cd "$(dirname "$0")" && pwd)/data/cranfield/normal_2cycles.csv"
cat > "$dir/rig.toml" <<'TOML'
[time]
column = "time"
[channels]
position_cmd_mm = "set_point"
position_mm = "set_point - position_error"
current_A = "current"
[segments]
by = "group"
metadata = ["load", "fault_type"]
TOML
expect_status 0 "import through a mapping" "$emadiag" import --data "$rig" --map "$dir/rig.toml" --constant load_kgf=20 --out "$dir/imported" --json "$dir/imported.json"
expect_in "$dir/out" "normal_2cycles-group_51.csv: 324 rows at 25 Hz" "import writes one recording a cycle"
expect_in "$dir/imported/normal_2cycles-group_1.csv" "time_s,current_A,position_cmd_mm,position_mm,load_kgf" "imported channels in the mapping's units"
expect_in "$dir/imported/normal_2cycles-group_51.csv" "# load: 40" "a label column becomes metadata"
expect_status 0 "inspect an imported recording" "$emadiag" inspect --data "$dir/imported/normal_2cycles-group_1.csv"
expect_in "$dir/out" "324 rows, 25 Hz" "the imported recording reads back"
expect_status 1 "import without a segment column" "$emadiag" import --data "$rig" --time time --column current_A=current --out "$dir/imported2"
expect_in "$dir/err" "normal_2cycles.csv:326: column 'time': time must increase strictly" "the clock's restart named by row"
expect_status 1 "import of a column the file lacks" "$emadiag" import --data "$rig" --map "$dir/rig.toml" --column velocity_rpm=speed --out "$dir/imported3"
expect_in "$dir/err" "column 'speed': no such column" "the missing column named"
expect_in "$dir/err" "'position_error'" "the file's columns listed"
# effort: the rig's healthy cycles as the reference, a lack-of-lubrication cycle judged.
data_dir="$(cd "$(dirname "$0")" && pwd)/data/cranfield"
expect_status 0 "import the healthy cycles" "$emadiag" import --data "$data_dir/normal_20kgf_runs1-5.csv" --map "$dir/rig.toml" --out "$dir/healthy"
expect_status 0 "import the lack-of-lubrication cycles" "$emadiag" import --data "$data_dir/lackLubrication1_20kgf_run1.csv" --map "$dir/rig.toml" --out "$dir/lol"
expect_status 0 "effort against a healthy reference" "$emadiag" effort --reference "$dir"/healthy/*group_[2-9].csv "$dir"/healthy/*group_1[0-9].csv "$dir"/healthy/*group_2[0-5].csv --data "$dir/lol/lackLubrication1_20kgf_run1-group_1.csv" --lead-mm 5 --json "$dir/effort.json"
expect_in "$dir/out" "More friction against the healthy reference" "lack of lubrication named more friction"
expect_in "$dir/out" "Sampled at 25 Hz" "the rate's caution printed"
expect_in "$dir/effort.json" '"verdict": "more_friction"' "effort JSON has the verdict"
expect_status 1 "effort with too few healthy cycles" "$emadiag" effort --reference "$dir"/healthy/*group_[2-4].csv --data "$dir/lol/lackLubrication1_20kgf_run1-group_1.csv"
expect_in "$dir/err" "at least 5" "the reference's size named"

expect_status 0 "simulate for residuals" "$emadiag" simulate --scenario sine-spring-low-tc_bias --seconds 60 --onset 45 --out "$dir/res"
expect_status 0 "residuals" "$emadiag" residuals --data "$dir/res/sine-spring-low-tc_bias.3k.csv" --model base --out "$dir/res/r.csv" --json "$dir/res/r.json"
expect_in "$dir/res/r.json" '"points_to": "temp_nut"' "residuals point to the nut thermocouple"
expect_in "$dir/res/r.csv" "time_s,kinematic,tracking" "residual CSV header"
expect_status 0 "residual features" "$emadiag" residuals --data "$dir/res/sine-spring-low-tc_bias.3k.csv" --out "$dir/res/r2.csv" --features "$dir/res/f.csv"
expect_in "$dir/res/f.csv" "time_s,kinematic_mean,kinematic_rms,kinematic_peak,kinematic_cusum" "feature CSV header"
mv "$dir/res/sine-spring-low-tc_bias.24k.csv" "$dir/res/elsewhere.csv"
expect_status 0 "residuals without the 24 kHz file" "$emadiag" residuals --data "$dir/res/sine-spring-low-tc_bias.3k.csv" --out "$dir/res/r3.csv"
expect_in "$dir/err" "accel_x, accel_y, accel_z, accel_nut, accel_common disabled: channel(s) accel_x" "disabled residuals named"
expect_status 1 "residuals with a calibration longer than the data" "$emadiag" residuals --data "$dir/res/sine-spring-low-tc_bias.3k.csv" --out "$dir/res/r4.csv" --calibration-s 100
[ ! -e "$dir/res/r4.csv" ] && echo "ok: no residual CSV on failure" || { echo "FAIL: CSV written on failure"; failures=$((failures + 1)); }
# A 13 s recording checked against a healthy one's baselines.
expect_status 0 "simulate a healthy reference" "$emadiag" simulate --scenario sine-spring-low-nominal --seconds 45 --out "$dir/healthy_ref"
expect_status 0 "simulate a short faulty recording" "$emadiag" simulate --scenario sine-spring-low-tc_bias --seconds 13 --onset 3 --seed 9 --out "$dir/short"
expect_status 1 "a 13 s recording without a reference" "$emadiag" residuals --data "$dir/short/sine-spring-low-tc_bias.3k.csv" --out "$dir/short/r0.csv"
expect_in "$dir/err" "or check it against a healthy recording: --reference" "the refusal points to --reference"
expect_status 0 "residuals against a healthy reference" "$emadiag" residuals --data "$dir/short/sine-spring-low-tc_bias.3k.csv" --reference "$dir/healthy_ref/sine-spring-low-nominal.3k.csv" --out "$dir/short/r.csv" --baselines-out "$dir/short/b.json" --json "$dir/short/r.json"
expect_in "$dir/out" "decision: temp_nut" "the 13 s recording's thermocouple fault isolated"
expect_in "$dir/short/r.json" '"tested_from_s": 2.0' "tested after the observers settle"
expect_status 0 "residuals against stored baselines" "$emadiag" residuals --data "$dir/short/sine-spring-low-tc_bias.3k.csv" --baselines "$dir/short/b.json" --out "$dir/short/r2.csv"
expect_in "$dir/out" "decision: temp_nut" "the stored baselines give the same decision"
printf '{"baselines": [{"residual": "tracking", "mu": 0, "sigma": -1, "rms0": 1}]}' > "$dir/short/bad.json"
expect_status 1 "bad baselines" "$emadiag" residuals --data "$dir/short/sine-spring-low-tc_bias.3k.csv" --baselines "$dir/short/bad.json" --out "$dir/short/r3.csv"
expect_in "$dir/err" "bad.json: baselines[0] (tracking): sigma and rms0 must be positive" "the bad entry named"

expect_status 0 "simulate as MAT-files" "$emadiag" simulate --scenario sine-spring-low-tc_bias --seconds 60 --onset 45 --format mat --units paper --out "$dir/resmat"
expect_status 0 "inspect a MAT-file" "$emadiag" inspect --data "$dir/resmat/sine-spring-low-tc_bias.24k.mat" --json "$dir/resmat/i.json"
expect_in "$dir/out" "sine-spring-low-tc_bias.24k.mat: 1440000 rows, 24000 Hz" "inspect reads the MAT-file's rate and length"
expect_in "$dir/resmat/i.json" '"scenario": "sine-spring-low-tc_bias"' "the MAT-file's metadata comes back"
expect_status 0 "residuals from MAT-files" "$emadiag" residuals --data "$dir/resmat/sine-spring-low-tc_bias.3k.mat" --model base --out "$dir/resmat/r.csv" --json "$dir/resmat/r.json"
expect_in "$dir/err" "reading $dir/resmat/sine-spring-low-tc_bias.24k.mat with" "NAME.3k.mat finds NAME.24k.mat"
expect_in "$dir/resmat/r.json" '"points_to": "temp_nut"' "residuals from MAT-files point to the nut thermocouple"
expect_status 0 "identify from a MAT-file" "$emadiag" identify --data "$dir/resmat/sine-spring-low-tc_bias.3k.mat" --seconds 20 --model base --fix winding_resistance_ohm --out "$dir/resmat/m.toml" --json "$dir/resmat/m.json"
expect_in "$dir/resmat/m.json" '"torque_constant_Nm_A"' "identify from a MAT-file has the parameters"
printf 'time_s,position_m\n0,0\n1,0\n' > "$dir/text.mat"
expect_status 1 "a text file named .mat" "$emadiag" inspect --data "$dir/text.mat"
expect_in "$dir/err" "text.mat: not a MAT-file" "a file that is not a MAT-file is named"

expect_status 0 "simulate for identification" "$emadiag" simulate --scenario sine-spring-high-nominal --seconds 4 --out "$dir/id"
expect_status 0 "identify" "$emadiag" identify --data "$dir/id/sine-spring-high-nominal.3k.csv" --model base --fix winding_resistance_ohm --out "$dir/id/m.toml" --json "$dir/id/m.json"
expect_in "$dir/out" "rows, one-step rows beyond 4 robust sigmas" "identify leaves out the outlying one-step rows by default"
expect_in "$dir/id/m.json" '"torque_constant_Nm_A"' "identify JSON has the parameters"
expect_status 0 "identify by plain least squares" "$emadiag" identify --data "$dir/id/sine-spring-high-nominal.3k.csv" --model base --fix winding_resistance_ohm --no-compensate-input-noise --leave-out-beyond 0 --out "$dir/id/plain.toml"
! grep -q "robust sigmas" "$dir/out" && echo "ok: plain least squares keeps every row" || { echo "FAIL: rows left out with --leave-out-beyond 0"; failures=$((failures + 1)); }
cmp -s "$dir/id/m.toml" "$dir/id/plain.toml" && { echo "FAIL: plain least squares gave the defaults' model"; failures=$((failures + 1)); } || echo "ok: plain least squares is another fit"
expect_status 2 "a switch and its opposite together" "$emadiag" identify --data "$dir/id/sine-spring-high-nominal.3k.csv" --compensate-input-noise --no-compensate-input-noise --out "$dir/id/x.toml"
expect_status 0 "identify --help" "$emadiag" identify --help
expect_in "$dir/out" "--no-compensate-input-noise" "the switch's off form is in the help"
! grep -q "{false}" "$dir/out" && echo "ok: the help shows no negated-flag default" || { echo "FAIL: identify --help shows '{false}'"; failures=$((failures + 1)); }
expect_status 2 "identify --leave-out-beyond negative" "$emadiag" identify --data "$dir/id/sine-spring-high-nominal.3k.csv" --leave-out-beyond -1 --out "$dir/id/x.toml"
expect_in "$dir/id/m.json" '"fit_percent"' "identify JSON has the fits"
expect_status 0 "identify with every parameter free holds what a warm stand cannot determine" "$emadiag" identify --data "$dir/id/sine-spring-high-nominal.3k.csv" --out "$dir/id/free.toml" --json "$dir/id/free.json"
expect_in "$dir/out" "held at its start" "each held parameter has a note"
! grep -q '"held_undetermined": \[\]' "$dir/id/free.json" && echo "ok: the JSON lists the held parameters" || { echo "FAIL: nothing held on a warm stand"; failures=$((failures + 1)); }
# under a constant load opposing the motion the torque constant and the efficiency trade off (and
# 4 s of a warm stand leave thermal parameters undetermined): not usable
expect_status 0 "simulate 4 s under a constant load" "$emadiag" simulate --scenario sine-constant-high-nominal --seconds 4 --out "$dir/idc"
expect_status 0 "identify with every parameter free under a constant load" "$emadiag" identify --data "$dir/idc/sine-constant-high-nominal.3k.csv" --out "$dir/idc/free.toml" --json "$dir/idc/free.json"
expect_in "$dir/idc/free.json" '"usable": false' "4 s under a constant load: the fit with every parameter free is not usable"
expect_in "$dir/out" "usable: NO: " "identify says it is not usable"
expect_in "$dir/out" "are correlated (rho = " "and why: the correlations"
expect_status 1 "identify --require-usable refuses it" "$emadiag" identify --data "$dir/idc/sine-constant-high-nominal.3k.csv" --require-usable --out "$dir/id/refused.toml" --json "$dir/id/refused.json"
expect_in "$dir/err" "--require-usable: the fit is not usable (" "the refusal names what is not determined"
[ ! -e "$dir/id/refused.toml" ] && echo "ok: no model written when refused" || { echo "FAIL: model written though unusable"; failures=$((failures + 1)); }
expect_in "$dir/id/m.json" '"usable"' "identify JSON says whether the fit is usable"
expect_status 0 "simulate a short recording with more friction" "$emadiag" simulate --scenario sine-spring-high-nominal --seconds 4 --seed 5 --truth-effect coulomb_friction --out "$dir/worn"
expect_status 0 "compare against a healthy recording" "$emadiag" compare --data "$dir/worn/sine-spring-high-nominal.3k.csv" --reference "$dir/id/sine-spring-high-nominal.3k.csv" --json "$dir/worn/changes.json"
expect_in "$dir/out" "viscous_friction_Nm_s_rad up by" "the added friction found as a change"
expect_in "$dir/worn/changes.json" '"changed": true' "compare --reference JSON lists the changes"
expect_status 0 "explain against a healthy recording" "$emadiag" explain --data "$dir/worn/sine-spring-high-nominal.3k.csv" --reference "$dir/id/sine-spring-high-nominal.3k.csv"
expect_in "$dir/out" "viscous_friction_Nm_s_rad up by" "explain --reference says what changed"
expect_status 1 "identify --fit-undetermined fits them, and does not converge" "$emadiag" identify --data "$dir/id/sine-spring-high-nominal.3k.csv" --fit-undetermined --out "$dir/id/free2.toml"
expect_status 0 "the identified model reads back" "$emadiag" model check "$dir/id/m.toml"
expect_status 1 "identify stopped at the iteration limit" "$emadiag" identify --data "$dir/id/sine-spring-high-nominal.3k.csv" --max-iterations 1 --out "$dir/id/never.toml" --json "$dir/id/fail.json"
expect_in "$dir/err" "did not converge" "non-convergence is said"
expect_in "$dir/id/fail.json" '"converged": false' "failure JSON says so"
[ ! -e "$dir/id/never.toml" ] && echo "ok: no model written on failure" || { echo "FAIL: model written on failure"; failures=$((failures + 1)); }
expect_status 2 "identify with an unknown fixed parameter" "$emadiag" identify --data "$dir/id/sine-spring-high-nominal.3k.csv" --fix warp_factor=3 --out "$dir/id/x.toml"
expect_in "$dir/err" "unknown parameter 'warp_factor'" "unknown parameter named"
expect_status 2 "identify --fix with a value that is not a number" "$emadiag" identify --data "$dir/id/sine-spring-high-nominal.3k.csv" --fix "efficiency= 0.85" --out "$dir/id/x.toml"
expect_in "$dir/err" "--fix efficiency= 0.85: ' 0.85' is not a number" "the --fix value is named"
[ ! -e "$dir/id/x.toml" ] && echo "ok: no model written on a bad --fix" || { echo "FAIL: model written on a bad --fix"; failures=$((failures + 1)); }
expect_status 1 "identify --out of an existing directory (issue 32 item 6)" "$emadiag" identify --data "$dir/id/sine-spring-high-nominal.3k.csv" --out "$dir/a_directory"
expect_in "$dir/err" "--out $dir/a_directory: that is a directory, not a file" "the --out named"
[ ! -e "$dir/a_directory.ledger.json" ] && echo "ok: no ledger entry for a model that cannot be saved" || { echo "FAIL: a ledger for an unsaved model"; failures=$((failures + 1)); }
expect_status 2 "identify --add twice" "$emadiag" identify --data "$dir/id/sine-spring-high-nominal.3k.csv" --add spall --add spall --out "$dir/id/x.toml"

printf '[classifier]\nnetworks = 0\n' > "$dir/zero.toml"
expect_status 1 "study with zero networks" "$emadiag" study --config "$dir/zero.toml" --out "$dir/study-bad"
expect_in "$dir/err" "'classifier.networks'" "the bad study key is named"
[ ! -e "$dir/study-bad" ] && echo "ok: nothing written for a bad study config" || { echo "FAIL: study wrote on a bad config"; failures=$((failures + 1)); }
printf '[splits]\nnames = ["load"]\n[data]\nconditions = ["sine-constant-low", "triangle-spring-low"]\n' > "$dir/split.toml"
expect_status 1 "study with an impossible split" "$emadiag" study --config "$dir/split.toml" --out "$dir/study-bad"
expect_in "$dir/err" "need both levels" "the impossible split is explained"
printf '[data]\nstand = "foreign/warp_drive"\n' > "$dir/stand.toml"
expect_status 1 "study on an unknown stand" "$emadiag" study --config "$dir/stand.toml" --out "$dir/study-bad"
expect_in "$dir/err" "'data.stand': 'foreign/warp_drive' is not a stand" "the unknown stand is named"
expect_in "$dir/err" "housing_node" "the stands there are are listed"
printf '[data]\nstand = "foreign/reference"\n[hybrid]\nmodels = ["true"]\n' > "$dir/true.toml"
expect_status 1 "study with the foreign stand's true model" "$emadiag" study --config "$dir/true.toml" --out "$dir/study-bad"
expect_in "$dir/err" "no true model" "a true model the foreign stand lacks is refused"
expect_status 0 "quick study" "$emadiag" study --quick --out "$dir/study"
expect_in "$dir/study/summary.json" '"data_driven"' "study summary has the data-driven pipeline"
expect_in "$dir/study/summary.json" '"hybrid"' "study summary has the hybrid pipeline"
expect_in "$dir/study/summary.json" '"command": "' "study summary says what wrote it"
expect_in "$dir/study/report.html" "<svg" "study report has plots"
expect_in "$dir/out" "papers (Balaban 2009)" "study prints the table beside the papers"
expect_in "$dir/out" "data-driven committee" "study prints the committees' row"
expect_in "$dir/study/summary.json" '"interval95"' "study summary has the committee's interval"
expect_in "$dir/study/metrics.csv" ',committee,' "metrics.csv has the committee's rows"

expect_status 0 "simulate for the workbench" "$emadiag" simulate --scenario sine-spring-high-nominal --seconds 3 --truth-effect cogging_torque --out "$dir/wb"
expect_status 0 "compare" "$emadiag" compare --data "$dir/wb/sine-spring-high-nominal.3k.csv" --model base --json "$dir/wb/cmp.json" --report "$dir/wb/rep"
expect_in "$dir/wb/cmp.json" '"overall_fit_percent"' "compare JSON has the overall fit"
expect_status 0 "compare --predictions" "$emadiag" compare --data "$dir/wb/sine-spring-high-nominal.3k.csv" --model base --predictions "$dir/wb/predictions.csv"
expect_in "$dir/wb/predictions.csv" "recording,channel,time_s,unit,measured,predicted" "the predictions CSV's header"
expect_in "$dir/wb/predictions.csv" ",velocity," "the predictions CSV has the speed's rows"
expect_status 1 "compare --predictions into a directory that is not there" "$emadiag" compare --data "$dir/wb/sine-spring-high-nominal.3k.csv" --model base --predictions "$dir/no/such/dir/p.csv"
python3 - "$dir/wb/cmp.json" <<'PY' && echo "ok: compare JSON says what wrote it" || { echo "FAIL: compare JSON's provenance"; failures=$((failures + 1)); }
import json, sys
e = json.load(open(sys.argv[1]))["emadiag"]
assert e["format"] == 1 and e["version"].count(".") == 2, e
assert " compare --data " in e["command"] and e["command"].endswith("--report " + sys.argv[1].rsplit("/", 1)[0] + "/rep"), e
PY
expect_in "$dir/wb/cmp.json" '"fit_percent"' "compare JSON has per-channel fits"
expect_in "$dir/wb/cmp.json" '"horizon_fit_percent"' "compare JSON has the speed's fit over the horizon"
expect_in "$dir/wb/rep/report.html" "fit % over 0.1 s" "compare report has the fit over the horizon"
# only time, velocity, current and load: a model with cogging needs the rotor angle (the position)
cut -d, -f1,4,5,6 "$dir/wb/sine-spring-high-nominal.3k.csv" > "$dir/wb/no-position.csv"
expect_status 1 "identify --add cogging_torque without a position channel" "$emadiag" identify --data "$dir/wb/no-position.csv" --model base --add cogging_torque --out "$dir/wb/no-position.toml" --json "$dir/wb/no-position.json"
expect_in "$dir/err" "depends on the rotor angle" "the missing position is named"
[ ! -e "$dir/wb/no-position.toml" ] && [ ! -e "$dir/wb/no-position.json" ] && echo "ok: no model written without the position" || { echo "FAIL: output without the position"; failures=$((failures + 1)); }
# no load channel (no load cell): refused with what to do; estimated with unmeasured_load
awk -F, -v OFS=, '/^#/ {print; next} {print $1,$2,$3,$4,$5,$7,$8}' "$dir/wb/sine-spring-high-nominal.3k.csv" > "$dir/wb/no-load.csv"
expect_status 1 "identify without a load channel" "$emadiag" identify --data "$dir/wb/no-load.csv" --out "$dir/wb/no-load.toml"
expect_in "$dir/err" "--add unmeasured_load" "the missing load names how to estimate it"
expect_status 0 "identify --add unmeasured_load without a load channel" "$emadiag" identify --data "$dir/wb/no-load.csv" --add unmeasured_load --out "$dir/wb/no-load.toml" --json "$dir/wb/no-load.json"
expect_in "$dir/out" "has no load channel: the load is estimated as F = F0 + k x" "identify states the estimated load"
expect_in "$dir/out" "torque_constant_Nm_A held at its start" "identify holds the torque constant's scale"
expect_status 0 "explain with the estimated load" "$emadiag" explain --data "$dir/wb/no-load.csv" --model "$dir/wb/no-load.toml" --fix torque_constant_Nm_A --json "$dir/wb/no-load.explain.json"
expect_in "$dir/out" "estimated by the model's unmeasured_load" "explain cautions the estimated load"
python3 - "$dir/wb/no-load.explain.json" <<'PY' && echo "ok: explain's JSON has a kind of doc/formats.md and its refused list" || { echo "FAIL: explain's JSON kind"; failures=$((failures + 1)); }
import json, sys
j = json.load(open(sys.argv[1]))
kinds = {"effect_missing", "sensor_fault", "model_off", "misfit_unexplained", "nothing_missing"}
assert j["kind"] in kinds, j["kind"]
assert (j["kind"] == "effect_missing") == (j["missing_effect"] is not None)
assert all(set(r) == {"effect", "reason"} for r in j["refused"])
PY
# a named effect: explain prints the identify command that adds it, with the shape it chose held
expect_status 0 "simulate cogging in the truth" "$emadiag" simulate --scenario sine-spring-high-nominal --seconds 10 --truth-effect cogging_torque --out "$dir/cog"
expect_status 0 "explain names the cogging" "$emadiag" explain --data "$dir/cog/sine-spring-high-nominal.3k.csv" --model base --json "$dir/cog/x.json"
expect_in "$dir/out" "refitted at 36 cogging_periods_per_rev" "the verdict says the period count it found"
expect_in "$dir/out" "next: emadiag identify --data $dir/cog/sine-spring-high-nominal.3k.csv --model base --add cogging_torque --fix cogging_periods_per_rev=36 --out MODEL.toml" "explain's next: line adds the effect with its period count"
expect_in "$dir/cog/x.json" '"cogging_periods_per_rev": 36.0' "explain's JSON has the chosen shape"
expect_in "$dir/wb/rep/report.html" "<svg" "compare report has plots"
if command -v chromium >/dev/null 2>&1; then  # Debian's chromium: render the page, look at it
  # Flags as this machine class needs them headless as root: no sandbox, no GPU, and none of the
  # background connections a closed network refuses.
  browse=(timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-background-networking
    --disable-component-update --disable-sync --no-first-run --user-data-dir="$dir/chromium")
  "${browse[@]}" --dump-dom "file://$dir/wb/rep/report.html" > "$dir/wb/dom.html" 2>/dev/null
  [ "$(grep -o '<svg' "$dir/wb/dom.html" | wc -l)" -ge 4 ] && echo "ok: chromium parses the report's plots" || { echo "FAIL: chromium DOM"; failures=$((failures + 1)); }
  "${browse[@]}" --window-size=1100,1300 --screenshot="$dir/wb/shot.png" "file://$dir/wb/rep/report.html" > /dev/null 2>&1
  read -r ink colours < <(/usr/bin/python3 "$(dirname "$0")/png_ink.py" "$dir/wb/shot.png" 2>/dev/null || echo "0 0")
  # the page's first screen: tables, bars and lines in red and blue on white (about 12 % drawn)
  awk -v i="$ink" -v c="$colours" 'BEGIN { exit !(i > 0.03 && c >= 4) }' && echo "ok: chromium draws the report's plots ($ink of the screen, $colours colours)" || { echo "FAIL: chromium render ($ink drawn, $colours colours)"; failures=$((failures + 1)); }
else
  echo "skip: chromium not installed, the report was not rendered"
fi
: > "$dir/wb/a-file"
expect_status 1 "a report directory that is a file" "$emadiag" compare --data "$dir/wb/sine-spring-high-nominal.3k.csv" --model base --report "$dir/wb/a-file"
expect_in "$dir/err" "that is a file, not a directory" "a report path that is a file is named"
expect_status 1 "a study directory that is a file" "$emadiag" study --quick --out "$dir/wb/a-file"
expect_in "$dir/err" "--out $dir/wb/a-file: that is a file" "a study path that is a file is named"
awk 'BEGIN { print "time_s,velocity_rad_s,current_A,load_N"; for (k = 0; k <= 3000; k++) printf "%.3f,0.01,0.1,10\n", k / 1000 }' > "$dir/wb/still.csv"
expect_status 1 "compare on a recording with no motion" "$emadiag" compare --data "$dir/wb/still.csv" --model base --json "$dir/wb/still.json"
expect_in "$dir/err" "barely moves" "no motion is said"
[ ! -e "$dir/wb/still.json" ] && echo "ok: nothing written for no motion" || { echo "FAIL: JSON written for no motion"; failures=$((failures + 1)); }
head -n 1000 "$dir/wb/still.csv" > "$dir/wb/short.csv"
printf 'time_s,position_m,temp_nut_K\n0,0,300\n0.5,0.0001,300\n1,0.0002,300\n1.5,0.0003,300\n2,0.0004,300\n2.5,0.0005,300\n' > "$dir/no_generator.csv"
expect_status 1 "residuals when every generator is disabled (issue 32 item 9)" "$emadiag" residuals --data "$dir/no_generator.csv" --out "$dir/no_generator_r.csv"
expect_in "$dir/err" "no residual generator can run on this recording" "the reason is the disabled generators, not the length"
expect_status 2 "explain --fix of a parameter the model lacks (issue 32 item 10)" "$emadiag" explain --data "$dir/wb/sine-spring-high-nominal.3k.csv" --model base --fix bogus
expect_in "$dir/err" "--fix bogus: unknown parameter" "the --fix named"
expect_status 2 "explain --candidate of an effect the catalog lacks" "$emadiag" explain --data "$dir/wb/sine-spring-high-nominal.3k.csv" --model base --candidate warp_drive
expect_in "$dir/err" "--candidate warp_drive: unknown effect 'warp_drive'; the catalog has:" "the unknown candidate named, with the catalog"
expect_status 2 "explain --candidate of a structural choice" "$emadiag" explain --data "$dir/wb/sine-spring-high-nominal.3k.csv" --model base --candidate power_flow_switch
expect_in "$dir/err" "--candidate power_flow_switch: the model has it already, or explain never names it" "the refused candidate named"
expect_status 1 "explain on too short a recording" "$emadiag" explain --data "$dir/wb/short.csv" --model base
expect_in "$dir/err" "at least 2 s" "too short is said"
expect_status 2 "identify --add an unknown effect" "$emadiag" identify --data "$dir/wb/sine-spring-high-nominal.3k.csv" --add warp_drive --out "$dir/wb/x.toml"
expect_in "$dir/err" "warp_drive" "the unknown effect is named"
[ ! -e "$dir/wb/x.toml" ] && echo "ok: no model written for an unknown effect" || { echo "FAIL: model written"; failures=$((failures + 1)); }

if [ "$failures" -ne 0 ]; then echo "$failures CLI check(s) failed"; exit 1; fi
echo "all CLI checks passed"
