#!/usr/bin/env bash
# test_predict.sh - `aerodaq predict` on explicit inputs and .eng files:
# the article's table (seed 000, Gearhart 1992) against the recomputed
# values of reference/predictor.md, --json, --fit-cd, --optimize-mass,
# --sweep, --numeric, --caporaso, the stability block, --plot, and every
# refusal (exit 2 with a clear message).
. "$(dirname "$0")/lib.sh"

# The Hypersonic 2300 at Black Rock (seed 000).
I65=(--thrust 65 --burn-time 10.8 --motor-mass 0.755 --prop-mass 0.378)
J125=(--thrust 125 --burn-time 10.0 --motor-mass 1.192 --prop-mass 0.7205)
HYP=(--mass 0.680 --diameter 0.0620 --cd 0.48)
SITE=(--temp-f 100 --site-alt-m 1220)

# First number after "KEY": in the JSON on stdout (top-level keys come
# before the nested objects, cJSON keeps insertion order).
jnum() { printf '%s' "${2:-$out}" | grep -o "\"$1\":[-0-9.eE+]*" | head -1 | cut -d: -f2; }
# The JSON object after "KEY":{ (one level, enough for "numeric").
jobj() { printf '%s' "$out" | sed -n "s/.*\"$1\":{\([^}]*\)}.*/{\1}/p"; }
# near GOT WANT TOL [what]
near() {
	awk -v g="$1" -v w="$2" -v t="$3" 'BEGIN { d = g - w; if (d < 0) d = -d; exit !(g != "" && d <= t) }' ||
		fail "${4:-value} = '$1', want $2 +- $3"
}
one_json_object() {
	[ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] || fail "stdout is not one line"
	case "$out" in "{"*"}") ;; *) fail "stdout is not a JSON object";; esac
	if command -v python3 >/dev/null; then
		printf '%s' "$out" | python3 -c 'import json,sys; json.load(sys.stdin)' 2>/dev/null ||
			fail "stdout does not parse as JSON"
	fi
}

test_article_table_text() {
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.680 --k 0.000730 "${SITE[@]}"
	status_is 0
	output_contains "average boost mass"
	output_contains "1.2460 kg"
	output_contains "1.0570 kg"
	output_contains "251.6 m/s"
	output_contains "1776.8 m"
	output_contains "13.71 s"
	output_contains "3005.3 m  (9860 ft)"
	output_contains "0.712"
	output_contains "optimum delay"
	# I65: thrust-to-weight 4.6
	error_contains "thrust-to-weight 4.62 is below 5"
}

test_article_table_json_recomputed() {
	# reference/predictor.md, g = 9.80665, k = 7.30e-4: 1e-9 relative
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.680 --k 0.000730 "${SITE[@]}" --json
	status_is 0
	one_json_object
	near "$(jnum avg_boost_mass_kg)" 1.246 1e-12 m
	near "$(jnum burnout_mass_kg)" 1.057 1e-12 m_b
	near "$(jnum k_kg_per_m)" 0.00073 1e-15 k
	near "$(jnum rho_kg_m3)" 1.007786 5e-7 rho
	near "$(jnum burnout_velocity_mps)" 251.570408 2.5e-7 v_b
	near "$(jnum burnout_altitude_m)" 1776.809547 1.8e-6 y_b
	near "$(jnum coast_time_s)" 13.71170451 1.4e-8 t_c
	near "$(jnum apogee_m)" 3005.323068 3e-6 apogee
	near "$(jnum apogee_ft)" "$(awk 'BEGIN{printf "%.12g", 3005.323068/0.3048}')" 1e-5 apogee_ft
	near "$(jnum time_to_apogee_s)" 24.51170451 2.5e-8 t_apogee
	near "$(jnum optimum_delay_s)" 13.71170451 1.4e-8 delay
	# a = sqrt(1.4 * 287.05 * 310.928 K) = 353.49 m/s at 100 F
	near "$(jnum speed_of_sound_mps)" 353.5 0.05 a
	near "$(jnum burnout_mach)" 0.7117 0.0002 mach
	case "$out" in *'"warnings":["thrust-to-weight'*) ;; *) fail "warnings array";; esac
}

