#!/usr/bin/env bash
# test_burnrate.sh - `aerodaq burnrate` on openMotor's firings: the law of
# KNSU recovered from fixtures/openmotor/ (four throats, gauge pressure),
# the ambient handling checked tighter than the issue's 0.02 on n (a gauge
# pressure taken for absolute moves n by 0.007), the sources' refusals,
# the outputs' rules (no overwrite, never an input, quoted plot); where
# openMotor is importable, a second propellant simulated afresh by
# openMotor itself (tests/openmotor/om_fire.py) and the .ric aerodaq writes
# simulated by openMotor to the measured impulse.
. "$(dirname "$0")/lib.sh"

cd "$TOP" || exit 1

PY=${AERODAQ_OM_PYTHON:-/usr/bin/python3}
export QT_QPA_PLATFORM=offscreen
FX=fixtures/openmotor
KNSU_A=1.0073115141607291e-4
KNSU_N=0.319
M='&grain=bates:44,18,72,2&prop_mass_kg=0.32816322877162113&exit_mm=22'
SOURCES=("$FX/knsu_t08_gauge.csv?throat_mm=8$M" "$FX/knsu_t09_gauge.csv?throat_mm=9$M"
	"$FX/knsu_t10_gauge.csv?throat_mm=10$M" "$FX/knsu_t11_gauge.csv?throat_mm=11$M")
have_om() { [ -x "$PY" ] && "$PY" -c 'import motorlib.motor' >/dev/null 2>&1; }

# law_ok A N TOL_N TOL_R: the JSON in $out has n within TOL_N of N, r at its
# mid pressure within TOL_R (relative) of the law's, a within 3 % there, and
# the truth within two of the stated standard errors of n and of a.
law_ok() {
	echo "$out" | jq -e --argjson a "$1" --argjson n "$2" --argjson tn "$3" --argjson tr "$4" '
		(.n - $n | fabs) <= $tn
		and ((.burn_rate_mid_mps / ($a * pow(.pressure_mid_pa; $n)) - 1) | fabs) <= $tr
		and ((.a * pow(.pressure_mid_pa; $n)) / ($a * pow(.pressure_mid_pa; $n)) - 1 | fabs) <= 0.03
		and (.n - $n | fabs) <= 2 * .n_stderr and (.a - $a | fabs) <= 2 * .a_stderr' >/dev/null ||
		fail "law: $(echo "$out" | jq -c '{a, a_stderr, n, n_stderr, burn_rate_mid_mps, pressure_mid_pa}') vs a $1, n $2"
}

test_fixtures_law_and_json() {
	run_prog "$AERODAQ" burnrate --json --pressure-column chamber_pa --ambient-pa 101325 "${SOURCES[@]}"
	status_is 0
	law_ok $KNSU_A $KNSU_N 0.003 0.01
	echo "$out" | jq -e '.units == "r in m/s, P in Pa" and (.pressure_range_pa | length) == 2
		and .pressure_range_pa[0] > 2.4e6 and .pressure_range_pa[1] < 7.6e6
		and (.density_kg_m3 - 1800 | fabs) < 1e-9 and (.tests | length) == 4
		and ([.tests[] | .points > 800 and (.cstar_mps / 918.8774681198789 - 1 | fabs) < 0.003
			and .single_point.pressure_pa > 2e6 and .single_point.burn_rate_mps > 0.01] | all)
		and (.tests[0].source | startswith("fixtures/openmotor/knsu_t08_gauge.csv?throat_mm=8&"))
		and .ric == null and .propellant == null' >/dev/null ||
		fail "json: $(echo "$out" | jq -c '{units, pressure_range_pa, density_kg_m3, t: .tests[0]}')"
}

# A gauge trace read as absolute (no ambient added): n moves by ~0.007, beyond 0.003.
test_gauge_taken_for_absolute_is_caught() {
	run_prog "$AERODAQ" burnrate --json --pressure-column chamber_pa --pressure-reference absolute "${SOURCES[@]}"
	status_is 0
	echo "$out" | jq -e --argjson n $KNSU_N '(.n - $n | fabs) > 0.005' >/dev/null ||
		fail "the mix-up went unseen: n $(echo "$out" | jq .n)"
}

# The summary: the law, the units the GUI shows, one block per firing.
test_summary() {
	run_prog "$AERODAQ" burnrate --pressure-column chamber_pa --ambient-pa 101325 "${SOURCES[@]:0:2}"
	status_is 0
	output_contains "burn-rate law r = a P^n (r in m/s, P absolute in Pa): 2 firings"
	output_contains "in/(s psi^n) (openMotor's GUI)"
	output_contains "single point"
	output_contains "density         1800 kg/m^3 (propellant mass / grain volume)"
}

