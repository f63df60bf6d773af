#!/usr/bin/env bash
# Two builds of dustsim timed side by side, one on each of two cores, the cores swapped from
# round to round, so that the host's changes of speed fall on both alike (docs/performance.md,
# "A stall in the drift": on a shared machine only such pairs compare).
#
#   docs/tools/paired.sh OLD NEW ROUNDS BENCH-ARGUMENTS...
#   docs/tools/paired.sh /tmp/dustsim-before target/release/dustsim 4 \
#       bench --case en15051-spheres-1600 --case en15051-pellets --threads 1 --rounds 3
#
# For each round and each build: every case's one-thread rate (the median of its rounds, in
# sphere-steps/s) and the share of the step of each stage that takes at least 5 %. Then, per
# case, the ratio NEW/OLD of each round's rates. Needs taskset (util-linux) and two cores;
# pass `--threads 1` to the bench, since the two builds share the machine. The logs stay in
# WORK (default: a new temporary folder).
set -euo pipefail

if [ $# -lt 4 ]; then
  sed -n '2,14p' "$0"
  exit 2
fi
old=$1
new=$2
rounds=$3
shift 3
work=${WORK:-$(mktemp -d)}
mkdir -p "$work"

rates() { grep -E '/1-thread: ' "$1" | sed -E 's/^([^/]+)\/.*median ([0-9.e+]+).*/\1 \2/'; }
shares() {
  grep -E '^#   stages: ' "$1" | sed -E 's/^#   stages: //' |
    awk -F', ' '{ for (i = 1; i <= NF; i++) { split($i, s, " "); if (s[2] + 0 >= 5) printf "%s %s%% ", s[1], s[2] } printf "/ " } END { print "" }'
}

for r in $(seq "$rounds"); do
  if [ $((r % 2)) -eq 1 ]; then c_old=0; c_new=1; else c_old=1; c_new=0; fi
  taskset -c $c_old "$old" "$@" > "$work/old-$r.log" 2>&1 &
  taskset -c $c_new "$new" "$@" > "$work/new-$r.log" 2>&1
  wait
  echo "round $r (old on core $c_old, new on core $c_new):"
  echo "  old: $(rates "$work/old-$r.log" | tr '\n' ' ')| $(shares "$work/old-$r.log")"
  echo "  new: $(rates "$work/new-$r.log" | tr '\n' ' ')| $(shares "$work/new-$r.log")"
done

echo "new/old, round by round:"
for case in $(rates "$work/old-1.log" | cut -d' ' -f1); do
  ratios=""
  for r in $(seq "$rounds"); do
    o=$(rates "$work/old-$r.log" | awk -v c="$case" '$1 == c { print $2 }')
    n=$(rates "$work/new-$r.log" | awk -v c="$case" '$1 == c { print $2 }')
    ratios="$ratios $(awk -v o="$o" -v n="$n" 'BEGIN { printf "%.2f", n / o }')"
  done
  echo "  $case:$ratios"
done
echo "(logs in $work)"
