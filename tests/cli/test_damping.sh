#!/usr/bin/env bash
# test_damping.sh - `aerodaq damping` end to end against known answers:
# the simulated balance at two airspeeds (C1 ~ V^2, C2 ~ V, zeta, K1, K2
# unchanged), Coulomb friction put into the sim, the DTV-1 fixture, the
# tare and coast-down corrections, the JSON contract, the plot, and the
# corrupt and degenerate records (exit 2 with a message, not numbers).
. "$(dirname "$0")/lib.sh"

RIG=$TOP/rigs/balance.rig
FIX=$TOP/fixtures
I=9.1e-4

# sim record: $1 file, $2 extra URI options; 5 releases, 51 s of data
sim() {
	"$AERODAQ" swing --rig "$RIG" -q -D 52 -o "$1" \
		-d "sim:balance?releases=5&speed=max&$2" >/dev/null 2>"$TMP/sim.err" ||
		{ fail "swing: $(cat "$TMP/sim.err")"; return 1; }
}
j() { jq -r "$1" "$2"; }
# |a - b| <= k * s
near() { awk -v a="$1" -v b="$2" -v s="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= s) }'; }

test_two_airspeeds_scale() {
	sim "$TMP/v15.csv" "airspeed_mps=15&turbulence_nm_rthz=1e-5&seed=11" || return
	sim "$TMP/v30.csv" "airspeed_mps=30&turbulence_nm_rthz=1e-5&seed=12" || return
	"$AERODAQ" damping --json "$TMP/v15.csv" >"$TMP/a.json" || { fail "damping v15"; return; }
	"$AERODAQ" damping --json "$TMP/v30.csv" >"$TMP/b.json" || { fail "damping v30"; return; }
	[ "$(j .summary.n_releases "$TMP/a.json")" = 5 ] || fail "n_releases $(j .summary.n_releases "$TMP/a.json")"
	for pair in "c1_nm_per_rad c1_stderr_nm_per_rad 4" "c2_nms_per_rad c2_stderr_nms_per_rad 2" \
		    "damping_ratio damping_ratio_stderr 1" "k1_m3 k1_stderr_m3 1" "k2_m4 k2_stderr_m4 1"; do
		set -- $pair
		a=$(j ".summary.$1" "$TMP/a.json"); sa=$(j ".summary.$2" "$TMP/a.json")
		b=$(j ".summary.$1" "$TMP/b.json"); sb=$(j ".summary.$2" "$TMP/b.json")
		# b = ratio * a within 3 combined standard errors
		s=$(awk -v r="$3" -v sa="$sa" -v sb="$sb" 'BEGIN { print 3 * sqrt(sb * sb + r * r * sa * sa) }')
		r=$(awk -v r="$3" -v a="$a" 'BEGIN { print r * a }')
		near "$b" "$r" "$s" || fail "$1: $b at 30 m/s vs $3 x $a at 15 m/s (3 sigma = $s)"
	done
	# and against the sim's truth: K1 1.06122e-3 m^3, K2 1.7143e-4 m^4, zeta 0.06826
	near "$(j .summary.k1_m3 "$TMP/a.json")" 1.06122e-3 1.1e-5 || fail "K1 $(j .summary.k1_m3 "$TMP/a.json")"
	near "$(j .summary.k2_m4 "$TMP/a.json")" 1.7143e-4 3e-6 || fail "K2 $(j .summary.k2_m4 "$TMP/a.json")"
	near "$(j .summary.damping_ratio "$TMP/a.json")" 0.06826 0.0007 || fail "zeta"
	near "$(j .summary.airspeed_mps "$TMP/b.json")" 30 0.1 || fail "airspeed $(j .summary.airspeed_mps "$TMP/b.json")"
	near "$(j .summary.rho_kg_m3 "$TMP/a.json")" 1.22500 0.0005 || fail "rho"
}

test_coulomb_friction_recovered() {
	# M_f = Delta C1 with Delta = 0.1 deg (1 % of the release), C1 = 0.14625 N m/rad
	sim "$TMP/cf.csv" "coulomb_nm=2.5525e-4&seed=5" || return
	run_prog "$AERODAQ" damping --json "$TMP/cf.csv"
	status_is 0
	echo "$out" >"$TMP/cf.json"
	near "$(j .summary.coulomb_friction_rad "$TMP/cf.json")" 1.7453e-3 1.7e-4 ||
		fail "Delta $(j .summary.coulomb_friction_rad "$TMP/cf.json") rad, want 1.745e-3"
	near "$(j .summary.coulomb_damping_rate_per_s "$TMP/cf.json")" 0.8654 0.05 ||
		fail "Feeny-Liang D $(j .summary.coulomb_damping_rate_per_s "$TMP/cf.json")"
	[ "$(j .summary.coulomb_significant "$TMP/cf.json")" = true ] || fail "friction not flagged"
	# the viscous-model D is inflated, as the reference warns (+25..57 %)
	echo "$out" | jq -e '.summary.damping_rate_per_s > 1.15 * 0.8654' >/dev/null || fail "D not inflated?"
	run_prog "$AERODAQ" damping "$TMP/cf.csv"
	output_contains "Coulomb friction Delta"
	output_contains "the Feeny-Liang D is"
	# without friction: no flag
	run_prog "$AERODAQ" damping --inertia $I --json "$FIX/balance/dtv1-deg.csv"
	echo "$out" | jq -e '.summary.coulomb_significant == false' >/dev/null || fail "false friction flag"
}

test_dtv1_fixture_no_options() {
	run_prog "$AERODAQ" damping --inertia $I --airspeed 15 --rho 1.225 --ref-area 4.56e-4 \
		--ref-length 0.0241 --json "$FIX/balance/dtv1-deg.csv"
	status_is 0
	echo "$out" >"$TMP/d.json"
	near "$(j .summary.natural_frequency_hz "$TMP/d.json")" 2.0177 0.0005 || fail "f_n"
	near "$(j .summary.damping_rate_per_s "$TMP/d.json")" 0.86539 0.002 || fail "D"
	near "$(j .summary.damping_ratio "$TMP/d.json")" 0.068263 0.0002 || fail "zeta"
	near "$(j .summary.c1_nm_per_rad "$TMP/d.json")" 0.14625 0.0003 || fail "C1"
	near "$(j .summary.c2_nms_per_rad "$TMP/d.json")" 1.575e-3 4e-6 || fail "C2"
	# K1 = C1 / (rho V^2 / 2), Cm_alpha = -C1 / (q A d), from the printed C1
	c1=$(j .summary.c1_nm_per_rad "$TMP/d.json")
	near "$(j .summary.k1_m3 "$TMP/d.json")" "$(awk -v c="$c1" 'BEGIN { printf "%.12g", c / (0.5 * 1.225 * 225) }')" 1e-9 || fail "K1"
	near "$(j .summary.cm_alpha_per_rad "$TMP/d.json")" \
		"$(awk -v c="$c1" 'BEGIN { printf "%.12g", -c / (0.5 * 1.225 * 225 * 4.56e-4 * 0.0241) }')" 1e-3 || fail "Cm_alpha"
	[ "$(j .summary.band "$TMP/d.json")" = underdamped ] || fail "band"
	# Mandell's step response: first peak (1/C1)(1 + exp(-pi zeta / sqrt(1 - zeta^2)))
	z=$(j .summary.damping_ratio "$TMP/d.json")
	near "$(j .summary.responses.step_first_peak_rad_per_nm "$TMP/d.json")" \
		"$(awk -v c="$c1" -v z="$z" 'BEGIN { printf "%.12g", (1 + exp(-3.14159265358979 * z / sqrt(1 - z * z))) / c }')" 1e-6 ||
		fail "step peak"
}

test_json_contract() {
	run_prog "$AERODAQ" damping --inertia $I --airspeed 15 --json "$FIX/balance/dtv1-deg.csv"
	status_is 0
	echo "$out" | jq -e 'type == "object"' >/dev/null || { fail "not one JSON object"; return; }
	for k in damped_frequency_hz natural_frequency_hz damping_rate_per_s damping_ratio c1_nm_per_rad \
		 c2_nms_per_rad inertia_kgm2 airspeed_mps rho_kg_m3 k1_m3 k2_m4 coulomb_friction_rad; do
		echo "$out" | jq -e ".releases[0] | has(\"$k\")" >/dev/null || fail "releases[0] lacks $k"
		echo "$out" | jq -e ".summary | has(\"$k\")" >/dev/null || fail "summary lacks $k"
	done
	for m in fft logdec nls; do
		for k in frequency_hz frequency_stderr_hz damping_rate_per_s damping_rate_stderr_per_s; do
			echo "$out" | jq -e ".releases[0].$m | has(\"$k\")" >/dev/null || fail "$m lacks $k"
		done
	done
	echo "$out" | jq -e '.summary.n_releases == 3 and (.summary | has("damping_ratio_stderr"))' >/dev/null ||
		fail "summary n_releases / damping_ratio_stderr"
	echo "$out" | jq -e '.releases | length == 3' >/dev/null || fail "3 releases"
	# the FFT peak sits ~zeta^2/2 above the damped frequency (docs/stability.md)
	echo "$out" | jq -e '.releases[0] | (.fft.frequency_hz / .nls.frequency_hz - 1) > 0.0015' >/dev/null ||
		fail "fft bias"
	# a missing airspeed is null, not a number
	run_prog "$AERODAQ" damping --inertia $I --json "$FIX/balance/dtv1-deg.csv"
	echo "$out" | jq -e '.summary.k1_m3 == null and .summary.airspeed_mps == null' >/dev/null || fail "null K1"
}

test_tare_removes_the_spring() {
	sim "$TMP/on.csv" "airspeed_mps=15&spring_nm_per_rad=0.05&friction_nms=1e-4&seed=21" || return
	sim "$TMP/off.csv" "airspeed_mps=0&spring_nm_per_rad=0.05&friction_nms=1e-4&seed=22" || return
	run_prog "$AERODAQ" damping --json --tare "$TMP/off.csv" "$TMP/on.csv"
	status_is 0
	echo "$out" >"$TMP/t.json"
	near "$(j .summary.c1_nm_per_rad "$TMP/t.json")" 0.14625 0.0005 || fail "C1 after tare $(j .summary.c1_nm_per_rad "$TMP/t.json")"
	near "$(j .summary.c2_nms_per_rad "$TMP/t.json")" 1.575e-3 2e-5 || fail "C2 after tare $(j .summary.c2_nms_per_rad "$TMP/t.json")"
	near "$(j .tare.natural_frequency_hz "$TMP/t.json")" \
		"$(awk 'BEGIN { print sqrt(0.05 / 9.1e-4) / (2 * 3.14159265358979) }')" 0.001 || fail "tare f_n"
	# without the tare the spring adds to C1
	run_prog "$AERODAQ" damping --json "$TMP/on.csv"
	echo "$out" | jq -e '.summary.c1_nm_per_rad > 0.19' >/dev/null || fail "untared C1"
}

test_coast_down_subtracts_mechanical_damping() {
	# dW/dt = -a W - b, a = 0.2 1/s, b = 1 rad/s^2, W0 = 10 rad/s (closed form, unwrapped angle)
	awk 'BEGIN { print "time_s,angle_deg"; a = 0.2; b = 1; w0 = 10; ts = log((w0 + b / a) / (b / a)) / a
		for (i = 0; i <= 2000; i++) { t = i / 200; if (t > ts) t = ts
			th = (w0 + b / a) / a * (1 - exp(-a * t)) - b / a * t
			printf "%.4f,%.6f\n", i / 200, th * 180 / 3.14159265358979 } }' >"$TMP/coast.csv"
	run_prog "$AERODAQ" damping --inertia $I --json --coast-down "$TMP/coast.csv" "$FIX/balance/dtv1-deg.csv"
	status_is 0
	echo "$out" >"$TMP/c.json"
	near "$(j .coast_down.viscous_per_s "$TMP/c.json")" 0.2 0.002 || fail "a $(j .coast_down.viscous_per_s "$TMP/c.json")"
	near "$(j .coast_down.coulomb_rad_per_s2 "$TMP/c.json")" 1.0 0.01 || fail "b"
	near "$(j .coast_down.c_mech_nms_per_rad "$TMP/c.json")" 1.82e-4 2e-6 || fail "c_mech"
	# D_aero = D - a/2
	near "$(j .summary.damping_rate_per_s "$TMP/c.json")" 0.76539 0.002 || fail "D after coast-down"
	run_prog "$AERODAQ" damping --tare "$TMP/coast.csv" --coast-down "$TMP/coast.csv" "$FIX/balance/dtv1-deg.csv"
	status_is 2
	error_contains "give one"
}

