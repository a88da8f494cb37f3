#!/usr/bin/env bash
# test_custom_motor.sh - the custom-motor path end to end on the simulated
# stand (rigs/stand-chamber.rig: KNSU, r = 1.00731e-4 P^0.319, two BATES
# grains 44 x 18 x 72 mm): fire through three throats -> thrust (the chamber
# figures against their closed forms, stored with the tests) -> burnrate on
# the stored tests and on the run files (the law within its standard errors,
# 0.003 on n, 1 % on r at the mid pressure) -> --ric, which openMotor, where
# it is importable, simulates to the measured impulse.
. "$(dirname "$0")/lib.sh"

cd "$TOP" || exit 1

PY=${AERODAQ_OM_PYTHON:-/usr/bin/python3}
export QT_QPA_PLATFORM=offscreen
RIG=rigs/stand-chamber.rig
A=1.00731e-4
N=0.319
CSTAR=918.88
THROATS=(8 9.5 11)
DEV=$(sed -n 's/^device = //p' $RIG)
DB="$TMP/campaign.db"

# The campaign: one firing per throat, each analysed and stored.
for d in "${THROATS[@]}"; do
	"$AERODAQ" fire --rig $RIG --device "${DEV/throat_mm=9/throat_mm=$d}&speed=max" -q \
		-o "$TMP/f$d.csv" >"$TMP/fire$d.out" 2>&1 || echo "fire $d failed: $(cat "$TMP/fire$d.out")"
	"$AERODAQ" thrust --throat-mm "$d" --json --store --motor 'KNSU 44' --db "$DB" \
		"$TMP/f$d.csv" >"$TMP/thrust$d.json" 2>"$TMP/thrust$d.err" || echo "thrust $d failed: $(cat "$TMP/thrust$d.err")"
done

# The run file carries the chamber channel and the rig's [motor].
test_run_file_metadata() {
	local f="$TMP/f9.5.csv"
	grep -qx '# channel.chamber.role: chamber' "$f" || fail "no role"
	grep -qx '# channel.chamber.pressure_reference: gauge' "$f" || fail "no pressure reference"
	grep -qx '# ambient_pa: 101325' "$f" || fail "no ambient_pa"
	grep -qx '# motor.grain: bates:44,18,72,2' "$f" || fail "no motor.grain"
	grep -qx '# motor.throat_mm: 9' "$f" || fail "no motor.throat_mm"
}

# c* = A_t int P dt / m_p is the simulator's 918.88 m/s (the nozzle passes
# all the propellant); Kn at zero regression pi d0 L0 + (pi/4)(D^2 - d0^2)
# per end, over A_t; Isp = C_F c* / g0; the pressure's action time near the
# law's web time; every chamber key present.
test_thrust_chamber_closed_forms() {
	local d
	for d in "${THROATS[@]}"; do
		out=$(cat "$TMP/thrust$d.json")
		echo "$out" | jq -e --argjson d "$d" --argjson cs $CSTAR '
			.chamber as $c
			| ($c | keys) as $k
			| (["action_time_s", "average_pressure_pa", "cstar_mps", "kn_initial", "kn_peak",
			    "peak_pressure_pa", "pressure_impulse_pa_s", "thrust_coefficient"] - $k) == []
			and (($c.cstar_mps / $cs - 1) | fabs) < 5e-4
			and (($c.kn_initial / ((3.141592653589793 * 0.018 * 0.072 + 3.141592653589793 / 2
				* (0.044 * 0.044 - 0.018 * 0.018)) * 2 / (3.141592653589793 / 4 * $d * $d * 1e-6)) - 1) | fabs) < 1e-12
			and (($c.isp_s / ($c.thrust_coefficient * $c.cstar_mps / 9.80665) - 1) | fabs) < 1e-12
			and (($c.isp_s / .isp_s - 1) | fabs) < 1e-12
			and $c.pressure_reference == "gauge" and $c.ambient_source == "given"
			and $c.peak_pressure_pa > $c.average_pressure_pa' >/dev/null ||
			fail "throat $d: $(echo "$out" | jq -c '.chamber | {cstar_mps, kn_initial, thrust_coefficient, isp_s}')"
	done
	# a higher pressure, a shorter burn: the action times fall with the throat
	jq -s -e '.[0].chamber.action_time_s < .[1].chamber.action_time_s
		and .[1].chamber.action_time_s < .[2].chamber.action_time_s' \
		"$TMP/thrust8.json" "$TMP/thrust9.5.json" "$TMP/thrust11.json" >/dev/null || fail "action times"
}

