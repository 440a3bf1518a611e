#!/bin/bash
# The speed-for-accuracy trade of the coupling schedules (docs/coupling.md, issue 24): runs
# examples/sand_on_plate.yaml under rigid, explicit, implicit k = 1, 5, 20, 100 and modal
# n = 10, 40, each on the TET10 and the TET4 plate (same 16 × 16 × 2 cells), with frames every
# 1 ms so that the peak deflection is sampled finely, then tabulates wall clock against the
# rigid run (CPU seconds, user + system, from /usr/bin/time: less sensitive than wall clock to
# other load) and the errors against the finest run (explicit, TET10) with coupling_trade.py.
#
# usage: scripts/coupling_trade.sh OUT [TEPHRA]   (TEPHRA: the binary, default target/release/tephra)
# environment: ONLY="explicit_tet10 rigid_tet10 ..." runs a subset; THREADS (default 2).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:?usage: coupling_trade.sh OUT [TEPHRA]}
tephra=${2:-$root/target/release/tephra}
threads=${THREADS:-2}
mkdir -p "$out"
declare -A schedule=(
  [rigid]="rigid"
  [explicit]="explicit"
  [implicit1]="{implicit: {every: 1}}"
  [implicit5]="{implicit: {every: 5}}"
  [implicit20]="{implicit: {every: 20}}"
  [implicit100]="{implicit: {every: 100}}"
  [modal10]="{modal: {modes: 10, every: 1}}"
  [modal40]="{modal: {modes: 40, every: 1}}"
)
order="explicit rigid implicit1 implicit5 implicit20 implicit100 modal10 modal40"
for element in tet10 tet4; do
  for s in $order; do
    name=${s}_$element
    if [ -n "${ONLY:-}" ] && [[ " $ONLY " != *" $name "* ]]; then continue; fi
    if [ -f "$out/$name/summary.json" ]; then echo "$name: done before"; continue; fi
    echo "$name: $(date -u +%H:%M:%S)"
    /usr/bin/time -f "%U %S %e" -o "$out/$name.time" \
      "$tephra" run "$root/examples/sand_on_plate.yaml" --out "$out/$name" --quiet --threads "$threads" \
      --set "coupling=${schedule[$s]}" --set plate.mesh.box.element=$element \
      --set output.every=0.001 > "$out/$name.log" 2>&1 || echo "$name: failed (see $out/$name.log)"
  done
done
python3 "$root/scripts/coupling_trade.py" "$out"