test_plot_written() {
	run_prog "$AERODAQ" damping --inertia $I --plot "$TMP/p.png" --plot-release 2 "$FIX/balance/dtv1-deg.csv"
	status_is 0
	[ -f "$TMP/p.gp" ] || { fail "no gnuplot script"; return; }
	grep -q "multiplot" "$TMP/p.gp" || fail "script"
	if command -v gnuplot >/dev/null; then [ -s "$TMP/p.png" ] || fail "no image"; fi
	run_prog "$AERODAQ" damping --plot "$TMP/q.png" --plot-release 9 "$FIX/balance/dtv1-deg.csv"
	status_is 2
	error_contains "--plot-release 9"
}

test_plot_without_gnuplot_keeps_numbers() {
	# the same end of a plot as thrust and predict: numbers, one warning, exit 1
	mkdir -p "$TMP/nobin"
	run_prog env PATH="$TMP/nobin" "$AERODAQ" damping --inertia-kgm2 $I --plot "$TMP/ng.png" \
		"$FIX/balance/dtv1-deg.csv"
	status_is 1
	output_contains "summary over 3 releases"
	error_contains "warning: no plot: gnuplot not found"
	[ -s "$TMP/ng.gp" ] || fail "script not written without gnuplot"
	[ ! -e "$TMP/ng.png" ] || fail "an image appeared"
	run_prog env PATH="$TMP/nobin" "$AERODAQ" damping --inertia-kgm2 $I --plot "$TMP/ng.png" --json \
		"$FIX/balance/dtv1-deg.csv"
	status_is 1
	case "$out" in "{"*"}") ;; *) fail "--json not one object without gnuplot";; esac
}

