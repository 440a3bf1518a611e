#!/bin/sh
# Energy ledger of every DEM example at `step: auto` (docs/stability.md §7), release build:
#   sh docs/stability/ledger_auto.sh [out_dir]
# Durations are shortened where the full run takes minutes (given per example below); the
# columns are read from each run's summary.json and energy.csv.
set -e
cd "$(dirname "$0")/../.."
OUT=${1:-/tmp/tephra_ledger_auto}
BIN=target/release/tephra
mkdir -p "$OUT"
run() { # name, extra --set arguments...
    name=$1; shift
    nice -n 10 $BIN run "examples/$name.yaml" --quiet --out "$OUT/$name" --set time.step=auto --set output.vtk=false "$@" >/dev/null 2>&1 || true
    python3 - "$OUT/$name" "$name" <<'PY'
import csv, json, sys
d, name = sys.argv[1], sys.argv[2]
s = json.load(open(d + "/summary.json"))
rows = list(csv.DictReader(open(d + "/energy.csv")))
diss = float(rows[-1]["dissipated_damping"]) + float(rows[-1]["dissipated_friction"])
drift = float(rows[-1]["total"]) - float(rows[0]["total"]) - s["inserted_energy"]
print(f"| {name} | {s['time_step']:.4e} | {s['steps']} | {s['simulated_time']:.3g} | {s['wall_clock_seconds']:.1f} | "
      f"{s['energy_balance_relative_error']:.2e} | {drift / diss if diss else float('nan'):.2e} | {s['status']} |")
PY
}
echo "| example | Δt [s] | steps | t [s] | wall clock [s] | summary error | error / dissipated | status |"
echo "|---|---|---|---|---|---|---|---|"
run settle_box
run drum --set time.duration=1.0
run drum_cohesive --set time.duration=1.0
run sand_impact --set time.duration=0.5
run sand_impact_two_sizes --set time.duration=0.5
run sand_rubber --set time.duration=0.5
run chung_ooi_test1
