#!/bin/bash
# tephra and LIGGGHTS 3.8 on the settled beds of ../shared/bench/liggghts/bed, alternating,
# R repeats (default 3) per bed and thread count; quote the best of each, ratios side by side.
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
for bed in ${BEDS:-N10k N50k}; do
  for np in 1 2; do
    for r in $(seq "${R:-3}"); do
      echo "== $bed np=$np rep $r load $(cut -d' ' -f1-3 /proc/loadavg)"
      "$bin" "$bed" "$np" 5000
      "$liggghts" "$bed" "$np" | tail -1
    done
  done
done
