#!/bin/bash
# tephra and LIGGGHTS 3.8 on the settled beds of ../shared/bench/liggghts/bed, alternating,
# R repeats (default 3) per bed; quote the best of each, ratios side by side.
#
# Each repeat runs, for both codes: one single-thread run alone, then two single-thread runs at
# once, each pinned to its own core ("pair": the sum of their rates is what the machine's two
# cores give to independent work, the ceiling for a two-thread run), then one two-thread
# (two-rank) run. On a virtual machine the two cores can differ in speed by tens of per cent
# and swap from minute to minute, so that the self-scaling (two threads over one) says as much
# about the core the single-thread run landed on as about the code; the two-thread rate over
# the pair's sum does not depend on it.
#
# usage (from the repository root): crates/dem/benches/side_by_side.sh
#   environment: BEDS (default "N10k N50k"), R (default 3); needs `liggghts` (apt-get install
#   liggghts) and builds the bench binary first.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
# the bench executable as cargo reports it (an integration test of the same name also builds
# a target/release/deps/settled_bed-* binary)
bin=$(cargo bench --manifest-path "$root/Cargo.toml" -p tephra-dem --bench settled_bed --no-run \
  --message-format=json 2>/dev/null | grep '"executable":"[^"]*settled_bed' |
  sed 's/.*"executable":"\([^"]*\)".*/\1/' | tail -1)
echo "bench binary: $bin"
liggghts=$root/../shared/bench/liggghts/bed/run_liggghts.sh

# the outputs of two runs of the command at once, pinned to cores 0 and 1, on one line
pair() {
  local a b
  a=$(mktemp)
  taskset -c 0 "$@" > "$a" &
  b=$(taskset -c 1 "$@")
  wait
  echo "$(cat "$a") $b"
  rm -f "$a"
}

for bed in ${BEDS:-N10k N50k}; do
  for r in $(seq "${R:-3}"); do
    echo "== $bed rep $r load $(cut -d' ' -f1-3 /proc/loadavg)"
    "$bin" "$bed" 1 5000
    "$liggghts" "$bed" 1 | tail -1
    # the particle-steps per second of each run (tephra's line, LIGGGHTS' table row)
    t=$(pair sh -c "\"$bin\" $bed 1 5000 | grep -o 'particle_steps_per_s [0-9.e+]*' | cut -d' ' -f2")
    echo "tephra pair $bed: $t sum $(echo "$t" | awk '{printf "%.3e", $1 + $2}')"
    l=$(pair sh -c "\"$liggghts\" $bed 1 | tail -1 | awk '{print \$6}'")
    echo "LIGGGHTS pair $bed: $l sum $(echo "$l" | awk '{printf "%.3e", $1 + $2}')"
    "$bin" "$bed" 2 5000
    "$liggghts" "$bed" 2 | tail -1
  done
done
