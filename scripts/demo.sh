#!/usr/bin/env bash
# demo.sh - `make demo`: what a new user sees first. A simulated static
# fire of a real motor curve (AeroTech G80T from ThrustCurve.org) on the
# 50 kgf stand, in real time like a real fire (pre-trigger, fire command,
# automatic stop after burnout); then the analysis, the RASP .eng export,
# the plot, the result stored in a fresh database beside the seed
# article's vehicles and flights, and a flight prediction for the
# measured motor in the stored Hypersonic 2300.
set -euo pipefail
cd "$(dirname "$0")/.."
A=${AERODAQ:-build/aerodaq}
out=build/demo
db=$out/aerodaq.db
rm -rf "$out"
mkdir -p "$out"

if [ -t 1 ]; then bold=$(printf '\033[1m'); plain=$(printf '\033[0m'); else bold=; plain=; fi
step() { printf '\n%s== %s%s\n' "$bold" "$*" "$plain"; }

step "1. Static fire: rigs/stand-50kgf.rig (simulated stand, AeroTech G80T, 5 kHz)"
"$A" fire --rig rigs/stand-50kgf.rig -o "$out/fire.csv" --note "make demo"

step "2. Analysis: aerodaq thrust (tare, drift, 5 % window, class, designation, Isp, .eng, plot)"
"$A" thrust "$out/fire.csv" --drift --prop-mass-kg 0.0625 --delay-s 7 \
	--eng "$out/G80T-sim.eng" --name G80T-sim --diameter-mm 29 --length-mm 124 \
	--delays 6-7-8-9-10-11-12-13-14 --motor-mass-kg 0.1279 --manufacturer AT \
	--plot "$out/thrust.png" \
	--store --db "$db" --motor G80T-sim

echo
echo "  For comparison: the motor file's own curve integrates to 135.6 N s (5 % burn time 1.682 s);"
echo "  NAR certified the G80T at 136.6 N s, 1.7 s, 77.6 N average (fixtures/motors/AeroTech_G80T.eng)."

step "3. The exported RASP file ($out/G80T-sim.eng)"
cat "$out/G80T-sim.eng"

step "4. Database: the seed article's vehicles and flights, and the stored test"
"$A" db --db "$db" import fixtures/db/seed000.ini
"$A" db --db "$db" summary
"$A" db --db "$db" list motors

step "5. Prediction: the measured motor in the Hypersonic 2300 at Black Rock (100 F, 1220 m)"
"$A" predict --db "$db" --motor G80T-sim --vehicle "Hypersonic 2300" \
	--temp-f 100 --site-alt-m 1220 --numeric

step "Files"
ls -l "$out"
echo "The plot is $out/thrust.png (gnuplot script $out/thrust.gp beside it)."