test_text_report() {
	run_prog "$AERODAQ" damping --inertia $I --airspeed 15 "$FIX/balance/dtv1-deg.csv"
	status_is 0
	output_contains "3 releases, 200 Hz sampling"
	output_contains "logdec"
	output_contains "summary over 3 releases"
	output_contains "C1 (corrective, Ccm)"
	output_contains "resonance at"
	output_contains "verdict: underdamped"
}

test_corrupt_and_degenerate_records() {
	C=$FIX/corrupt/balance
	run_prog "$AERODAQ" damping "$C/no-release.csv"; status_is 2; error_contains "no release found"
	run_prog "$AERODAQ" damping "$C/clipped.csv"; status_is 2; error_contains "clipped sensor"
	run_prog "$AERODAQ" damping "$C/overdamped.csv"; status_is 2; error_contains "overdamped"
	run_prog "$AERODAQ" damping "$C/too-few-cycles.csv"; status_is 2; error_contains "cycles above the noise"
	run_prog "$AERODAQ" damping "$C/nonuniform-time.csv"; status_is 2; error_contains "not uniform"
	run_prog "$AERODAQ" damping "$C/not-a-number.csv"; status_is 2; error_contains "not-a-number.csv:3"
	run_prog "$AERODAQ" damping "$C/no-angle-column.csv"; status_is 2; error_contains "--angle-unit"
	[ -z "$out" ] || fail "numbers printed for a corrupt record: $out"
	run_prog "$AERODAQ" damping "$TMP/missing.csv"; [ "$status" -ne 0 ] || fail "missing file accepted"
	error_contains "missing.csv"
	run_prog "$AERODAQ" damping --angle-unit grad "$FIX/balance/dtv1-deg.csv"; status_is 2
	run_prog "$AERODAQ" damping --inertia -1 "$FIX/balance/dtv1-deg.csv"; status_is 2
	run_prog "$AERODAQ" damping; status_is 2
}

test_turbulence_shows_in_the_residuals() {
	sim "$TMP/turb.csv" "turbulence_nm_rthz=5e-5&seed=31" || return
	run_prog "$AERODAQ" damping --json "$TMP/turb.csv"
	status_is 0
	echo "$out" | jq -e '[.releases[].residual_lag1 > 0.5] | all' >/dev/null || fail "white residuals with turbulence?"
	run_prog "$AERODAQ" damping "$TMP/turb.csv"
	output_contains "the residuals are not white"
	# white sensor noise only: no note
	run_prog "$AERODAQ" damping --inertia $I "$FIX/balance/dtv1-deg.csv"
	case "$out" in *"not white"*) fail "note on white noise";; esac
}

test_clipped_adc_in_a_run_file() {
	# 1.5 V/deg: the 10 deg hold is 15 V, beyond the +-10 V converter
	sim "$TMP/clip.csv" "angle_v_per_deg=1.5&seed=2" || return
	run_prog "$AERODAQ" damping "$TMP/clip.csv"
	status_is 2
	error_contains "end of the ADC's range"
}

run_tests
