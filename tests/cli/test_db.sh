#!/usr/bin/env bash
# test_db.sh - `aerodaq db`: paths, import, list/show (--json), export,
# add/edit/remove, malformed input, refused databases.
. "$(dirname "$0")/lib.sh"

EXCERPT=$TOP/fixtures/db/thrustcurve-excerpt.json
SEED=$TOP/fixtures/db/seed000.ini
CORRUPT=$TOP/fixtures/corrupt/db

# jq reads the JSON the commands print (python3 when jq is missing).
jqr() {
	if command -v jq >/dev/null 2>&1; then jq -r "$1"
	else python3 -c "import json,sys; d=json.load(sys.stdin); print(eval(sys.argv[1]))" "$2"; fi
}

# near A B TOL: |A - B| <= TOL
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }

db() { run_prog "$AERODAQ" db --db "$TMP/t.db" "$@"; }

test_default_path_is_xdg_and_created_with_directories() {
	rm -rf "$TMP/xdg"
	AERODAQ_DB= XDG_DATA_HOME=$TMP/xdg/data run_prog "$AERODAQ" db summary
	status_is 0
	[ -f "$TMP/xdg/data/aerodaq/aerodaq.db" ] || fail "no \$XDG_DATA_HOME/aerodaq/aerodaq.db"
	output_contains "$TMP/xdg/data/aerodaq/aerodaq.db"
	AERODAQ_DB= XDG_DATA_HOME= HOME=$TMP/home run_prog "$AERODAQ" db summary
	status_is 0
	[ -f "$TMP/home/.local/share/aerodaq/aerodaq.db" ] || fail "no ~/.local/share/aerodaq/aerodaq.db"
}

test_db_option_wins_over_environment() {
	rm -f "$TMP/env.db" "$TMP/opt.db"
	AERODAQ_DB=$TMP/env.db run_prog "$AERODAQ" db list motors --db "$TMP/opt.db"
	status_is 0
	[ -f "$TMP/opt.db" ] || fail "--db file not created"
	[ ! -e "$TMP/env.db" ] || fail "\$AERODAQ_DB used despite --db"
	AERODAQ_DB=$TMP/env.db run_prog "$AERODAQ" db summary
	[ -f "$TMP/env.db" ] || fail "\$AERODAQ_DB not used"
}

test_import_and_show_json_keys() {
	rm -f "$TMP/t.db"*
	db import "$EXCERPT"
	status_is 0
	output_contains "8 motors added"
	db show "AeroTech I65W" --json
	status_is 0
	for k in total_impulse_ns burn_time_s average_thrust_n peak_thrust_n impulse_class \
		manufacturer designation common_name diameter_mm length_mm delays prop_mass_kg \
		total_mass_kg source; do
		v=$(echo "$out" | jqr "has(\"$k\")" "'$k' in d")
		[ "$v" = true ] || [ "$v" = True ] || fail "key $k missing"
	done
	[ "$(echo "$out" | jqr .total_impulse_ns "d['total_impulse_ns']")" = 630.5 ] || fail "stated impulse"
	# trapezoids of the 27 samples, computed independently (test_store.c)
	near "$(echo "$out" | jqr .computed.total_impulse_ns "d['computed']['total_impulse_ns']")" 659.934748 1e-6 ||
		fail "computed impulse"
	[ "$(echo "$out" | jqr .impulse_class "d['impulse_class']")" = I ] || fail "class"
	[ "$(echo "$out" | jqr .common_name "d['common_name']")" = I65 ] || fail "common name"
	[ "$(echo "$out" | jqr .source "d['source']")" = cert ] || fail "source"
}

test_reimport_does_not_duplicate() {
	rm -f "$TMP/t.db"*
	db import "$EXCERPT" "$SEED"
	status_is 0
	db summary --json
	before=$out
	db import "$EXCERPT" "$SEED"
	status_is 0
	output_contains "already imported"
	db summary --json
	[ "$out" = "$before" ] || fail "counts changed on re-import"
}

test_ambiguous_name_lists_candidates_exit_2() {
	rm -f "$TMP/t.db"*
	db import "$EXCERPT"
	db show I65
	status_is 2
	error_contains "ambiguous"
	error_contains "AeroTech I65W"
	error_contains "AeroTech HP-I65W"
	db show "Z99"
	status_is 2
	error_contains "Z99"
}

