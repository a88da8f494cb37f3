#!/usr/bin/env bash
# test_db_store.sh - `aerodaq thrust RUN --store --motor NAME` and
# `aerodaq damping RUN --store --vehicle NAME` write their results, with
# provenance, into the database.
. "$(dirname "$0")/lib.sh"

EXCERPT=$TOP/fixtures/db/thrustcurve-excerpt.json

jqr() {
	if command -v jq >/dev/null 2>&1; then jq -r "$1"
	else python3 -c "import json,sys; d=json.load(sys.stdin); print(eval(sys.argv[1]))" "$2"; fi
}
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }

# A static test as a foreign CSV: 50 N from 0.1 s to 2.0 s with 0.1 s
# ramps, 1 kHz, zero before and after.
static_csv() {
	echo "time_s,thrust_n"
	awk 'BEGIN { for (i = -500; i <= 3000; i++) { t = i / 1000.0; f = 0
		if (t > 0 && t < 0.1) f = 500 * t; else if (t >= 0.1 && t <= 2.0) f = 50
		else if (t > 2.0 && t < 2.1) f = 50 - 500 * (t - 2.0)
		printf "%.3f,%.4f\n", t, f } }'
}

test_thrust_store_creates_a_measured_motor() {
	static_csv >"$TMP/f50.csv"
	rm -f "$TMP/s.db"*
	run_prog "$AERODAQ" thrust "$TMP/f50.csv" --json
	status_is 0
	want=$(echo "$out" | jqr .total_impulse_ns "d['total_impulse_ns']")
	wavg=$(echo "$out" | jqr .average_thrust_n "d['average_thrust_n']")
	run_prog "$AERODAQ" thrust "$TMP/f50.csv" --store --motor "Club F50" --db "$TMP/s.db" \
		--delay 6 --prop-mass 0.05
	status_is 0
	output_contains "stored"
	output_contains "static test #1"
	run_prog "$AERODAQ" db --db "$TMP/s.db" list tests --json
	status_is 0
	[ "$(echo "$out" | jqr length "len(d)")" = 1 ] || fail "tests: $out"
	near "$(echo "$out" | jqr '.[0].total_impulse_ns' "d[0]['total_impulse_ns']")" "$want" 1e-9 ||
		fail "stored impulse"
	near "$(echo "$out" | jqr '.[0].average_thrust_n' "d[0]['average_thrust_n']")" "$wavg" 1e-9 ||
		fail "stored average"
	# closed form: 0.5*0.1*50 + 1.9*50 + 0.5*0.1*50 = 100 N s
	near "$(echo "$out" | jqr '.[0].total_impulse_ns' "d[0]['total_impulse_ns']")" 100 0.01 ||
		fail "impulse not 100 N s"
	sha=$(sha256sum "$TMP/f50.csv" | cut -d' ' -f1)
	[ "$(echo "$out" | jqr '.[0].run_sha256' "d[0]['run_sha256']")" = "$sha" ] || fail "run SHA-256"
	[ "$(echo "$out" | jqr '.[0].run_file' "d[0]['run_file']")" = "$TMP/f50.csv" ] || fail "run path"
	case "$(echo "$out" | jqr '.[0].command' "d[0]['command']")" in
	*"aerodaq thrust $TMP/f50.csv --store --motor 'Club F50' --db $TMP/s.db --delay 6"*) ;;
	*) fail "command line not stored";;
	esac
	# 100 N s is a G (80 to 160]; window average 99.9875 / 2.09 = 47.84 N
	[ "$(echo "$out" | jqr '.[0].designation' "d[0]['designation']")" = G48-6 ] || fail "designation"
	[ "$(echo "$out" | jqr '.[0].impulse_class' "d[0]['impulse_class']")" = G ] || fail "class"
	run_prog "$AERODAQ" db --db "$TMP/s.db" show "Club F50" --json
	status_is 0
	[ "$(echo "$out" | jqr .source "d['source']")" = measured ] || fail "source"
	[ "$(echo "$out" | jqr .values_from "d['values_from']")" = curve ] || fail "values_from"
	near "$(echo "$out" | jqr .total_impulse_ns "d['total_impulse_ns']")" 100 0.5 || fail "curve impulse"
	# a second test of the same motor: a second curve, one motor
	run_prog "$AERODAQ" thrust "$TMP/f50.csv" --store --motor "Club F50" --db "$TMP/s.db" --filter lowpass:100
	status_is 0
	run_prog "$AERODAQ" db --db "$TMP/s.db" summary --json
	[ "$(echo "$out" | jqr .motors "d['motors']")" = 1 ] || fail "motors: $out"
	[ "$(echo "$out" | jqr .static_tests "d['static_tests']")" = 2 ] || fail "tests: $out"
}