test_j125_mach_warning() {
	run_prog "$AERODAQ" predict "${J125[@]}" --mass 0.680 --k 0.000730 "${SITE[@]}" --json
	status_is 0
	near "$(jnum apogee_m)" 4304.203227 5e-6 apogee
	near "$(jnum burnout_velocity_mps)" 370.6702295 4e-7 v_b
	near "$(jnum burnout_mach)" 1.049 0.0005 mach
	case "$out" in *'"warnings":["Mach 1.05 at burnout is above 0.8'*) ;; *) fail "Mach warning in JSON";; esac
	error_contains "constant Cd is no longer valid"
}

test_density_from_site_and_given() {
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" "${SITE[@]}" --json
	near "$(jnum rho_kg_m3)" 1.0077857845 1e-9 rho
	# k = pi/8 rho Cd d^2
	near "$(jnum k_kg_per_m)" 7.30218e-4 5e-10 k
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" --temp-c 37.7777777778 --site-alt-m 1220 --json
	near "$(jnum rho_kg_m3)" 1.0077857845 1e-9 "rho (temp-c)"
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" --rho 1.1 --json
	near "$(jnum rho_kg_m3)" 1.1 0 "rho given"
	# standard day when no site is given
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" --json
	near "$(jnum rho_kg_m3)" 1.225 1e-12 "rho standard"
	near "$(jnum speed_of_sound_mps)" 340.29 0.01 "a at 15 C"
}

test_fit_cd_one_apogee() {
	# the article's rho 1.008: Cd 0.47954 (reference/predictor.md)
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.680 --diameter 0.0620 --rho 1.008 --temp-f 100 --fit-cd 3006 --json
	status_is 0
	one_json_object
	near "$(jnum cd)" 0.47954 5e-6 cd
	near "$(jnum apogee_m)" 3006 1e-6 "apogee at the fitted Cd"
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.680 --diameter 0.0620 --rho 1.008 --g 9.8 --fit-cd=3006 --json
	near "$(jnum cd)" 0.47977 5e-6 "cd (g 9.8)"
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.680 --diameter 0.0620 "${SITE[@]}" --fit-cd 3006
	status_is 0
	output_contains "Cd fitted to the tracked apogee 3006.0 m: 0.4796"
}

test_fit_cd_unreachable() {
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.680 --diameter 0.0620 "${SITE[@]}" --fit-cd 20000
	status_is 2
	error_contains "not reachable"
	error_contains "without drag"
}

test_optimize_mass() {
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.680 --k 0.000730 "${SITE[@]}" --optimize-mass --json
	status_is 0
	near "$(jnum optimum_empty_mass_kg)" 0.0299 5e-5 "I65 optimum mass"
	near "$(jnum optimum_apogee_m)" 3278.1 0.05 "I65 optimum apogee"
	run_prog "$AERODAQ" predict "${J125[@]}" --mass 0.680 --k 0.000730 "${SITE[@]}" --optimize-mass
	status_is 0
	output_contains "optimum empty mass 0.3814 kg: apogee 4342.8 m"
}

test_sweep_table() {
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" "${SITE[@]}" --sweep cd=0.3:0.7:0.01 --json
	status_is 0
	one_json_object
	n=$(printf '%s' "$out" | grep -o '{"cd":' | wc -l)
	[ "$n" -eq 41 ] || fail "sweep has $n points, want 41"
	# the row at Cd 0.48 is the main prediction (Cd 0.48)
	main=$(jnum apogee_m)
	row=$(printf '%s' "$out" | grep -o '{"cd":0.4[78][0-9]*,"apogee_m":[0-9.]*}' | sed -n 2p | sed 's/.*"apogee_m":\([0-9.]*\)}/\1/')
	near "$row" "$main" 1e-6 "sweep at 0.48"
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" "${SITE[@]}" --sweep cd=0.3:0.7:0.1
	status_is 0
	[ "$(printf '%s\n' "$out" | grep -cE '^ +0\.[3-7]000 ')" -eq 5 ] || fail "text sweep rows"
}