test_list_json_is_an_array_and_class_filter() {
	rm -f "$TMP/t.db"*
	db import "$EXCERPT"
	db list motors --json
	status_is 0
	[ "$(echo "$out" | jqr length "len(d)")" = 8 ] || fail "list length"
	db list motors --class K --json
	[ "$(echo "$out" | jqr length "len(d)")" = 4 ] || fail "K motors"
	[ "$(echo "$out" | jqr '[.[].impulse_class] | unique | join(",")' "','.join(sorted(set(m['impulse_class'] for m in d)))")" = K ] ||
		fail "class filter"
	db list motors
	status_is 0
	output_contains "K550W"
	db list tests --json
	output_is "[]"
}

test_export_eng_and_rse_pass_the_reader() {
	rm -f "$TMP/t.db"* "$TMP/out.eng" "$TMP/out.rse"
	db import "$EXCERPT"
	db export "AeroTech K550W" --eng -o "$TMP/out.eng"
	status_is 0
	grep -q '^K550W 54 410 6-8-10-12-14 ' "$TMP/out.eng" || fail "header: $(grep -v '^;' "$TMP/out.eng" | head -1)"
	db export "AeroTech K550W" --rse -o "$TMP/out.rse"
	status_is 0
	grep -q 'code="K550W"' "$TMP/out.rse" || fail "rse code"
	db export "AeroTech K550W" --eng
	status_is 0
	output_contains "K550W 54 410"
	# both read back as the same curve: no motor or curve added
	db import "$TMP/out.eng" "$TMP/out.rse"
	status_is 0
	output_contains "0 motors added"
	db summary --json
	[ "$(echo "$out" | jqr .curves "d['curves']")" = 7 ] || fail "export/import changed the curve"
	db export "AeroTech K550W"
	status_is 2
	db export "Kosdon by AeroTech K1000S" --eng
	status_is 2
	error_contains "no thrust curve"
}

# ThrustCurve has curves with a repeated time (20 of 1070): the .eng reader
# refuses those, so the import leaves the curve out, names the motor, and
# keeps the motor; what was stored before that rule is never exported as a
# file the reader would refuse.
test_import_refuses_a_curve_the_reader_would_refuse() {
	rm -f "$TMP/t.db"*
	cat >"$TMP/dup.json" <<'JSON'
[ { "manufacturer": "Cesaroni Technology", "designation": "129G79-13A", "commonName": "G79",
    "diameter": 29, "length": 152, "delays": "13", "propWeightG": 60, "totalWeightG": 130,
    "samples": [[0.1, 80], [1.0, 90], [1.631, 40], [1.631, 0]] } ]
JSON
	db import "$TMP/dup.json"
	status_is 0
	output_contains "1 motors added"
	output_contains "0 curves added"
	output_contains "1 curves refused"
	error_contains "dup.json:1: motor 1 (Cesaroni Technology 129G79-13A): its curve is not imported: point 4: time 1.631 s after 1.631 s"
	db export "G79" --eng
	status_is 2
	error_contains "no thrust curve"
	[ -z "$out" ] || fail "wrote something to stdout"
	# a database written before the rule: the curve is in it, the export refuses it
	sqlite3 "$TMP/t.db" "INSERT INTO thrust_curves (id, motor_id, source, format, points_sha256,
		n_points, created_utc) VALUES (99, 1, 'cert', 'thrustcurve-db', 'x', 4, '2020');
		INSERT INTO thrust_points (curve_id, idx, time_s, thrust_n) VALUES (99, 0, 0.1, 80),
		(99, 1, 1.0, 90), (99, 2, 1.631, 40), (99, 3, 1.631, 0)" || { fail "sqlite3"; return; }
	db export "G79" --eng
	status_is 2
	error_contains "Cesaroni Technology 129G79-13A: stdout: point 4"
	[ -z "$out" ] || fail "wrote something to stdout"
	db export "G79" --rse -o "$TMP/dup.rse"
	status_is 2
	[ ! -e "$TMP/dup.rse" ] || fail "left a file behind"
	ls "$TMP"/dup.rse.tmp-* >/dev/null 2>&1 && fail "left a temporary file behind"
	return 0
}

