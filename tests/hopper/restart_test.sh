#!/usr/bin/env bash
# Never lose a run: kill -9 a hopper run mid-discharge, resume it, and compare its outputs with an
# uninterrupted run bit for bit (same thread count). Also checks that what the killed run left
# on disk is complete (every output is written atomically).
#   restart_test.sh SILO SCENE WORKDIR
set -euo pipefail
silo="$1"; scene_in="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work/a" "$work/b"
scene="$work/scene.toml"
# Frequent checkpoints, no VTK (timing-independent outputs only).
sed -e 's/^checkpoint_interval = .*/checkpoint_interval = 0.01/' -e 's/^snapshot_interval = .*/snapshot_interval = 0/' \
    "$scene_in" > "$scene"

"$silo" dem run "$scene" --out "$work/a/run" --quiet > "$work/a.log"

"$silo" dem run "$scene" --out "$work/b/run" --quiet > "$work/b.log" 2>&1 &
pid=$!
# Wait until the discharge has written its first timeseries and a later checkpoint, then kill.
for _ in $(seq 1 600); do
  if [ -f "$work/b/run/timeseries.csv" ] && [ -f "$work/b/run/checkpoint.bin" ] &&
     [ "$(wc -l < "$work/b/run/timeseries.csv")" -ge 51 ]; then break; fi
  sleep 0.05
done
kill -9 "$pid" 2>/dev/null || { echo "FAIL: the run finished before it could be killed"; exit 1; }
wait "$pid" 2>/dev/null || true
# What the killed run left is complete: the CSV parses (header + full rows), no temp files.
awk -F, 'NR == 1 { n = NF } NF != n { bad = 1 } END { exit bad }' "$work/b/run/timeseries.csv" ||
  { echo "FAIL: truncated timeseries.csv after kill -9"; exit 1; }
killed_rows=$(wc -l < "$work/b/run/timeseries.csv")

"$silo" dem run "$scene" --out "$work/b/run" --resume --quiet > "$work/b_resume.log"
[ -f "$work/a/run/radial_profile.csv" ] || [ -f "$work/a/run/slot_profile.csv" ] ||
  { echo "FAIL: no radial_profile.csv or slot_profile.csv"; exit 1; }
for f in timeseries.csv radial_profile.csv slot_profile.csv; do
  [ -f "$work/a/run/$f" ] || continue  # a cone writes radial_profile.csv, a slot slot_profile.csv
  cmp "$work/a/run/$f" "$work/b/run/$f" || { echo "FAIL: $f differs after resume"; exit 1; }
done
for f in "$work"/a/run/fields_t*.csv; do
  cmp "$f" "$work/b/run/$(basename "$f")" || { echo "FAIL: $(basename "$f") differs after resume"; exit 1; }
done
rows=$(wc -l < "$work/a/run/timeseries.csv")
echo "killed at $killed_rows of $rows timeseries rows; resumed outputs are bit-identical"

# SIGTERM: the run writes a checkpoint, says it stopped, exits 0; resuming gives the same result.
mkdir -p "$work/c"
"$silo" dem run "$scene" --out "$work/c/run" --quiet > "$work/c.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  if [ -f "$work/c/run/timeseries.csv" ] && [ "$(wc -l < "$work/c/run/timeseries.csv")" -ge 51 ]; then break; fi
  sleep 0.05
done
kill -TERM "$pid"
wait "$pid" || { echo "FAIL: SIGTERM did not end the run cleanly"; cat "$work/c.log"; exit 1; }
grep -q "stopped" "$work/c.log" || { echo "FAIL: the run did not report the stop"; cat "$work/c.log"; exit 1; }
"$silo" dem run "$scene" --out "$work/c/run" --resume --quiet > "$work/c_resume.log"
cmp "$work/a/run/timeseries.csv" "$work/c/run/timeseries.csv" || { echo "FAIL: differs after SIGTERM + resume"; exit 1; }
echo "SIGTERM wrote a checkpoint; resumed outputs are bit-identical"
echo "2 passed, 0 failed"
