#!/bin/sh
# silo calibrate cohesion end to end on tiny real DEM runs (600 spheres, ~2 s each): a target run
# at a known k, then the surrogate with two replicates per k and a budget of 6 DEM runs. Checks
# the interface (the JSON keys users' scripts read), the hard budget and the replicate seeds,
# not the accuracy (that is scripts/bench_calibrate_cohesion's job).
#   calibrate_cohesion_end_to_end.sh SILO SOURCE_DIR WORK_DIR
set -eu
silo=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
sed -e 's/^count = 1500$/count = 600/' "$src/studies/scenes/small_free_flowing.toml" > "$work/tiny.toml"
grep -q '^count = 600$' "$work/tiny.toml"
sed -e 's/^cohesion_energy_density = 0.0$/cohesion_energy_density = 40e3/' \
    -e 's/^cohesion_model = "none"$/cohesion_model = "sjkr"/' -e 's/^seed = 1$/seed = 101/' \
    "$work/tiny.toml" > "$work/target.toml"
grep -q '^seed = 101$' "$work/target.toml"
export OMP_WAIT_POLICY=passive
"$silo" dem run "$work/target.toml" --out "$work/target" --threads 1 --quiet > /dev/null
cat > "$work/study.toml" <<TOML
scene = "tiny.toml"
strategy = "surrogate"
k_min = "20 kJ/m^3"
k_max = "80 kJ/m^3"
surrogate_points = 2
replicates = 2
max_runs = 6
match = "mass_flow_bulk"
TOML
"$silo" calibrate cohesion "$work/study.toml" --target "$work/target/timeseries.csv" --out "$work/fit" \
  --threads 1 --json > "$work/fit.json"
for key in '"strategy": "surrogate"' '"k_interval_1sigma"' '"k_interval_2sigma"' '"dem_runs"' \
           '"k_evaluations"' '"mass_flow_bulk_stderr"' '"replicates": 2' '"within_budget"'; do
  grep -q "$key" "$work/fit.json" || { echo "missing $key in the JSON"; cat "$work/fit.json"; exit 1; }
done
runs=$(find "$work/fit/runs" -name summary.json | wc -l)
[ "$runs" -ge 4 ] && [ "$runs" -le 6 ] || { echo "expected 4-6 DEM runs within the budget of 6, found $runs"; exit 1; }
# Replicates are distinct runs: the two seeds of the first k give different bulk rates.
grep -q '"mass_flow_bulk_stderr": 0.0,' "$work/fit.json" && { echo "a replicated evaluation has zero scatter"; exit 1; }
echo "end-to-end calibration: $runs DEM runs, JSON keys present"
