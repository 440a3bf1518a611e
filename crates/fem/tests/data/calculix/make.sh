#!/usr/bin/env bash
# Regenerates the CalculiX reference data of tests/calculix_plate.rs (run from the
# repository root; needs `apt-get install -y calculix-ccx`, checked with CalculiX 2.20).
# For each mesh: the plate bench writes the deck (tephra's nodes and elements, C3D4/C3D10,
# fixed side-face nodes, *DLOAD P<face> on the top faces); the deck's *NODE PRINT is widened
# to every node, ccx solves it (static displacements in <name>.dat), and a copy of the
# model data with a *FREQUENCY step for 6 modes gives <name>_freq.dat.
set -euo pipefail
DATA=crates/fem/tests/data/calculix
WORK=$(mktemp -d)
for cfg in "tet10 6 2" "tet4 10 2"; do
  set -- $cfg
  name="plate_$1_$2x$2x$3"
  cargo test -q -p tephra-fem --bench plate -- inp "$1" "$2" "$3" "$WORK/$name.inp"
  sed -i 's/^\*NODE PRINT, NSET=CENTER$/*NODE PRINT, NSET=NALL/' "$WORK/$name.inp"
  { sed -n '1,/^\*BOUNDARY$/p' "$WORK/$name.inp"
    printf 'FIX, 1, 3\n*STEP\n*FREQUENCY\n6\n*END STEP\n'; } > "$WORK/${name}_freq.inp"
  (cd "$WORK" && ccx -i "$name" > "$name.log" && ccx -i "${name}_freq" > "${name}_freq.log")
  cp "$WORK/$name.inp" "$WORK/$name.dat" "$WORK/${name}_freq.dat" "$DATA/"
done
rm -r "$WORK"
