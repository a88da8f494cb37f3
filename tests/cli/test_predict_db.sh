#!/usr/bin/env bash
# test_predict_db.sh - `aerodaq predict` on the database: motors and
# vehicles by name, --fit-cd over a vehicle's stored flights (seed 000's
# Hypersonic 2300 and its tracked I65 flight; three synthetic flights with
# known Cd), --save-cd, the stability block from a vehicle record, a
# motor's stored curve, and the refusals.
. "$(dirname "$0")/lib.sh"

DB="$TMP/predict.db"
SEED="$TOP/fixtures/db/seed000.ini"
THREE="$TOP/fixtures/predict/three-flights.ini"

jnum() { printf '%s' "${2:-$out}" | grep -o "\"$1\":[-0-9.eE+]*" | head -1 | cut -d: -f2; }
near() {
	awk -v g="$1" -v w="$2" -v t="$3" 'BEGIN { d = g - w; if (d < 0) d = -d; exit !(g != "" && d <= t) }' ||
		fail "${4:-value} = '$1', want $2 +- $3"
}
setup_db() {
	rm -f "$DB"
	"$AERODAQ" db --db "$DB" import "$SEED" "$THREE" >/dev/null
}
AERODAQ_DB="$DB"	# every command below reads it (lib.sh's default)
export AERODAQ_DB

test_hypersonic_fit_cd_from_its_flight() {
	setup_db || { fail "db import failed"; return; }
	# The I65 flight: 3006 m at Black Rock, 1220 m, 100 F (eq 19:
	# rho 1.007786) -> Cd 0.47964; with the article's rounded 1.008 it is
	# 0.47954. Both are the article's 0.48, within 2e-4 of 0.4795.
	run_prog "$AERODAQ" predict --vehicle "Hypersonic 2300" --motor I65 --fit-cd --json
	status_is 0
	cd=$(jnum cd)
	near "$cd" 0.4795 2e-4 "Cd"
	near "$cd" "$(awk 'BEGIN { printf "%.12g", 0.47954 * 1.008 / 1.0077857845333544 }')" 1e-5 "Cd (eq 19 rho)"
	near "$(jnum flights)" 1 0 flights
	# one flight with a 1.2 % tracking error: Cd standard error > 0
	awk -v s="$(jnum cd_stderr)" 'BEGIN { exit !(s > 0.005 && s < 0.05) }' || fail "cd_stderr"
	run_prog "$AERODAQ" predict --vehicle "Hypersonic 2300" --motor I65 --fit-cd
	status_is 0
	output_contains "Cd by least squares over 1 flight: 0.4796"
	output_contains "I65-15"
	output_contains "(motor AeroTech I65)"
}

test_stored_vehicle_and_motor_table() {
	setup_db || { fail "db import failed"; return; }
	# stored Cd 0.48, d 0.062, 0.680 kg; stated I65: the closed form with k from rho
	run_prog "$AERODAQ" predict --vehicle "Hypersonic 2300" --motor I65 --temp-f 100 --site-alt-m 1220 --json
	status_is 0
	near "$(jnum apogee_m)" 3004.870725 1e-5 apogee
	near "$(jnum k_kg_per_m)" 7.30218e-4 5e-10 k
	# the motor offers 15 s: the nearest delay
	d=$(printf '%s' "$out" | sed -n 's/.*"nearest_delay":{\([^}]*\)}.*/{\1}/p')
	near "$(jnum delay_s "$d")" 15 0 delay
	run_prog "$AERODAQ" predict --vehicle "Hypersonic 2300" --motor J125 --temp-f 100 --site-alt-m 1220
	status_is 0
	output_contains "Hypersonic 2300 on AeroTech J125"
	output_contains "stated average thrust and burn time"
	error_contains "Mach 1.05 at burnout"
	# --cd overrides the stored value
	run_prog "$AERODAQ" predict --vehicle "Hypersonic 2300" --motor I65 --cd 0.6 --json
	near "$(jnum cd)" 0.6 0 "cd override"
}

test_least_squares_three_flights() {
	setup_db || { fail "db import failed"; return; }
	# fixtures/predict/three-flights.ini: apogees made with Cd 0.45, 0.50,
	# 0.55; the least-squares Cd of the three, by an independent golden-
	# section search in Python, is 0.49592869 (rms residual 116.976 m).
	run_prog "$AERODAQ" predict --vehicle "Test Dart" --motor T65 --fit-cd --json
	status_is 0
	near "$(jnum cd)" 0.49592869 2e-7 "least-squares Cd"
	near "$(jnum cd_min)" 0.45 1e-6 cd_min
	near "$(jnum cd_max)" 0.55 1e-6 cd_max
	near "$(jnum cd_mean)" 0.50 1e-6 cd_mean
	near "$(jnum cd_stddev)" 0.05 1e-6 cd_stddev
	near "$(jnum rms_residual_m)" 116.976 0.01 rms
	n=$(printf '%s' "$out" | grep -o '"motor_used":"Testco T125"' | wc -l)
	[ "$n" -eq 1 ] || fail "flight 2 did not use its own motor T125"
	run_prog "$AERODAQ" predict --vehicle "Test Dart" --motor T65 --fit-cd
	output_contains "Cd by least squares over 3 flights: 0.49593 +-"
	output_contains "single flights 0.45000 .. 0.55000, sd 0.05000"
}