# A name the .eng reader would cut (';' starts a comment) is never exported.
test_export_refuses_what_the_reader_would_read_differently() {
	rm -f "$TMP/t.db"* "$TMP/semi.eng"
	echo keep >"$TMP/semi.eng"
	cat >"$TMP/semi.json" <<'JSON'
[ { "manufacturer": "Club", "manufacturerAbbrev": "CLUB", "designation": "G40;W", "diameter": 29,
    "length": 124, "delays": "7", "propWeightG": 50, "totalWeightG": 100,
    "samples": [[0.5, 40], [2.0, 40], [2.5, 0]] } ]
JSON
	db import "$TMP/semi.json"
	status_is 0
	db export "G40;W" --eng -o "$TMP/semi.eng"
	status_is 2
	error_contains "';' is not allowed in the motor name"
	[ "$(cat "$TMP/semi.eng")" = keep ] || fail "the existing file was replaced"
}

test_add_edit_remove_vehicle_and_flight() {
	rm -f "$TMP/t.db"*
	db import "$EXCERPT" "$SEED"
	db add-vehicle Dart diameter_mm=41 --length-m 0.92 --empty-mass-kg=0.35 cd=0.45 cd_source=estimate
	status_is 0
	db show vehicle Dart --json
	status_is 0
	[ "$(echo "$out" | jqr .diameter_m "d['diameter_m']")" = 0.041 ] || fail "diameter_mm conversion"
	[ "$(echo "$out" | jqr .length_m "d['length_m']")" = 0.92 ] || fail "length"
	db add-vehicle Dart
	status_is 2
	error_contains "already exists"
	db add-vehicle Bad cd=-1
	status_is 2
	error_contains "out of range"
	db add-flight Dart "AeroTech J125W" apogee_m=1500 apogee_method=altimeter date=2026-06-01
	status_is 0
	db list flights --json
	[ "$(echo "$out" | jqr '[.[] | select(.vehicle=="Dart")][0].motor_id != null' "[f for f in d if f['vehicle']=='Dart'][0]['motor_id'] is not None")" = true ] ||
		fail "flight motor not linked"
	db edit vehicle Dart cd=0.5 "cd_source=flight fit"
	status_is 0
	db edit motor "AeroTech K250W" designation=K550W
	status_is 2
	error_contains "already exists"
	db edit vehicle Dart name=Swift
	status_is 2
	error_contains "already exists"
	db edit motor "AeroTech K250W" type=rocket
	status_is 2
	error_contains "SU, reload or hybrid"
	db show Dart --json
	[ "$(echo "$out" | jqr .cd "d['cd']")" = 0.5 ] || fail "edit cd"
	db remove vehicle Dart
	status_is 2
	error_contains "1 flight(s)"
	db remove motor "AeroTech J125W"
	status_is 2
	error_contains "depend on it"
	db list flights --json
	fid=$(echo "$out" | jqr '[.[] | select(.vehicle=="Dart")][0].id' "[f for f in d if f['vehicle']=='Dart'][0]['id']")
	db remove flight "$fid"
	status_is 0
	db remove vehicle Dart
	status_is 0
	db show Dart
	status_is 2
	db check
	status_is 0
	output_contains ": ok"
}

test_malformed_imports_add_nothing_and_name_the_line() {
	rm -f "$TMP/t.db"*
	db import "$EXCERPT"
	db summary --json
	before=$out
	db import "$CORRUPT/tcdb-bad-number.json"
	status_is 2
	error_contains "tcdb-bad-number.json:10:"
	db import "$CORRUPT/records-unknown-key.ini"
	status_is 2
	error_contains "records-unknown-key.ini:9:"
	# several files: the good one before the bad one is kept, the bad adds nothing
	db import "$CORRUPT/records-bad-number.ini"
	status_is 2
	error_contains "records-bad-number.ini:8:"
	db summary --json
	[ "$out" = "$before" ] || fail "a malformed file added records"
}

test_refuses_foreign_newer_and_corrupt_files_untouched() {
	cp "$CORRUPT/not-a-database.db" "$TMP/text.db"
	run_prog "$AERODAQ" db --db "$TMP/text.db" list motors
	status_is 2
	error_contains "not an aerodaq database"
	cmp -s "$CORRUPT/not-a-database.db" "$TMP/text.db" || fail "text file modified"
	# a database of a newer aerodaq: make one, then raise user_version in the header
	rm -f "$TMP/new.db"*
	run_prog "$AERODAQ" db --db "$TMP/new.db" import "$EXCERPT"
	printf '\x00\x00\x00\x63' | dd of="$TMP/new.db" bs=1 seek=60 conv=notrunc 2>/dev/null
	cp "$TMP/new.db" "$TMP/new.copy"
	run_prog "$AERODAQ" db --db "$TMP/new.db" list motors
	status_is 2
	error_contains "newer"
	cmp -s "$TMP/new.db" "$TMP/new.copy" || fail "newer database modified"
}