test_thrust_store_ambiguous_or_incomplete_stores_nothing() {
	static_csv >"$TMP/f50.csv"
	rm -f "$TMP/a.db"*
	"$AERODAQ" db --db "$TMP/a.db" import "$EXCERPT" >/dev/null
	run_prog "$AERODAQ" thrust "$TMP/f50.csv" --store --motor I65 --db "$TMP/a.db"
	status_is 2
	error_contains "ambiguous"
	[ -z "$out" ] || fail "printed results despite the failed store"
	run_prog "$AERODAQ" db --db "$TMP/a.db" list tests --json
	output_is "[]"
	run_prog "$AERODAQ" thrust "$TMP/f50.csv" --store --db "$TMP/a.db"
	status_is 2
	error_contains "--motor"
	run_prog "$AERODAQ" thrust "$TMP/f50.csv" --motor X
	status_is 2
	# stored under a certified motor: a curve beside the certified one
	run_prog "$AERODAQ" thrust "$TMP/f50.csv" --store --motor "AeroTech I65W" --db "$TMP/a.db" --json
	status_is 0
	run_prog "$AERODAQ" db --db "$TMP/a.db" show "AeroTech I65W" --json
	[ "$(echo "$out" | jqr .curves "d['curves']")" = 2 ] || fail "curves"
	[ "$(echo "$out" | jqr .source "d['source']")" = cert ] || fail "source changed"
}

# The DTV-1 balance fixture (tests/cli/test_damping.sh checks its numbers).
DTV1=$TOP/fixtures/balance/dtv1-deg.csv

test_damping_store_writes_run_and_vehicle() {
	rm -f "$TMP/b.db"*
	"$AERODAQ" db --db "$TMP/b.db" add-vehicle DTV-1 diameter_m=0.0241 >/dev/null
	run_prog "$AERODAQ" damping --inertia 9.1e-4 --airspeed 15 --rho 1.225 --json "$DTV1"
	status_is 0
	echo "$out" >"$TMP/d.json"
	run_prog "$AERODAQ" damping --inertia 9.1e-4 --airspeed 15 --rho 1.225 "$DTV1" \
		--store --vehicle DTV-1 --db "$TMP/b.db"
	status_is 0
	output_contains "stored as balance run #1 of DTV-1"
	run_prog "$AERODAQ" db --db "$TMP/b.db" show vehicle DTV-1 --json
	status_is 0
	echo "$out" >"$TMP/v.json"
	for k in k1_m3 k2_m4 inertia_kgm2; do
		a=$(jqr ".summary.$k" "d['summary']['$k']" <"$TMP/d.json")
		b=$(jqr ".$k" "d['$k']" <"$TMP/v.json")
		near "$a" "$b" 1e-12 || fail "vehicle $k $b, damping says $a"
	done
	for k in damping_ratio natural_frequency_hz c1_nm_per_rad c2_nms_per_rad airspeed_mps rho_kg_m3; do
		a=$(jqr ".summary.$k" "d['summary']['$k']" <"$TMP/d.json")
		b=$(jqr ".balance_runs[0].$k" "d['balance_runs'][0]['$k']" <"$TMP/v.json")
		near "$a" "$b" 1e-12 || fail "run $k $b, damping says $a"
	done
	[ "$(jqr .balance_runs[0].run_sha256 "d['balance_runs'][0]['run_sha256']" <"$TMP/v.json")" = \
		"$(sha256sum "$DTV1" | cut -d' ' -f1)" ] || fail "run SHA-256"
	case "$(jqr .stability_source "d['stability_source']" <"$TMP/v.json")" in
	"balance run #1"*) ;; *) fail "stability_source";; esac
	[ "$(jqr .diameter_m "d['diameter_m']" <"$TMP/v.json")" = 0.0241 ] || fail "vehicle diameter lost"
	# an unknown vehicle name is created; --vehicle without --store is refused
	run_prog "$AERODAQ" damping --inertia 9.1e-4 --airspeed 15 --rho 1.225 --json "$DTV1" \
		--store --vehicle "New Model" --db "$TMP/b.db"
	status_is 0
	run_prog "$AERODAQ" db --db "$TMP/b.db" list balance --json
	[ "$(echo "$out" | jqr length "len(d)")" = 2 ] || fail "balance runs"
	run_prog "$AERODAQ" damping --inertia 9.1e-4 "$DTV1" --vehicle X
	status_is 2
}

run_tests
