#!/bin/bash
# The thesis sweep of issue 23 item 3: sand–sand restitution 0.1, 0.3, 0.6, 0.9 × friction 0.1,
# 0.3, 0.6, 0.9 on examples/sand_impact.yaml at Δt = 1e-5 s for 1.5 s, in tephra (`tephra sweep`)
# and LIGGGHTS (bench/liggghts/sand_impact/run_liggghts.sh), plus the two-size and sand–rubber
# variants in tephra; then the table of docs/stability.md (scripts/thesis_table.py).
#
# usage: scripts/thesis_sweep.sh OUT_DIR [jobs]      (from the repository root, after
#        cargo build --release; LIGGGHTS cases whose force.txt exists are not run again)
#   environment: CASES (default all 16, e.g. "0.1_0.1 0.9_0.9"), LIGGGHTS (see run_liggghts.sh)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:?usage: thesis_sweep.sh OUT_DIR [jobs]}; jobs=${2:-1}
mkdir -p "$out"
tephra="$root/target/release/tephra"
all=""
for e in 0.1 0.3 0.6 0.9; do for mu in 0.1 0.3 0.6 0.9; do all="$all ${e}_${mu}"; done; done
cases=${CASES:-$all}
# LIGGGHTS, one case per process, `jobs` at a time
for c in $cases; do
  [ -f "$out/liggghts/e${c%_*}_mu${c#*_}/force.txt" ] || echo "$c"
done | xargs -r -P "$jobs" -I{} bash -c 'c={}; nice -n 10 "$0/bench/liggghts/sand_impact/run_liggghts.sh" \
  "$1/liggghts/e${c%_*}_mu${c#*_}" "${c%_*}" "${c#*_}" >/dev/null' "$root" "$out"
# tephra: `tephra sweep` over the whole grid, or one run per listed case; 1 thread each, `jobs`
# at a time (the directories are named as tephra sweep names them)
if [ -z "${CASES:-}" ]; then
  nice -n 10 "$tephra" sweep "$root/examples/sand_impact.yaml" --out "$out/tephra" --jobs "$jobs" \
    --threads 1 --set "pairs[0].restitution=0.1,0.3,0.6,0.9" --set "pairs[0].friction=0.1,0.3,0.6,0.9" || true
else
  for c in $cases; do
    nice -n 10 "$tephra" run "$root/examples/sand_impact.yaml" --threads 1 --quiet \
      --out "$out/tephra/pairs_0_.restitution=${c%_*}__pairs_0_.friction=${c#*_}" \
      --set "pairs[0].restitution=${c%_*}" --set "pairs[0].friction=${c#*_}" > /dev/null &
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  done
  wait
fi
# each variant in a folder of its own, its table with its own densities (by material index,
# materials numbered by name)
for v in sand_impact_two_sizes sand_rubber; do
  nice -n 10 "$tephra" run "$root/examples/$v.yaml" --threads 1 --quiet --out "$out/variants/$v/$v" || true
done
python3 "$root/scripts/thesis_table.py" "$out/tephra" "$out/liggghts" > "$out/table.md"
python3 "$root/scripts/thesis_table.py" "$out/variants/sand_impact_two_sizes" "" --density 2700,2700 >> "$out/table.md" || true
python3 "$root/scripts/thesis_table.py" "$out/variants/sand_rubber" "" --density 2700,1200,2700 >> "$out/table.md" || true
cat "$out/table.md"
