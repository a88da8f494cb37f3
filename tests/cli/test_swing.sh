#!/usr/bin/env bash
# test_swing.sh - `aerodaq swing`: the simulated balance recorded through
# the acquisition library (angle, pitot, temperature; releases found),
# foreign files converted (--from), a lost ssh link, and the refusals.
. "$(dirname "$0")/lib.sh"

RIG=$TOP/rigs/balance.rig
DEV='sim:balance?airspeed_mps=15&releases=3&seed=3&speed=max'

test_records_the_sim_balance() {
	run_prog "$AERODAQ" swing --rig "$RIG" -d "$DEV" -D 32 -q -o "$TMP/run.csv"
	status_is 0
	output_contains "status: complete"
	output_contains "rows: 6400 at 200 Hz"
	# rest 1 s, then ramp 0.5 + hold 1.5 s: the first release at t = 3 s
	output_contains "releases: 3 t=3.0"
	output_contains "from -10.00 deg"
	head -40 "$TMP/run.csv" | grep -q '^# channel.pitot.quantity: pressure' || fail "no pitot channel metadata"
	grep -q '^time_s,angle_deg,angle_raw,pitot_pa,pitot_raw,temperature_degc,temperature_raw' "$TMP/run.csv" ||
		fail "columns: $(grep -m1 '^time_s' "$TMP/run.csv")"
	# the pitot reads 1/2 rho V^2 = 137.8 Pa (rho = 101325 / (287.05287 * 288.15))
	awk -F, '!/^#/ && NR > 100 && $1 == "10.0000" { if ($4 < 137 || $4 > 138.6) exit 1 }' "$TMP/run.csv" ||
		fail "pitot reading off"
}

test_live_display_when_not_quiet() {
	# real time (5 s of wall clock): the status readings see the hold and the release at 3 s
	run_prog "$AERODAQ" swing --rig "$RIG" -d 'sim:balance?airspeed_mps=15&releases=1&seed=3' -D 5 \
		-o "$TMP/live.csv"
	status_is 0
	error_contains "angle"
	echo "$err" | grep -Eq 'airspeed +1(4\.[6-9]|5\.[0-4])[0-9]* m/s' || fail "live airspeed not ~15 m/s"
	error_contains "(release)"
}

# A dropped ssh link (SIGHUP, then the shell's relay and a SIGPIPE) stops
# the recording as one Ctrl-C does: the data kept, complete, exit 0.
test_lost_link_keeps_the_data() {
	"$AERODAQ" swing --rig "$RIG" -d 'sim:balance?airspeed_mps=15&releases=1&seed=3' -D 30 -q \
		-o "$TMP/hup.csv" >"$TMP/hup.out" 2>"$TMP/hup.err" &
	local pid=$! i
	for i in $(seq 50); do [ -e "$TMP/hup.csv" ] && break; sleep 0.1; done
	sleep 1
	kill -HUP $pid; kill -HUP $pid; kill -PIPE $pid
	wait $pid; status=$?
	err=$(cat "$TMP/hup.err"); out=$(cat "$TMP/hup.out")
	status_is 0
	output_contains "status: complete (stopped by the user"
	grep -q '^# status: complete' "$TMP/hup.csv" || fail "run file: $(tail -2 "$TMP/hup.csv")"
}

test_refuses_to_overwrite() {
	: > "$TMP/exists.csv"
	run_prog "$AERODAQ" swing --rig "$RIG" -d "$DEV" -D 1 -q -o "$TMP/exists.csv"
	status_is 1
	error_contains "exists.csv"
}

test_from_foreign_csv_needs_no_options() {
	run_prog "$AERODAQ" swing --from "$TOP/fixtures/balance/dtv1-deg.csv" -o "$TMP/imp.csv"
	status_is 0
	output_contains "rows: 6000 at 200 Hz"
	output_contains "releases: 3"
	head -1 "$TMP/imp.csv" | grep -q '^# aerodaq-run: 1' || fail "not a run file"
	run_prog "$AERODAQ" damping --inertia 9.1e-4 --json "$TMP/imp.csv"
	status_is 0
	z=$(echo "$out" | jq '.summary.damping_ratio')
	awk -v z="$z" 'BEGIN { exit !(z > 0.0680 && z < 0.0685) }' || fail "zeta $z, want 0.0683"
}

test_from_headerless_needs_units() {
	run_prog "$AERODAQ" swing --from "$TOP/fixtures/balance/dtv1-ms-rad.tsv" -o "$TMP/h.csv"
	status_is 2
	error_contains "unit"
	run_prog "$AERODAQ" swing --from "$TOP/fixtures/balance/dtv1-ms-rad.tsv" --angle-unit rad \
		--time-unit ms --time-column 1 --angle-column 2 -o "$TMP/h.csv"
	status_is 0
	output_contains "releases: 2"
}

test_refusals() {
	run_prog "$AERODAQ" swing -o "$TMP/x.csv"
	status_is 2
	error_contains "--rig"
	run_prog "$AERODAQ" swing --rig "$RIG"
	status_is 2
	error_contains "-o RUN"
	run_prog "$AERODAQ" swing --rig "$TOP/fixtures/corrupt/balance/no-angle.rig" -o "$TMP/y.csv"
	status_is 2
	error_contains "no angle channel"
	run_prog "$AERODAQ" swing --from "$TOP/fixtures/balance/dtv1-deg.csv" --angle-unit grad -o "$TMP/z.csv"
	status_is 2
	error_contains "deg or rad"
	run_prog "$AERODAQ" swing --rig "$RIG" -d 'sim:balance?inertia_kgm2=0&speed=max' -q -o "$TMP/w.csv"
	status_is 2
	error_contains "inertia_kgm2"
}

run_tests
