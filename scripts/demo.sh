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

step() { printf '\n\033[1m== %s\033[0m\n' "$*" 2>/dev/null || printf '\n== %s\n' "$*"; }

step "1. Static fire: rigs/stand-50kgf.rig (simulated stand, AeroTech G80T, 5 kHz)"
"$A" fire --rig rigs/stand-50kgf.rig -o "$out/fire.csv" --note "make demo"

step "2. Analysis: aerodaq thrust (tare, drift, 5 % window, class, designation, Isp, .eng, plot)"
"$A" thrust "$out/fire.csv" --drift --prop-mass 0.0625 --delay 7 \
	--eng "$out/G80T-sim.eng" --name G80T-sim --diameter-mm 29 --length-mm 124 \
	--delays 6-7-8-9-10-11-12-13-14 --total-mass 0.1279 --mfr AT \
	--plot "$out/thrust.png" \
	--store --db "$db" --motor "AeroTech G80T-sim"

step "3. The exported RASP file ($out/G80T-sim.eng)"
cat "$out/G80T-sim.eng"

step "4. Database: the seed article's vehicles and flights, and the stored test"
"$A" db --db "$db" import fixtures/db/seed000.ini
"$A" db --db "$db" summary
"$A" db --db "$db" list motors

step "5. Prediction: the measured motor in the Hypersonic 2300 at Black Rock (100 F, 1220 m)"
"$A" predict --db "$db" --motor "AeroTech G80T-sim" --vehicle "Hypersonic 2300" \
	--temp-f 100 --site-alt-m 1220 --numeric

step "Files"
ls -l "$out"
echo "The plot is $out/thrust.png (gnuplot script $out/thrust.gp beside it)."
