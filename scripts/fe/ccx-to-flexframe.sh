#!/usr/bin/env bash
# ccx-to-flexframe.sh JOB DIR: turns a CalculiX matrix export into the files of a flexframe FE
# body (components/fe_body.hpp, docs/fe-import.md).
#
# JOB.inp must hold its nodes as *NODE data lines and two node sets, *NSET, NSET=FRAME_A and
# NSET=FRAME_B, as explicit lists; `ccx -i JOB` must have run a step *FREQUENCY,
# SOLVER=MATRIXSTORAGE without boundary conditions or constraints, which writes JOB.sti, JOB.mas
# (row column value, 1-based, the upper triangle) and JOB.dof (node.direction per row).
# Writes DIR/stiffness.mtx and DIR/mass.mtx (Matrix Market, symmetric: the same entries as the
# lower triangle), DIR/dofs.txt, DIR/nodes.txt, DIR/frame_a.txt and DIR/frame_b.txt.
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: $0 JOB DIR (JOB.inp, JOB.sti, JOB.mas, JOB.dof from ccx)" >&2
  exit 2
fi
job=$1
dir=$2
for f in "$job.inp" "$job.sti" "$job.mas" "$job.dof"; do
  [ -s "$f" ] || { echo "$0: $f is missing or empty (did ccx run the MATRIXSTORAGE step?)" >&2; exit 1; }
done
mkdir -p "$dir"
n=$(grep -c . "$job.dof")
for pair in "sti stiffness" "mas mass"; do
  set -- $pair
  awk -v n="$n" 'BEGIN { count = 0 }
    NF == 3 { row[++count] = $2 " " $1 " " $3; if ($1 > $2) bad = NR }
    END {
      if (bad) { print "line " bad ": below the diagonal, expected the upper triangle" > "/dev/stderr"; exit 1 }
      print "%%MatrixMarket matrix coordinate real symmetric"
      print "% converted from CalculiX by ccx-to-flexframe.sh"
      print n, n, count
      for (i = 1; i <= count; ++i) print row[i]
    }' "$job.$1" > "$dir/$2.mtx"
done
cp "$job.dof" "$dir/dofs.txt"
# *NODE data lines up to the next keyword; the two node sets likewise. Keywords are case-blind
# and may hold blanks; `**` lines are comments, not keywords; GENERATE ranges are refused (give
# the sets as lists).
awk '/^\*\*/ { next }
  /^\*/ { s = toupper($0); gsub(/[ \t\r]/, "", s); node = (s ~ /^\*NODE($|,)/); next }
  node && NF { sub(/\r$/, ""); print }' "$job.inp" > "$dir/nodes.txt"
for set in a b; do
  want="FRAME_$(echo $set | tr ab AB)"
  awk -v want="$want" '/^\*\*/ { next }
    /^\*/ { s = toupper($0); gsub(/[ \t\r]/, "", s); on = (s ~ ("^\\*NSET,NSET=" want "($|,)"));
            if (on && s ~ /,GENERATE($|,)/) { print "*NSET, NSET=" want ", GENERATE: give the set as a list" > "/dev/stderr"; exit 1 }
            next }
    on && NF { sub(/\r$/, ""); print }' "$job.inp" > "$dir/frame_$set.txt"
  [ -s "$dir/frame_$set.txt" ] || { echo "$0: $job.inp has no *NSET, NSET=$want list" >&2; exit 1; }
done
[ -s "$dir/nodes.txt" ] || { echo "$0: $job.inp has no *NODE lines" >&2; exit 1; }
echo "wrote $dir: $n dofs, $(grep -c . "$dir/nodes.txt") nodes"