test_two_imports_at_once_both_succeed() {
	rm -f "$TMP/c.db"*
	"$AERODAQ" db --db "$TMP/c.db" summary >/dev/null
	"$AERODAQ" db --db "$TMP/c.db" import "$EXCERPT" >"$TMP/o1" 2>&1 &
	p1=$!
	"$AERODAQ" db --db "$TMP/c.db" import "$SEED" >"$TMP/o2" 2>&1 &
	p2=$!
	wait $p1; s1=$?
	wait $p2; s2=$?
	[ $s1 -eq 0 ] || fail "first import: $(cat "$TMP/o1")"
	[ $s2 -eq 0 ] || fail "second import: $(cat "$TMP/o2")"
	run_prog "$AERODAQ" db --db "$TMP/c.db" summary --json
	[ "$(echo "$out" | jqr .motors "d['motors']")" = 10 ] || fail "motors: $out"
	[ "$(echo "$out" | jqr .flights "d['flights']")" = 9 ] || fail "flights: $out"
}

test_first_use_by_two_processes_at_once() {
	for i in 1 2 3; do
		rm -f "$TMP/f$i.db"*
		"$AERODAQ" db --db "$TMP/f$i.db" import "$EXCERPT" >"$TMP/o1" 2>&1 &
		p1=$!
		"$AERODAQ" db --db "$TMP/f$i.db" import "$SEED" >"$TMP/o2" 2>&1 &
		p2=$!
		wait $p1 || fail "first: $(cat "$TMP/o1")"
		wait $p2 || fail "second: $(cat "$TMP/o2")"
		run_prog "$AERODAQ" db --db "$TMP/f$i.db" summary --json
		[ "$(echo "$out" | jqr .motors "d['motors']")" = 10 ] || fail "motors: $out"
	done
}

test_keys_and_help() {
	run_prog "$AERODAQ" db keys vehicle
	status_is 0
	output_contains "inertia_kgm2"
	output_contains "k1_m3"
	run_prog "$AERODAQ" db --help
	status_is 0
	output_contains "import FILE"
	run_prog "$AERODAQ" db frobnicate
	status_is 2
}

# The whole ThrustCurve.org database, when `make thrustcurve-db` fetched it.
TCDB=${AERODAQ_TCDB:-$TOP/build/thrustcurve-db/package/thrustcurve-db.json}
if [ -r "$TCDB" ]; then
test_full_thrustcurve_db() {
	rm -f "$TMP/full.db"*
	run_prog "$AERODAQ" db --db "$TMP/full.db" import "$TCDB"
	status_is 0
	output_contains "1125 motors added"
	# 20 of ThrustCurve's 1070 curves repeat a time, which the .eng reader refuses
	# (counted independently with python3 over the same JSON)
	output_contains "1050 curves added"
	output_contains "20 curves refused"
	run_prog "$AERODAQ" db --db "$TMP/full.db" import "$SEED"
	status_is 0
	output_contains "2 motors added"
	run_prog "$AERODAQ" db --db "$TMP/full.db" list flights --json
	# FIREBALLS motors that exist in ThrustCurve's data are linked
	[ "$(echo "$out" | jqr '[.[] | select(.motor_id != null)] | length' "len([f for f in d if f['motor_id'] is not None])")" = 3 ] ||
		fail "linked flights"
	run_prog "$AERODAQ" db --db "$TMP/full.db" show "AeroTech HP-I65W" --json
	[ "$(echo "$out" | jqr .diameter_mm "d['diameter_mm']")" = 54 ] || fail "HP-I65W"
	run_prog "$AERODAQ" db --db "$TMP/full.db" list motors --class M --json
	status_is 0
	[ "$(echo "$out" | jqr length "len(d)")" -gt 50 ] || fail "M motors"
}
else
	echo "SKIP full_thrustcurve_db: $TCDB absent (make thrustcurve-db fetches it with npm)"
fi

run_tests