test_sweep_bad() {
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" --sweep mass=0.3:0.7:0.01
	status_is 2
	error_contains "only Cd can be swept"
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" --sweep cd=0.7:0.3:0.01
	status_is 2
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" --sweep cd=0.3:0.7
	status_is 2
	error_contains "cd=FROM:TO:STEP"
}

test_numeric_closed_form_assumptions() {
	# the integrator with the closed form's assumptions reproduces it (1e-6)
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.680 --k 0.000730 "${SITE[@]}" --numeric --const-thrust --const-mass --const-rho --json
	status_is 0
	one_json_object
	num=$(jobj numeric)
	near "$(jnum apogee_m "$num")" 3005.323068 3e-3 "numeric apogee"
	near "$(jnum time_to_apogee_s "$num")" 24.51170451 2.5e-5 "numeric t_apogee"
	near "$(jnum max_velocity_mps "$num")" 251.570408 2.5e-4 "numeric v_max"
	near "$(jnum burnout_velocity_mps "$num")" 251.570408 2.5e-4 "numeric v_b"
}

test_numeric_reference_table() {
	# reference/predictor.md: mass falling with impulse 2944 m; plus rho(h) 3184 m
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.680 --k 0.000730 "${SITE[@]}" --numeric --const-thrust --const-rho --json
	near "$(jnum apogee_m "$(jobj numeric)")" 2944 1 "falling mass"
	run_prog "$AERODAQ" predict "${J125[@]}" --mass 0.680 --k 0.000730 "${SITE[@]}" --numeric --json
	near "$(jnum apogee_m "$(jobj numeric)")" 4760 1 "rho(h)"
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.680 --k 0.000730 "${SITE[@]}" --numeric
	status_is 0
	output_contains "numeric (GSL rk8pd): thrust constant (no curve)"
	output_contains "-5.6 %"
}

test_numeric_flags_need_numeric() {
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" --const-mass
	status_is 2
	error_contains "modify --numeric"
}

# Independent reduction of a .eng curve in awk: whole-curve trapezoid
# impulse, and the 5 %-of-peak window by linear interpolation.
eng_reduce() {
	awk '
	/^;/ || NF == 0 { next }
	!hdr { hdr = 1; next }
	{ n++; t[n] = $1; f[n] = $2; if ($2 > pk) pk = $2 }
	END {
		t[0] = 0; f[0] = 0; thr = 0.05 * pk
		for (i = 1; i <= n; i++) tot += 0.5 * (f[i] + f[i-1]) * (t[i] - t[i-1])
		for (i = 1; i <= n && !on; i++) if (f[i-1] <= thr && f[i] > thr) { on = t[i-1] + (thr - f[i-1]) / (f[i] - f[i-1]) * (t[i] - t[i-1]); ion = i }
		for (i = n; i >= 1 && !off; i--) if (f[i-1] > thr && f[i] <= thr) { off = t[i-1] + (f[i-1] - thr) / (f[i-1] - f[i]) * (t[i] - t[i-1]); ioff = i }
		# window impulse: partial first and last segments, whole ones between
		fon = thr; w = 0
		w += 0.5 * (fon + f[ion]) * (t[ion] - on)
		for (i = ion + 1; i < ioff; i++) w += 0.5 * (f[i] + f[i-1]) * (t[i] - t[i-1])
		w += 0.5 * (f[ioff-1] + thr) * (off - t[ioff-1])
		printf "%.9f %.9f %.9f\n", w / (off - on), off - on, tot
	}' "$1"
}

