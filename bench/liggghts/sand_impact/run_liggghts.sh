#!/bin/bash
# LIGGGHTS 3.8 on the sand-impact scene of physics.md §12 (the thesis case), with sand–sand
# restitution and friction as arguments, for the 16-case sweep (scripts/thesis_sweep.sh) and for
# side-by-side timing against tephra.
#
# usage: ./run_liggghts.sh OUT_DIR [e_sand_sand] [mu_sand_sand] [steps]
#        defaults: e = 0.2, mu = 0.7, 150000 steps (1.5 s)
#   environment: LIGGGHTS (default liggghts), SEED (insertion seed, default 67867967),
#                NOUT (steps between rows of force.txt, default 10)
#
# Writes OUT_DIR/force.txt (t, natoms, bottom force x y z, roof force z, mass, vertical momentum,
# slow mass, max speed), OUT_DIR/log.liggghts, OUT_DIR/screen.txt and OUT_DIR/time.txt
# (/usr/bin/time -v: wall clock and max RSS). The bottom mesh's VTK frames stay in the scratch
# directory (deleted). The input needs LIGGGHTS 3.x's 'hard_particles yes' (E > 1e9 Pa in SI
# units); LIGGGHTS' '-screen none' crashes in its STL reader, so the screen goes to a file.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
out=${1:?usage: run_liggghts.sh OUT_DIR [e_sand_sand] [mu_sand_sand] [steps]}
e=${2:-0.2}; mu=${3:-0.7}; steps=${4:-150000}
mkdir -p "$out"
out=$(cd "$out" && pwd)
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cp "$here/in.sand_impact" "$work/"; cp -r "$here/meshes" "$work/"
cd "$work"
mkdir -p "out_run/vtk"
/usr/bin/time -v "${LIGGGHTS:-liggghts}" -in in.sand_impact -var e11 "$e" -var mu11 "$mu" -var tag run \
  -var tend "$steps" -var nout "${NOUT:-10}" -var seed "${SEED:-67867967}" \
  -log "$out/log.liggghts" >"$out/screen.txt" 2>"$out/time.txt"
cp out_run/force.txt "$out/"
grep -E "Elapsed|Maximum resident" "$out/time.txt"
