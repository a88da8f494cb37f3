#!/usr/bin/env bash
# test_inertia.sh - `aerodaq inertia` against closed forms: the torsion
# wire ratio I_s (T_L/T_s)^2, the bifilar pendulum checked against the
# exact geometry of two wires (stiffness by numerical differentiation of
# the potential energy, independent of the formula in the code), a period
# fitted from a run file, and the refusals.
. "$(dirname "$0")/lib.sh"

near() { awk -v a="$1" -v b="$2" -v s="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= s) }'; }

test_torsion_ratio() {
	run_prog "$AERODAQ" inertia torsion --ref-inertia 1e-3 --ref-period 2 --period 1.9 \
		--period-stderr 0.01 --json
	status_is 0
	near "$(echo "$out" | jq .inertia_kgm2)" 9.025e-4 1e-15 || fail "I $(echo "$out" | jq .inertia_kgm2)"
	# relative uncertainty 2 x 0.01 / 1.9
	near "$(echo "$out" | jq .inertia_stderr_kgm2)" "$(awk 'BEGIN { printf "%.12g", 9.025e-4 * 0.02 / 1.9 }')" 1e-12 ||
		fail "stderr $(echo "$out" | jq .inertia_stderr_kgm2)"
	run_prog "$AERODAQ" inertia torsion --ref-inertia 1e-3 --ref-period 2 --period 1.9
	output_contains "inertia I_L: 0.0009025"
	output_contains "9025 g cm^2"
}

test_bifilar_against_geometry() {
	# uniform rod 0.2 kg, 0.5 m long: I = m l^2 / 12; wires 1.2 m long, 0.3 m apart.
	# Twisting by th lifts the rod by h = L - sqrt(L^2 - 2 b^2 (1 - cos th)), b = d/2:
	# k = m g h''(0), by a central difference; then T = 2 pi sqrt(I / k).
	# (h written as x / (L + sqrt(L^2 - x)), x = 4 b^2 sin^2(th/2), against cancellation)
	T=$(awk 'function h(th,  x) { x = 4 * b * b * sin(th / 2) ^ 2; return x / (L + sqrt(L * L - x)) }
		BEGIN { m = 0.2; L = 1.2; b = 0.15; g = 9.80665; e = 1e-3
			k = m * g * (h(e) - 2 * h(0) + h(-e)) / (e * e); I = m * 0.25 / 12
			printf "%.12g", 2 * 3.14159265358979 * sqrt(I / k) }')
	run_prog "$AERODAQ" inertia bifilar --mass 0.2 --spacing 0.3 --length 1.2 --period "$T" --json
	status_is 0
	near "$(echo "$out" | jq .inertia_kgm2)" "$(awk 'BEGIN { printf "%.12g", 0.2 * 0.25 / 12 }')" 1e-9 ||
		fail "I $(echo "$out" | jq .inertia_kgm2) for T $T"
}

test_period_from_a_run() {
	# the DTV-1 fixture: w_n = 12.6773 rad/s -> natural period 0.495626 s
	run_prog "$AERODAQ" inertia torsion --ref-inertia 1e-3 --ref-period 0.5 \
		--run "$TOP/fixtures/balance/dtv1-deg.csv" --json
	status_is 0
	near "$(echo "$out" | jq .period_s)" 0.495626 2e-5 || fail "period $(echo "$out" | jq .period_s)"
	near "$(echo "$out" | jq .inertia_kgm2)" 9.8259e-4 1e-7 || fail "I"
	echo "$out" | jq -e '.period_stderr_s > 0 and .period_stderr_s < 1e-4' >/dev/null || fail "period stderr"
	# the same record as the reference body gives the ratio 1
	run_prog "$AERODAQ" inertia torsion --ref-inertia 2e-3 --ref-run "$TOP/fixtures/balance/dtv1-deg.csv" \
		--run "$TOP/fixtures/balance/dtv1-deg.csv" --json
	near "$(echo "$out" | jq .inertia_kgm2)" 2e-3 1e-15 || fail "ratio"
}

test_refusals() {
	run_prog "$AERODAQ" inertia; status_is 2; error_contains "torsion or bifilar"
	run_prog "$AERODAQ" inertia trifilar --period 1; status_is 2; error_contains "trifilar"
	run_prog "$AERODAQ" inertia torsion --period 1 --ref-period 1; status_is 2; error_contains "--ref-inertia"
	run_prog "$AERODAQ" inertia torsion --ref-inertia 1 --period 1; status_is 2; error_contains "--ref-period"
	run_prog "$AERODAQ" inertia torsion --ref-inertia 1 --ref-period 1 --period 1 --run x.csv
	status_is 2
	run_prog "$AERODAQ" inertia bifilar --mass 1 --period 1; status_is 2; error_contains "--spacing"
	run_prog "$AERODAQ" inertia bifilar --mass 1 --spacing 3 --length 1 --period 1; status_is 2
	run_prog "$AERODAQ" inertia bifilar --mass -1 --spacing 0.1 --length 1 --period 1; status_is 2
	run_prog "$AERODAQ" inertia torsion --ref-inertia 1 --ref-period 1 \
		--run "$TOP/fixtures/corrupt/balance/overdamped.csv"
	status_is 2
	error_contains "overdamped.csv"
	[ -z "$out" ] || fail "numbers for an overdamped record"
}

run_tests