test_eng_curve_reduced_like_thrust() {
	for m in AeroTech_I65W AeroTech_J125W AeroTech_K550W; do
		f="$TOP/fixtures/motors/$m.eng"
		read -r avg burn tot <<<"$(eng_reduce "$f")"
		run_prog "$AERODAQ" predict --eng "$f" "${HYP[@]}" --json
		status_is 0
		near "$(jnum thrust_n)" "$avg" 1e-6 "$m average thrust"
		near "$(jnum burn_time_s)" "$burn" 1e-8 "$m burn time"
		# masses from the header (field 5, 6)
		hdr=$(grep -v '^;' "$f" | head -1)
		near "$(jnum prop_mass_kg)" "$(echo "$hdr" | awk '{print $5}')" 1e-12 "$m propellant"
		near "$(jnum motor_mass_kg)" "$(echo "$hdr" | awk '{print $6}')" 1e-12 "$m motor mass"
	done
}

test_eng_numeric_real_curves() {
	# Real curves are front-loaded (reference/predictor.md): speed at the
	# end of the burn far below the peak speed (I65W 280, J125W 409 m/s
	# with the article's vehicle).
	run_prog "$AERODAQ" predict --eng "$TOP/fixtures/motors/AeroTech_J125W.eng" "${HYP[@]}" "${SITE[@]}" --numeric --json
	status_is 0
	num=$(jobj numeric)
	vb=$(jnum burnout_velocity_mps "$num"); vmax=$(jnum max_velocity_mps "$num")
	awk -v a="$vb" -v b="$vmax" 'BEGIN { exit !(a < 0.8 * b) }' || fail "v_b $vb not well below v_max $vmax"
	case "$num" in *'"thrust":"curve"'*) ;; *) fail "numeric did not use the curve";; esac
}

test_caporaso() {
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.680 --k 0.000730 "${SITE[@]}" --caporaso --json
	status_is 0
	# V_b = t_b (F - m g) / sqrt(m^2 + k t_b^2 (F - m g)) with m 1.246, k 7.3e-4
	want=$(awk 'BEGIN { w = 65 - 1.246 * 9.80665; printf "%.12g", 10.8 * w / sqrt(1.246^2 + 7.3e-4 * 10.8^2 * w) }')
	near "$(jnum burnout_velocity_mps "$(jobj caporaso)")" "$want" 1e-9 "Caporaso V_b"
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.680 --k 0.000730 --caporaso
	output_contains "Caporaso (seed 001"
}

test_delays_nearest() {
	# coast 13.71 s: of 6-10-15 the 15 s delay, 1.29 s after apogee, falling
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.680 --k 0.000730 "${SITE[@]}" --delays 6-10-15 --json
	status_is 0
	d=$(printf '%s' "$out" | sed -n 's/.*"nearest_delay":{\([^}]*\)}.*/\1/p')
	near "$(jnum delay_s "{$d}")" 15 0 delay
	near "$(jnum deploy_time_s "{$d}")" 25.8 1e-12 "deploy time"
	want=$(awk 'BEGIN { v = sqrt(1.057 * 9.80665 / 7.3e-4); w = sqrt(9.80665 * 7.3e-4 / 1.057); x = w * (15 - 13.71170451); printf "%.12g", -v * (exp(x) - exp(-x)) / (exp(x) + exp(-x)) }')
	near "$(jnum deploy_velocity_mps "{$d}")" "$want" 1e-6 "deploy velocity"
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.680 --k 0.000730 --delays 6-10-15
	output_contains "nearest offered delay"
	output_contains "m/s falling"
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.680 --k 0.000730 --delays 6--10
	status_is 2
	error_contains "delays '6--10'"
	# the I65W file is plugged
	run_prog "$AERODAQ" predict --eng "$TOP/fixtures/motors/AeroTech_I65W.eng" "${HYP[@]}"
	output_contains "none (plugged)"
}

