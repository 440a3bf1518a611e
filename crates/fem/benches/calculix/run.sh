#!/usr/bin/env bash
# Side-by-side comparison with CalculiX (Debian package calculix-ccx) on identical meshes
# of the clamped plate of physics.md §11. For each mesh: tephra writes the Abaqus deck
# (same nodes, C3D4/C3D10 elements, fixed side-face nodes, *DLOAD P<face> on the top
# faces), reports its own centre-node uz and solve time; ccx solves the deck; the script
# prints both displacements, their relative difference and the wall times.
# Usage: [CONFIGS='tet10 28 2,tet4 40 4'] crates/fem/benches/calculix/run.sh [threads]
# (run from the repository root)
set -euo pipefail
THREADS=${1:-2}
export OMP_NUM_THREADS=$THREADS CCX_NPROC_EQUATION_SOLVER=$THREADS RAYON_NUM_THREADS=$THREADS
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-/work/target-fem}
WORK=$(mktemp -d)
cargo bench -p tephra-fem --bench plate --no-run 2>/dev/null
BENCH=$(ls -t "$CARGO_TARGET_DIR"/release/deps/plate-* | grep -v '\.d$' | head -1)
echo "threads: $THREADS, work dir: $WORK"
echo "| element | mesh | DOFs | tephra uz [m] | ccx uz [m] | rel. diff | tephra static (assembly+factor+solve) [s] | tephra factor+solve [s] | ccx wall [s] | ccx peak RSS [MiB] |"
echo "|---|---|---|---|---|---|---|---|---|---|"
IFS=',' read -ra CFGS <<< "${CONFIGS:-tet4 20 2,tet4 40 4,tet10 16 2,tet10 28 2}"
for cfg in "${CFGS[@]}"; do
  set -- $cfg
  name="plate_$1_$2_$3"
  t0=$(date +%s.%N)
  ours=$("$BENCH" inp "$1" "$2" "$3" "$WORK/$name.inp")
  t1=$(date +%s.%N)
  dofs=$(echo "$ours" | sed -E 's/.*tephra: ([0-9]+) DOFs.*/\1/')
  uz_ours=$(echo "$ours" | sed -E 's/.*uz = ([-0-9.eE+]+) m.*/\1/')
  fs_ours=$(echo "$ours" | sed -E 's/.*solve ([0-9.]+) s.*/\1/')
  (cd "$WORK" && /usr/bin/time -f "%e %M" -o "$name.time" ccx -i "$name" > "$name.log" 2>&1)
  read -r wall rss < "$WORK/$name.time"
  uz_ccx=$(awk '/displacements/ {f=1; next} f && NF==4 {print $4; exit}' "$WORK/$name.dat")
  rel=$(python3 -c "a=float('$uz_ours'); b=float('$uz_ccx'); print(f'{abs(a-b)/abs(b):.2e}')")
  static_total=$(python3 -c "print(f'{$t1-$t0:.2f}')")
  echo "| $1 | $2x$2x$3 | $dofs | $uz_ours | $uz_ccx | $rel | $static_total (incl. writing the deck) | $fs_ours | $wall | $((rss / 1024)) |"
done
