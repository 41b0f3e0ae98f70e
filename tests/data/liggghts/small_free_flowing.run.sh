#!/usr/bin/env bash
# Runs the LIGGGHTS deck of scene 'small_free_flowing': ./run.sh [N] with N MPI processes (default 1).
# N = 1 runs liggghts directly; N > 1 runs `mpirun -np N liggghts -in in.silo` (extra mpirun flags in
# $MPIRUN_FLAGS, e.g. --oversubscribe or a hostfile). Writes log.liggghts, screen.txt, frames/,
# wall_time.json. Packages: liggghts and openmpi-bin (Debian; scripts/setup installs them).
set -euo pipefail
cd "$(dirname "$0")"
np="${1:-1}"
[[ "$np" =~ ^[1-9][0-9]*$ ]] || { echo "run.sh: process count '$np' must be a positive integer" >&2; exit 2; }
liggghts="${LIGGGHTS:-liggghts}"
command -v "$liggghts" >/dev/null || { echo "run.sh: '$liggghts' not found: install the Debian package liggghts (apt-get install liggghts)" >&2; exit 127; }
if (( np > 1 )); then
  command -v mpirun >/dev/null || { echo "run.sh: mpirun not found: install the Debian package openmpi-bin (apt-get install openmpi-bin)" >&2; exit 127; }
  launch=(mpirun ${MPIRUN_FLAGS:-} -np "$np")
  [[ "$(id -u)" == 0 ]] && launch+=(--allow-run-as-root)
else
  launch=()
fi
rm -rf frames && mkdir -p frames
rm -f settled.txt open_step.txt done.txt wall_time.json
start=$(date +%s.%N)
# Screen output goes to a file: LIGGGHTS 3.8's mesh walls crash with `-screen none`.
status=0
"${launch[@]}" "$liggghts" -in in.silo -echo none -log log.liggghts > screen.txt 2>&1 || status=$?
end=$(date +%s.%N)
# A run that stopped early (a signal, an abort LIGGGHTS reports as success) has no done.txt.
if (( status == 0 )) && [[ ! -e done.txt ]]; then status=1; fi
printf '{"processes": %d, "wall_time_s": %s, "exit_status": %d}\n' "$np" "$(awk -v a="$start" -v b="$end" 'BEGIN{print b-a}')" "$status" > wall_time.json
if (( status != 0 )); then echo "run.sh: liggghts failed (exit $status); last lines of screen.txt:" >&2; tail -n 20 screen.txt >&2; fi
exit $status