test_stability_block() {
	# DTV-1-like K1, K2 (reference/dynamic-stability.md): zeta = K2 sqrt(rho/2) / (2 sqrt(K1 I))
	run_prog "$AERODAQ" predict "${J125[@]}" "${HYP[@]}" "${SITE[@]}" --inertia 0.05 --k1 0.002 --k2 0.0005 --guide-length 3 --json
	status_is 0
	one_json_object
	n=$(printf '%s' "$out" | grep -o '"point":"[a-z ]*"' | tr '\n' ' ')
	[ "$n" = '"point":"guide exit" "point":"burnout" "point":"peak speed" ' ] || fail "stability points: $n"
	z=$(printf '%s' "$out" | grep -o '"point":"burnout"[^}]*' | grep -o '"damping_ratio":[0-9.e-]*' | cut -d: -f2)
	rho=$(printf '%s' "$out" | grep -o '"point":"burnout"[^}]*' | grep -o '"rho_kg_m3":[0-9.e-]*' | cut -d: -f2)
	want=$(awk -v r="$rho" 'BEGIN { printf "%.12g", 0.0005 * sqrt(r / 2) / (2 * sqrt(0.002 * 0.05)) }')
	near "$z" "$want" 1e-9 "zeta at burnout"
	# jet damping from --nozzle-cg raises C2 during the burn
	run_prog "$AERODAQ" predict "${J125[@]}" "${HYP[@]}" "${SITE[@]}" --inertia 0.05 --k1 0.002 --k2 0.0005 --nozzle-cg 0.5
	status_is 0
	output_contains "dynamic stability"
	output_contains "severely underdamped"
	error_contains "dynamic stability at burnout: severely underdamped"
	# no stability data: no block
	run_prog "$AERODAQ" predict "${J125[@]}" "${HYP[@]}"
	case "$out" in *"dynamic stability"*) fail "block without I_L, K1, K2";; esac
}

test_plot_figure2_and_figure1() {
	command -v gnuplot >/dev/null || { fail "gnuplot missing (scripts/deps.sh runtime)"; return; }
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" "${SITE[@]}" --plot "$TMP/fig2.txt"
	status_is 0
	[ -s "$TMP/fig2.txt" ] && [ -s "$TMP/fig2.gp" ] || fail "figure 2 not written"
	grep -q "Figure 2" "$TMP/fig2.gp" || fail "figure 2 script"
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" "${SITE[@]}" --numeric --plot "$TMP/fig2n.txt"
	status_is 0
	grep -q "numeric" "$TMP/fig2n.gp" || fail "numeric curve on figure 2"
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" "${SITE[@]}" --sweep cd=0.3:0.7:0.01 --fit-cd 3006 --plot "$TMP/fig1.txt"
	status_is 0
	grep -q "Figure 1" "$TMP/fig1.gp" || fail "figure 1 script"
	[ -s "$TMP/fig1.txt" ] || fail "figure 1 not rendered"
}

test_no_liftoff() {
	run_prog "$AERODAQ" predict --thrust 12 --burn-time 10.8 --motor-mass 0.755 --prop-mass 0.378 "${HYP[@]}"
	status_is 2
	error_contains "no liftoff"
	error_contains "F <= m g"
	case "$out$err" in *nan*|*NaN*) fail "NaN printed";; esac
	run_prog "$AERODAQ" predict --thrust 12 --burn-time 10.8 --motor-mass 0.755 --prop-mass 0.378 "${HYP[@]}" --json
	status_is 2
	[ -z "$out" ] || fail "stdout not empty on error"
}

test_bad_inputs() {
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.68 --diameter 0.062 --cd 0
	status_is 2
	error_contains "--cd: expected a number > 0, got '0'"
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.68 --diameter 0.062 --cd -0.4
	status_is 2
	run_prog "$AERODAQ" predict "${I65[@]}" --mass -0.1 --diameter 0.062 --cd 0.4
	status_is 2
	error_contains "--mass: expected a number >= 0 (kg), got '-0.1'"
	run_prog "$AERODAQ" predict --thrust 65 --burn-time -1 --motor-mass 0.755 --prop-mass 0.378 "${HYP[@]}"
	status_is 2
	error_contains "--burn-time: expected a number > 0 (s), got '-1'"
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.68 --diameter abc --cd 0.4
	status_is 2
	error_contains "expected a number, got 'abc'"
	run_prog "$AERODAQ" predict --thrust 65 --burn-time 10.8 --motor-mass 0.3 --prop-mass 0.378 "${HYP[@]}"
	status_is 2
	error_contains "propellant mass 0.378 kg must be less than the motor mass"
}

