#!/bin/sh
# `mpirun -n 2 flexframe sweep …` against the threaded sweep of the same grid: every result file
# byte for byte, and the summary's rows without the columns that say where and how fast each run
# went (wall time, rank, host). Both ranks must have run something.
# Usage: sweep_mpi.sh FLEXFRAME MPIEXEC WORKDIR
set -eu
exe=$1 mpiexec=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
grid="ForceXZTorqueXZ --set E=6e10:8e10:3 --set nelm=2,3 --t-end 0.01 --summary beam.u_b[2]"
# shellcheck disable=SC2086 # the grid is split into words on purpose
"$exe" sweep $grid --jobs 2 --out "$work/threads" > "$work/threads.log"
# --oversubscribe: two ranks even where OpenMPI counts fewer free slots (ctest -j2 beside us)
# shellcheck disable=SC2086
"$mpiexec" --oversubscribe -n 2 "$exe" sweep $grid --out "$work/mpi" > "$work/mpi.log"
grep -q "6 runs into $work/mpi/, 2 processes (MPI) × 1 thread" "$work/mpi.log" ||
  { echo "mpirun did not give the sweep 2 ranks:"; cat "$work/mpi.log"; exit 1; }
for f in "$work"/threads/run_*.csv; do
  cmp "$f" "$work/mpi/$(basename "$f")" || { echo "differs: $(basename "$f")"; exit 1; }
done
n=$(ls "$work"/mpi/run_*.csv | wc -l)
[ "$n" -eq 6 ] || { echo "expected 6 result files under mpirun, got $n"; exit 1; }
strip() { rev "$1" | cut -d, -f4- | rev; }
strip "$work/threads/summary.csv" > "$work/threads.rows"
strip "$work/mpi/summary.csv" > "$work/mpi.rows"
diff "$work/threads.rows" "$work/mpi.rows" || { echo "the summaries differ"; exit 1; }
ranks=$(tail -n +2 "$work/mpi/summary.csv" | rev | cut -d, -f2 | rev | sort -u | tr '\n' ' ')
[ "$ranks" = "0 1 " ] || { echo "runs by ranks '$ranks', expected both 0 and 1"; exit 1; }
grep -q ",ok," "$work/mpi/summary.csv" || { echo "no run succeeded"; exit 1; }
echo "sweep mpi: all checks passed (6 runs, 2 ranks, files identical to the threaded sweep's)"
