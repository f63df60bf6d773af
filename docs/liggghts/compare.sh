#!/usr/bin/env bash
# dustsim and LIGGGHTS 3.8 side by side on the same drum, bed and contact law: 400 and 1 600
# spheres of 3.7 mm (SIZES, e.g. "400 1600 5000") in the EN 15051 mesh drum (docs/performance.md,
# "Side by side with LIGGGHTS").
# Each code starts from dustsim's settled bed at t = 0.4 s and turns the drum at 4 rpm for STEPS
# steps, on one and on two cores, in ROUNDS alternating rounds; prints sphere-steps/s, then each
# code's translational kinetic energy and pair contacts after those STEPS steps of turning.
#
#   docs/liggghts/compare.sh [DUSTSIM]      (needs liggghts, mpirun and python3 on the PATH)
#
# DUSTSIM defaults to target/release/dustsim; WORK (a folder) keeps the run folders; STEPS,
# ROUNDS and SIZES (the sphere counts) default to 20000, 2 and "400 1600".
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dustsim=$(realpath "${1:-$here/../../target/release/dustsim}")
steps=${STEPS:-20000}
rounds=${ROUNDS:-2}
sizes=${SIZES:-400 1600}
work=${WORK:-$(mktemp -d)}
mkdir -p "$work" && cd "$work"
echo "# in $work"

"$dustsim" export "$here/preset.toml" --out . >/dev/null
python3 "$here/prepare.py" fan drum.stl drum-ends-fan.stl
cp "$here/in.drum" .
for n in $sizes; do
  sed "s/^count = 400 .*/count = $n/" "$here/drum.toml" > "drum$n.toml"
  [ -f "runs/drum$n/checkpoint.dsc" ] || "$dustsim" run "drum$n.toml" --threads 2 >/dev/null
  python3 "$here/prepare.py" data "runs/drum$n/vtk/particles-0000040000.vtu" "bed$n.data"
done

for round in $(seq "$rounds"); do
  for n in $sizes; do
    for np in 1 2; do
      log="liggghts-$n-$np.log"
      mpirun --allow-run-as-root --oversubscribe -np "$np" liggghts -in in.drum \
        -var N "$n" -var STEPS "$steps" -var SKIN 0.0004625 -var BIN 0.01 > "$log" 2>&1
      loop=$(grep "Loop time" "$log" | tail -1 | awk '{print $4}')
      python3 -c "print('round $round: LIGGGHTS, $n spheres, $np core(s): %.3e sphere-steps/s' % ($n * $steps / $loop))"
    done
    "$dustsim" bench --from-checkpoint "runs/drum$n" --threads 1,2 --rounds 1 --steps "$steps" 2>&1 \
      | grep -E "^runs/drum$n/[12]-thread" | sed "s/^/round $round: dustsim: /"
  done
done

# The same bed after STEPS steps of turning in each code: LIGGGHTS' last thermo line (step,
# atoms, kinetic energy, contacts counted at both spheres) and dustsim's timeseries.csv row.
for n in $sizes; do
  rm -rf "runs/drum$n-turned" && cp -r "runs/drum$n" "runs/drum$n-turned"
  until=$(python3 -c "print(0.4 + $steps * 1e-5)")
  "$dustsim" resume "runs/drum$n-turned" --until "$until s" --threads 2 >/dev/null 2>&1
  python3 - "$n" "$until" "liggghts-$n-1.log" "runs/drum$n-turned/timeseries.csv" <<'PY'
import csv, sys
n, until, log, series = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4]
rows = [l.split() for l in open(log) if l.split()[:1] and l.split()[0].isdigit() and len(l.split()) == 4]
step, _, ke, contacts = rows[-1]
print(f"{n} spheres, LIGGGHTS at step {step}: kinetic energy {float(ke):.4e} J, {float(contacts) / 2:.0f} pair contacts")
for r in csv.DictReader(l for l in open(series) if not l.startswith("#")):
    if abs(float(r["time_s"]) - until) < 1e-6:
        print(f"{n} spheres, dustsim at t = {float(r['time_s']):.4f} s: kinetic energy "
              f"{float(r['kinetic_translational_J']):.4e} J, {r['pair_contacts']} pair contacts")
PY
done