test_sources_refused() {
	local f="$FX/knsu_t09_gauge.csv"
	run_prog "$AERODAQ" burnrate --pressure-column chamber_pa "$f?throat=9$M"
	status_is 2; error_contains "unknown key 'throat'"
	run_prog "$AERODAQ" burnrate --pressure-column chamber_pa "$f?throat_mm=0$M"
	status_is 2; error_contains "throat_mm: expected a number in [0.1, 500], got '0'"
	run_prog "$AERODAQ" burnrate --pressure-column chamber_pa "$f?throat_mm=9&grain=bates:44,18"
	status_is 2; error_contains "grain: expected bates:OD_MM"
	run_prog "$AERODAQ" burnrate --pressure-column chamber_pa "$f?prop_mass_kg=0.33&grain=bates:44,18,72,2"
	status_is 2; error_contains "the burn rate needs the throat diameter"
	run_prog "$AERODAQ" burnrate "$f?throat_mm=9$M"
	status_is 2; error_contains "no chamber channel"
	run_prog "$AERODAQ" burnrate --pressure-column pc_pa "$f?throat_mm=9$M"
	status_is 2; error_contains "no pressure column 'pc_pa' (columns: time_s, thrust_n, chamber_pa)"
	run_prog "$AERODAQ" burnrate --pressure-column chamber_pa "$TMP/absent.csv?throat_mm=9$M"
	status_is 2; error_contains "absent.csv"
	run_prog "$AERODAQ" burnrate test:x
	status_is 2; error_contains "expected test:ID"
	run_prog "$AERODAQ" burnrate --db "$TMP/empty.db" test:7
	status_is 2; error_contains "no static test #7"
	# one firing: all its points at one pressure range, a fit nonetheless (n from its progressivity)
	run_prog "$AERODAQ" burnrate --json --pressure-column chamber_pa --ambient-pa 101325 "$f?throat_mm=9$M"
	status_is 0
}

test_outputs_never_overwrite_or_clobber_inputs() {
	cp "$FX/knsu_t09_gauge.csv" "$TMP/in.csv"
	echo keep >"$TMP/k.ric"
	run_prog "$AERODAQ" burnrate --pressure-column chamber_pa --ric "$TMP/k.ric" "${SOURCES[@]:0:2}"
	status_is 2; error_contains "k.ric: exists: not replaced (--force replaces it)"
	[ "$(cat "$TMP/k.ric")" = keep ] || fail "k.ric was changed"
	run_prog "$AERODAQ" burnrate --pressure-column chamber_pa --ric "$TMP/in.csv" --force \
		"$TMP/in.csv?throat_mm=9$M" "${SOURCES[0]}"
	status_is 2; error_contains "is the input"
	cmp -s "$TMP/in.csv" "$FX/knsu_t09_gauge.csv" || fail "the input was changed"
	run_prog "$AERODAQ" burnrate --pressure-column chamber_pa --ric "$TMP/n.ric" --ric-source 3 "${SOURCES[@]:0:2}"
	status_is 2; error_contains "--ric-source 3: there are 2 sources"
	[ ! -e "$TMP/n.ric" ] || fail "n.ric was written"
	run_prog "$AERODAQ" burnrate --pressure-column chamber_pa --ric "$TMP/k.ric" --force "${SOURCES[@]:0:2}"
	status_is 0
	grep -q '^version: !!python/tuple$' "$TMP/k.ric" || fail "no version tuple in k.ric"
	! ls "$TMP"/.k.ric.*.tmp >/dev/null 2>&1 || fail "a temporary file was left"
	# never written through a symlink: refused, and with --force the link itself replaced
	echo precious >"$TMP/victim"
	ln -sf "$TMP/victim" "$TMP/l.ric"
	run_prog "$AERODAQ" burnrate --pressure-column chamber_pa --ric "$TMP/l.ric" "${SOURCES[@]:0:2}"
	status_is 2; error_contains "l.ric: is a symbolic link: not written through"
	run_prog "$AERODAQ" burnrate --pressure-column chamber_pa --ric "$TMP/l.ric" --force "${SOURCES[@]:0:2}"
	status_is 0
	[ "$(cat "$TMP/victim")" = precious ] || fail "written through the symlink"
	[ -f "$TMP/l.ric" ] && [ ! -L "$TMP/l.ric" ] || fail "l.ric is not a file of its own"
}

# A file name with a quote reaches the plot script only inside a quoted string.
test_plot_quotes_names() {
	cp "$FX/knsu_t09_gauge.csv" "$TMP/it's.csv"
	cp "$FX/knsu_t11_gauge.csv" "$TMP/q.csv"
	run_prog "$AERODAQ" burnrate --pressure-column chamber_pa --plot "$TMP/law.txt" \
		"$TMP/it's.csv?throat_mm=9$M" "$TMP/q.csv?throat_mm=11$M"
	if ! command -v gnuplot >/dev/null; then
		status_is 1
	else
		status_is 0
		[ -s "$TMP/law.txt" ] || fail "no plot"
	fi
	grep -q "title 'it''s.csv, throat 9 mm'" "$TMP/law.gp" || fail "the name is not quoted: $(grep title "$TMP/law.gp" | head -2)"
	grep -q "set logscale xy" "$TMP/law.gp" || fail "not log axes"
}

