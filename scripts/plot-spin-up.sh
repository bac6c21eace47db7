#!/bin/sh
# Redraws docs/figures/spin-up-tip.svg: SpinUpBeam (Kane, Ryan and Banerjee's spin-up, defaults
# L = 8 m, Ω = 6 rad/s, T = 15 s) — the in-plane tip deflection in the hub frame of one stiffened
# beam, of a chain of 20 one-element beams without stiffening, and of one beam without stiffening.
# Needs a built flexframe (default build/flexframe) and gnuplot (Debian package gnuplot-nox; not
# needed to build or test). Takes about 15 s (the runs write their CSVs to a temporary folder).
# Usage: scripts/plot-spin-up.sh [path/to/flexframe] [out.svg]
set -eu
ff=${1:-build/flexframe}
out=${2:-docs/figures/spin-up-tip.svg}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$ff" run SpinUpBeam --t-end 30 --vars 'beam.u_b[*]' --out "$tmp/stiff.csv" >/dev/null
"$ff" run SpinUpBeam --set stiffening=0 --t-end 7.5 --vars 'beam.u_b[*]' \
  --out "$tmp/nostiff.csv" >/dev/null 2>&1 || true  # diverges: what it wrote is kept
"$ff" run SpinUpBeam --set segments=20 --set nelm=1 --set stiffening=0 --t-end 30 \
  --vars 'hub.frame_b.r_0[*]' 'hub.frame_b.R.T[*]' 'beam20.frame_b.r_0[*]' \
  --out "$tmp/chain.csv" >/dev/null

# the single beams' u_b is already in frame_a, the hub frame; the chain's tip is brought there:
# T_hub·(r_tip − r_hub) − (L, 0, 0), with R.T's rows the hub axes in world
awk -F, 'NR > 1 { print $1 "," $3 }' "$tmp/stiff.csv" >"$tmp/stiff_tip.csv"
awk -F, 'NR > 1 { print $1 "," $3 }' "$tmp/nostiff.csv" >"$tmp/nostiff_tip.csv"
awk -F, 'NR > 1 { dx = $14 - $2; dy = $15 - $3; dz = $16 - $4
  printf "%s,%.9g\n", $1, $8 * dx + $9 * dy + $10 * dz }' "$tmp/chain.csv" >"$tmp/chain_tip.csv"

gnuplot <<GP
set terminal svg size 900,540 dynamic font "sans,12"
set output "$out"
set datafile separator ","
set xlabel "t [s]"
set ylabel "tip deflection v in the hub frame [m]"
set yrange [-1.5:0.3]
set xrange [0:30]
set grid
set key bottom right
set arrow from 15,-1.5 to 15,0.3 nohead dt 2 lc rgb "gray"
set label "end of spin-up (T)" at 15.3,0.2 tc rgb "gray"
set title "SpinUpBeam: tip deflection during spin-up to 6 rad/s in 15 s"
plot "$tmp/stiff_tip.csv" using 1:2 with lines lw 2 lc rgb "#1f77b4" title "1 beam, 10 elements, stiffening", \
     "$tmp/chain_tip.csv" using 1:2 with lines lw 1.5 dt 2 lc rgb "#d62728" title "chain of 20 beams (1 element each), no stiffening", \
     "$tmp/nostiff_tip.csv" using 1:2 with lines lw 1.5 lc rgb "#2ca02c" title "1 beam, 10 elements, no stiffening (diverges)"
GP
echo "wrote $out"
