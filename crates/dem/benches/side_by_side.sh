#!/bin/bash
# tephra and LIGGGHTS 3.8 on the settled beds of bench/liggghts/bed, alternating,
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
#   environment: BEDS (default "N10k N50k"), R (default 3), STEPS (timed steps, default 5000,
#   the benchmark's); needs `liggghts` (apt-get install liggghts) and builds the bench binary
#   first. Ends with a summary table.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
# the bench executable as cargo reports it (an integration test of the same name also builds
# a target/release/deps/settled_bed-* binary)
bin=$(cargo bench --manifest-path "$root/Cargo.toml" -p tephra-dem --bench settled_bed --no-run \
  --message-format=json 2>/dev/null | grep '"executable":"[^"]*settled_bed' |
  sed 's/.*"executable":"\([^"]*\)".*/\1/' | tail -1)
echo "bench binary: $bin"
liggghts=$root/bench/liggghts/bed/run_liggghts.sh
steps=${STEPS:-5000}
export NTIME=$steps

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

# every rate as "code bed kind repeat rate" (kind: 1, 2 or pair), for the summary
rates=$(mktemp)
trap 'rm -f "$rates"' EXIT
record() { echo "$1 $2 $3 $4 $5" >> "$rates"; }
# the particle-steps per second in a run's output (tephra's line, LIGGGHTS' table row), and
# the sum of the two rates of a pair
tephra_rate() { grep -o 'particle_steps_per_s [0-9.e+]*' | cut -d' ' -f2; }
liggghts_rate() { tail -1 | awk '{print $6}'; }
sum_of_two() { awk '{printf "%.4e", $1 + $2}'; }
# the pair's commands run in their own shells
export -f tephra_rate liggghts_rate

beds=${BEDS:-N10k N50k}
for bed in $beds; do
  for r in $(seq "${R:-3}"); do
    echo "== $bed rep $r load $(cut -d' ' -f1-3 /proc/loadavg)"
    for np in 1 pair 2; do
      if [ "$np" = pair ]; then
        t=$(pair bash -c '"$0" "$1" 1 "$2" | tephra_rate' "$bin" "$bed" "$steps" | sum_of_two)
        l=$(pair bash -c '"$0" "$1" 1 | liggghts_rate' "$liggghts" "$bed" | sum_of_two)
        echo "pair sums $bed: tephra $t LIGGGHTS $l"
      else
        out=$("$bin" "$bed" "$np" "$steps")
        echo "$out"
        t=$(echo "$out" | tephra_rate)
        out=$("$liggghts" "$bed" "$np" | tail -1)
        echo "$out"
        l=$(echo "$out" | liggghts_rate)
      fi
      record tephra "$bed" "$np" "$r" "$t"
      record LIGGGHTS "$bed" "$np" "$r" "$l"
    done
  done
done

# best of the repeats, the ratio tephra / LIGGGHTS, the self-scaling (best over best) and, per
# repeat, the two-thread rate over the pair's sum, with its median (the code's own parallel
# loss, whichever core the single-thread runs landed on)
echo
echo "bed   threads  tephra      LIGGGHTS    ratio  self-scaling tephra / LIGGGHTS  2 threads / pair per repeat (tephra; LIGGGHTS), medians"
awk -v beds="$beds" '
  # the median of v[1..n]
  function median(v, n,    i, j, x) {
    for (i = 2; i <= n; i++) {
      x = v[i]
      for (j = i - 1; j >= 1 && v[j] > x; j--) v[j + 1] = v[j]
      v[j + 1] = x
    }
    return n % 2 ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
  }
  { rate[$1, $2, $3, $4] = $5; if ($5 > best[$1, $2, $3]) best[$1, $2, $3] = $5
    if ($4 > reps) reps = $4 }
  END {
    # in the order the beds ran
    nb = split(beds, bed_list, " ")
    for (b = 1; b <= nb; b++) {
      bed = bed_list[b]
      for (np = 1; np <= 2; np++) {
        line = sprintf("%-5s %7d  %.3e  %.3e  %5.2f", bed, np, best["tephra", bed, np],
                       best["LIGGGHTS", bed, np], best["tephra", bed, np] / best["LIGGGHTS", bed, np])
        if (np == 2) {
          line = line sprintf("  %5.2f / %5.2f", best["tephra", bed, 2] / best["tephra", bed, 1],
                              best["LIGGGHTS", bed, 2] / best["LIGGGHTS", bed, 1])
          eff = " "
          medians = ""
          for (code = 0; code < 2; code++) {
            c = code ? "LIGGGHTS" : "tephra"
            for (r = 1; r <= reps; r++) {
              v[r] = rate[c, bed, 2, r] / rate[c, bed, "pair", r]
              eff = eff sprintf(" %.2f", v[r])
            }
            medians = medians sprintf(code ? " / %.2f" : "; medians %.2f", median(v, reps))
            if (!code) eff = eff ";"
          }
          line = line "                   " eff medians
        }
        print line
      }
    }
  }' "$rates"