test_propellant_stored_once_unless_forced() {
	local db="$TMP/p.db"
	run_prog "$AERODAQ" burnrate --json --db "$db" --propellant 'KNSU fixture' --pressure-column chamber_pa \
		--ambient-pa 101325 "${SOURCES[@]}"
	status_is 0
	echo "$out" | jq -e '.propellant.name == "KNSU fixture" and .propellant.id == 1' >/dev/null ||
		fail "propellant: $(echo "$out" | jq -c .propellant)"
	run_prog "$AERODAQ" burnrate --db "$db" --propellant 'knsu FIXTURE' --pressure-column chamber_pa \
		--ambient-pa 101325 "${SOURCES[@]}"
	status_is 2; error_contains "propellant 'knsu FIXTURE' exists (#1); --force replaces it"
	run_prog "$AERODAQ" burnrate --db "$db" --propellant 'KNSU fixture' --force --pressure-column chamber_pa \
		--ambient-pa 101325 "${SOURCES[@]:1}"
	status_is 0; output_contains "stored          propellant 'KNSU fixture' #"
	run_prog "$AERODAQ" burnrate --db "$db" --propellant "x'; drop" --pressure-column chamber_pa "${SOURCES[@]}"
	status_is 2; error_contains "use letters, digits"
}

# openMotor simulates the .ric aerodaq writes (--strict: every field taken)
# to within 2 % of the impulse measured on the firing whose nozzle it has.
test_ric_simulated_by_openmotor() {
	if ! have_om; then skip "openMotor's motorlib is not importable by $PY (scripts/deps.sh openmotor)"; return; fi
	run_prog "$AERODAQ" burnrate --json --pressure-column chamber_pa --ambient-pa 101325 --ric "$TMP/f.ric" \
		--ric-source 2 --gamma 1.133 --molar-mass-g-mol 41.98 --propellant 'Nakka - KNSU' "${SOURCES[@]}" --db "$TMP/r.db"
	status_is 0
	local measured; measured=$(echo "$out" | jq '.tests[1].total_impulse_ns')
	run_prog "$PY" tests/openmotor/om_ric_sim.py --strict "$TMP/f.ric"
	status_is 0
	echo "$out" | jq -e --argjson m "$measured" '((.total_impulse_ns / $m - 1) | fabs) < 0.02
		and .field_problems == [] and .propellant_mass_kg > 0.328 and .propellant_mass_kg < 0.3282' >/dev/null ||
		fail "openMotor: $(echo "$out" | jq -c '{total_impulse_ns, field_problems, alerts}') vs measured $measured"
	# without --gamma: the nozzle efficiency takes up the difference
	run_prog "$AERODAQ" burnrate --json --pressure-column chamber_pa --ambient-pa 101325 --ric "$TMP/g.ric" \
		"${SOURCES[@]}"
	status_is 0
	measured=$(echo "$out" | jq '.tests[0].total_impulse_ns')
	run_prog "$PY" tests/openmotor/om_ric_sim.py --strict "$TMP/g.ric"
	status_is 0
	echo "$out" | jq -e --argjson m "$measured" '((.total_impulse_ns / $m - 1) | fabs) < 0.02' >/dev/null ||
		fail "openMotor (gamma 1.2): $(echo "$out" | jq .total_impulse_ns) vs measured $measured"
}

# A second propellant, fired afresh by openMotor through three throats
# (RCS White Lightning of openMotor's presets: n = 0.45), gauge, with noise.
test_fresh_openmotor_firings_second_propellant() {
	if ! have_om; then skip "openMotor's motorlib is not importable by $PY (scripts/deps.sh openmotor)"; return; fi
	local a=5.710516747228669e-06 n=0.45 d src=() mass
	for d in 7 8 9; do
		run_prog "$PY" tests/openmotor/om_fire.py -o "$TMP/wl$d.csv" --rate-hz 1000 --a $a --n $n \
			--density 1820.230130676801 --t 2339 --m 27.125 --k 1.243 --grain bates:44,18,72,2 \
			--throat-mm $d --exit-mm 22 --pressure gauge --noise-thrust-n 1 --noise-pressure-pa 10000 --seed $d
		status_is 0
		mass=$(echo "$out" | jq .propellant_mass_kg)
		src+=("$TMP/wl$d.csv?throat_mm=$d&prop_mass_kg=$mass&grain=bates:44,18,72,2")
	done
	run_prog "$AERODAQ" burnrate --json --pressure-column chamber_pa --ambient-pa 101325 "${src[@]}"
	status_is 0
	law_ok $a $n 0.003 0.01
}

run_tests