test_missing_inputs() {
	run_prog "$AERODAQ" predict "${HYP[@]}"
	status_is 2
	error_contains "no motor"
	run_prog "$AERODAQ" predict --thrust 65 --burn-time 10.8 "${HYP[@]}"
	status_is 2
	error_contains "explicit motor incomplete"
	run_prog "$AERODAQ" predict "${I65[@]}" --diameter 0.062 --cd 0.4
	status_is 2
	error_contains "missing --mass"
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.68 --cd 0.4
	status_is 2
	error_contains "missing body diameter"
	run_prog "$AERODAQ" predict "${I65[@]}" --mass 0.68 --diameter 0.062
	status_is 2
	error_contains "missing drag coefficient"
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" --fit-cd
	status_is 2
	error_contains "needs --vehicle NAME"
}

test_conflicting_options() {
	run_prog "$AERODAQ" predict --eng "$TOP/fixtures/motors/AeroTech_I65W.eng" --thrust 65 --burn-time 10.8 "${HYP[@]}"
	status_is 2
	error_contains "conflicting motor options"
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" --temp-f 100 --temp-c 30
	status_is 2
	error_contains "conflict"
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" --rho 1.1 --site-alt-m 1220
	status_is 2
	error_contains "--rho and --site-alt-m conflict"
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" --k 0.00073 --fit-cd 3006
	status_is 2
	run_prog "$AERODAQ" predict --eng "$TOP/fixtures/motors/AeroTech_I65W.eng" --motor-mass 1 "${HYP[@]}"
	status_is 2
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" --bogus
	status_is 2
	run_prog "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" extra
	status_is 2
	error_contains "unexpected argument 'extra'"
}

test_eng_errors() {
	run_prog "$AERODAQ" predict --eng "$TMP/none.eng" "${HYP[@]}"
	[ "$status" -ne 0 ] || fail "missing file accepted"
	error_contains "none.eng"
	printf 'I65 54 235 P 0.37 0.76 AT\n0.5 100\n0.4 50\n' >"$TMP/bad.eng"
	run_prog "$AERODAQ" predict --eng "$TMP/bad.eng" "${HYP[@]}"
	status_is 2
	error_contains "bad.eng"
}

test_corrupt_motor_fixtures() {
	# fixtures/corrupt/predict: well-formed files that cannot fly
	C="$TOP/fixtures/corrupt/predict"
	run_prog "$AERODAQ" predict --eng "$C/weak.eng" "${HYP[@]}"
	status_is 2
	error_contains "no liftoff"
	run_prog "$AERODAQ" predict --eng "$C/zero-thrust.eng" "${HYP[@]}"
	status_is 2
	error_contains "zero-thrust.eng: the thrust curve has no thrust"
	run_prog "$AERODAQ" predict --eng "$C/stalls.eng" "${HYP[@]}" --numeric
	status_is 2
	error_contains "stops climbing during the burn"
	[ -z "$out" ] || fail "partial output on stdout"
}

test_plot_without_gnuplot() {
	# the numbers still come out; the message says how to get plots; exit 1
	mkdir -p "$TMP/nobin"
	run_prog env PATH="$TMP/nobin" "$AERODAQ" predict "${I65[@]}" "${HYP[@]}" --plot "$TMP/nog.png"
	status_is 1
	output_contains "apogee"
	error_contains "warning: no plot: gnuplot not found"
	[ -s "$TMP/nog.gp" ] || fail "script not written without gnuplot"
}

test_help() {
	run_prog "$AERODAQ" predict --help
	status_is 0
	output_contains "--fit-cd APOGEE_M"
	output_contains "Exit status"
}

run_tests