test_thrust_without_pressure_has_null_chamber() {
	run_prog "$AERODAQ" thrust --json fixtures/motors/AeroTech_G80T.eng
	status_is 0
	echo "$out" | jq -e '.chamber == null' >/dev/null || fail "chamber $(echo "$out" | jq -c .chamber)"
	# without the throat: c* and C_F unknown, null
	run_prog "$AERODAQ" thrust --json --pressure-column chamber_pa --ambient-pa 101325 fixtures/openmotor/knsu_t09_gauge.csv
	status_is 0
	echo "$out" | jq -e '.chamber.cstar_mps == null and .chamber.thrust_coefficient == null
		and .chamber.kn_initial == null and .chamber.peak_pressure_pa > 5e6' >/dev/null ||
		fail "chamber $(echo "$out" | jq -c .chamber)"
}

test_thrust_plot_has_the_pressure_axis() {
	run_prog "$AERODAQ" thrust --throat-mm 9.5 --plot "$TMP/p.txt" "$TMP/f9.5.csv"
	grep -q "axes x1y2" "$TMP/p.gp" || fail "no second axis in p.gp"
	grep -q "set y2label 'chamber pressure (MPa, absolute)'" "$TMP/p.gp" || fail "no y2 label"
}

# law_ok TOL_N TOL_R: as test_burnrate.sh's, against this rig's law.
law_ok() {
	echo "$out" | jq -e --argjson a $A --argjson n $N --argjson tn "$1" --argjson tr "$2" '
		(.n - $n | fabs) <= $tn
		and ((.burn_rate_mid_mps / ($a * pow(.pressure_mid_pa; $n)) - 1) | fabs) <= $tr
		and (.n - $n | fabs) <= 2 * .n_stderr and (.a - $a | fabs) <= 2 * .a_stderr' >/dev/null ||
		fail "law: $(echo "$out" | jq -c '{a, a_stderr, n, n_stderr, burn_rate_mid_mps, pressure_mid_pa}')"
}

test_burnrate_from_stored_tests() {
	run_prog "$AERODAQ" burnrate --json --db "$DB" test:1 test:2 test:3 --ric "$TMP/knsu.ric" \
		--ric-source 2 --gamma 1.133 --propellant 'KNSU sim'
	status_is 0
	law_ok 0.003 0.01
	echo "$out" | jq -e '.propellant.name == "KNSU sim" and (.tests | map(.source)) == ["test:1", "test:2", "test:3"]
		and (.tests[1].throat_mm == 9.5) and (.density_kg_m3 - 1800 | fabs) < 0.01' >/dev/null ||
		fail "$(echo "$out" | jq -c '{propellant, s: [.tests[] | .source, .throat_mm], density_kg_m3}')"
	grep -q "^    name: 'KNSU sim'$" "$TMP/knsu.ric" || fail "the .ric's propellant is not 'KNSU sim'"
}

# The run files with their throats in the query: the same law as the stored tests.
test_burnrate_from_run_files_matches() {
	local stored
	run_prog "$AERODAQ" burnrate --json --db "$DB" test:1 test:2 test:3
	stored=$out
	run_prog "$AERODAQ" burnrate --json "$TMP/f8.csv?throat_mm=8" "$TMP/f9.5.csv?throat_mm=9.5" "$TMP/f11.csv?throat_mm=11"
	status_is 0
	[ "$(echo "$out" | jq -c '[.a, .n, .a_stderr, .n_stderr]')" = "$(echo "$stored" | jq -c '[.a, .n, .a_stderr, .n_stderr]')" ] ||
		fail "run files $(echo "$out" | jq -c '[.a, .n]') vs stored tests $(echo "$stored" | jq -c '[.a, .n]')"
	law_ok 0.003 0.01
}

# A stored test whose run file changed is refused.
test_changed_run_file_refused() {
	"$AERODAQ" thrust --throat-mm 8 --store --motor 'KNSU 44' --db "$TMP/x.db" "$TMP/f8.csv" >/dev/null 2>&1
	cp "$TMP/f8.csv" "$TMP/f8.bak"
	echo "# trailing" >>"$TMP/f8.csv"
	run_prog "$AERODAQ" burnrate --db "$TMP/x.db" test:1
	status_is 2
	error_contains "changed since the test was stored"
	mv "$TMP/f8.bak" "$TMP/f8.csv"
}

test_ric_impulse_in_openmotor() {
	if ! [ -x "$PY" ] || ! "$PY" -c 'import motorlib.motor' >/dev/null 2>&1; then
		skip "openMotor's motorlib is not importable by $PY (scripts/deps.sh openmotor)"; return
	fi
	local measured; measured=$(jq .total_impulse_ns "$TMP/thrust9.5.json")
	run_prog "$AERODAQ" burnrate --db "$DB" test:1 test:2 test:3 --ric "$TMP/om.ric" --ric-source 2 --gamma 1.133
	status_is 0
	run_prog "$PY" tests/openmotor/om_ric_sim.py --strict "$TMP/om.ric"
	status_is 0
	echo "$out" | jq -e --argjson m "$measured" '((.total_impulse_ns / $m - 1) | fabs) < 0.02
		and .field_problems == []' >/dev/null ||
		fail "openMotor $(echo "$out" | jq -c '{total_impulse_ns, alerts}') vs measured $measured"
}

run_tests