test_save_cd() {
	setup_db || { fail "db import failed"; return; }
	run_prog "$AERODAQ" predict --vehicle "Test Dart" --motor T65 --fit-cd --save-cd
	status_is 0
	output_contains "stored on vehicle 'Test Dart'"
	# the next prediction uses the stored Cd (was 0.40)
	run_prog "$AERODAQ" predict --vehicle "Test Dart" --motor T65 --json
	near "$(jnum cd)" 0.49592869 2e-7 "stored Cd"
	run_prog "$AERODAQ" predict --mass 1 --diameter 0.05 --motor T65 --fit-cd 1000 --save-cd
	status_is 2
	error_contains "--save-cd needs --fit-cd with --vehicle"
}

test_stability_from_vehicle_record() {
	setup_db || { fail "db import failed"; return; }
	# Test Dart: I_L 0.05, K1 0.002, K2 0.0005, nozzle 0.5 m aft of CG, guide 3 m
	run_prog "$AERODAQ" predict --vehicle "Test Dart" --motor T65 --json
	status_is 0
	pts=$(printf '%s' "$out" | grep -o '"point":"[a-z ]*"' | tr '\n' ' ')
	[ "$pts" = '"point":"guide exit" "point":"burnout" "point":"peak speed" ' ] || fail "points: $pts"
	b=$(printf '%s' "$out" | grep -o '"point":"burnout"[^}]*')
	v=$(jnum speed_mps "{$b}"); rho=$(jnum rho_kg_m3 "{$b}")
	# C2 = K2 rho V / 2 + mdot L^2 with mdot = 0.378 / 10.8; zeta = C2 / (2 sqrt(C1 I))
	want=$(awk -v v="$v" -v r="$rho" 'BEGIN { c1 = 0.002 * 0.5 * r * v * v; c2 = 0.0005 * 0.5 * r * v + 0.378 / 10.8 * 0.25; printf "%.12g", c2 / (2 * sqrt(c1 * 0.05)) }')
	near "$(jnum damping_ratio "{$b}")" "$want" 1e-9 "zeta at burnout"
	near "$(jnum c2_jet_nms_per_rad "{$b}")" "$(awk 'BEGIN { printf "%.12g", 0.378 / 10.8 * 0.25 }')" 1e-12 "jet damping"
	# burnout rho is the pad's at the burnout altitude by eq 19's fit
	y=$(jnum burnout_altitude_m)
	near "$rho" "$(awk -v y="$y" 'BEGIN { printf "%.12g", 1.225 * exp(-y / 10243) }')" 1e-9 "rho at burnout"
}

test_motor_with_stored_curve() {
	rm -f "$DB"
	eng="$TOP/fixtures/motors/AeroTech_J125W.eng"
	"$AERODAQ" db --db "$DB" import "$eng" >/dev/null || { fail "db import of $eng failed"; return; }
	run_prog "$AERODAQ" predict --eng "$eng" --mass 0.68 --diameter 0.062 --cd 0.48 --json
	f_file=$(jnum thrust_n); t_file=$(jnum burn_time_s)
	run_prog "$AERODAQ" predict --motor J125W --mass 0.68 --diameter 0.062 --cd 0.48 --json
	status_is 0
	near "$(jnum thrust_n)" "$f_file" 1e-9 "thrust from the stored curve"
	near "$(jnum burn_time_s)" "$t_file" 1e-9 "burn time from the stored curve"
	run_prog "$AERODAQ" predict --motor J125W --mass 0.68 --diameter 0.062 --cd 0.48 --numeric --json
	status_is 0
	case "$out" in *'"thrust":"curve"'*) ;; *) fail "numeric did not use the stored curve";; esac
	# the same curve through RockSim .rse (db export) gives the same motor
	"$AERODAQ" db --db "$DB" export J125W --rse -o "$TMP/j125w.rse" >/dev/null 2>&1 || { fail "db export --rse"; return; }
	run_prog "$AERODAQ" predict --rse "$TMP/j125w.rse" --mass 0.68 --diameter 0.062 --cd 0.48 --json
	status_is 0
	near "$(jnum thrust_n)" "$f_file" 1e-6 "thrust from the .rse"
	near "$(jnum burn_time_s)" "$t_file" 1e-6 "burn time from the .rse"
	# --stated needs stated values (an imported .eng has none)
	run_prog "$AERODAQ" predict --motor J125W --stated --mass 0.68 --diameter 0.062 --cd 0.48
	status_is 2
	error_contains "drop --stated to use its curve"
}

test_refusals() {
	setup_db || { fail "db import failed"; return; }
	run_prog "$AERODAQ" predict --vehicle "No Such Rocket" --motor I65
	status_is 2
	error_contains "No Such Rocket"
	run_prog "$AERODAQ" predict --vehicle "Hypersonic 2300" --motor Z9999
	status_is 2
	error_contains "Z9999"
	# a vehicle without flights
	"$AERODAQ" db --db "$DB" add-vehicle Lonely diameter_m=0.05 empty_mass_kg=0.5 cd=0.5 >/dev/null ||
		fail "add-vehicle"
	run_prog "$AERODAQ" predict --motor I65 --vehicle Lonely --fit-cd
	status_is 2
	error_contains "vehicle 'Lonely' has no stored flights"
	run_prog "$AERODAQ" predict --vehicle "Hypersonic 2300" --motor I65 --stated --cd 0.5
	status_is 0
	# corrupt database file
	printf 'this is not sqlite' >"$TMP/bad.db"
	run_prog "$AERODAQ" predict --vehicle "Hypersonic 2300" --motor I65 --db "$TMP/bad.db"
	[ "$status" -ne 0 ] || fail "corrupt database accepted"
	error_contains "bad.db"
}

run_tests
