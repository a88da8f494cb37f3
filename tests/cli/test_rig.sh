#!/usr/bin/env bash
# aerodaq rig: check (good and corrupt rig files: exit status, FILE:LINE on stderr) and keys.
. "$(dirname "$0")/lib.sh"

test_check_good_rig() {
	run_prog "$AERODAQ" rig check "$TOP/fixtures/rigs/full.rig"
	status_is 0
	output_contains "full.rig: ok"
	output_contains "50 kgf model-motor stand"
	output_contains "thrust       force       N"
	output_contains "pulse 0.5 s"
}

test_example_rigs_are_valid() {
	local r n=0
	for r in "$TOP"/rigs/*.rig; do
		[ -e "$r" ] || continue
		run_prog "$AERODAQ" rig check "$r"
		status_is 0
		n=$((n + 1))
	done
	[ "$n" -ge 1 ] || fail "no rigs/*.rig"
}

test_check_json() {
	run_prog "$AERODAQ" rig check --json "$TOP/fixtures/rigs/full.rig"
	status_is 0
	# exactly one JSON object with the parsed values (python as the independent parser)
	echo "$out" | python3 -c '
import json, sys
o = json.load(sys.stdin)
assert o["rate_hz"] == 5000 and o["trigger"] == "threshold", o
assert [c["name"] for c in o["channels"]] == ["thrust", "chamber", "yaw"]
assert o["channels"][1]["calibration"] == [100, 200000, -3.5]
assert o["igniter"]["pulse_s"] == 0.5 and o["balance"]["pitot_channel"] == "chamber"
' || fail "JSON does not hold the rig's values"
}

check_bad() {	# FILE LINE TEXT
	local f="$TOP/fixtures/corrupt/rig/$1"
	run_prog "$AERODAQ" rig check "$f"
	status_is 2
	if [ "$2" = 0 ]; then error_contains "$f: "; else error_contains "$f:$2: "; fi
	error_contains "$3"
	[ -z "$out" ] || fail "stdout not empty: $out"
}

test_check_corrupt_rigs() {
	check_bad unknown-key.rig 5 "unknown key 'sample_rate'"
	check_bad bad-enum.rig 5 "expected one of command, threshold, none"
	check_bad out-of-bounds.rig 4 "out of range"
	check_bad duplicate-key.rig 5 "duplicate key 'rate_hz'"
	check_bad missing-device.rig 0 "lacks the required key 'device'"
	check_bad slope-and-poly.rig 10 "not both"
	check_bad pulse-too-long.rig 11 "hard cap of 3 s"
	check_bad unknown-section.rig 9 "unknown section [camera]"
	check_bad binary.rig 3 "binary data"
}

test_check_missing_file() {
	run_prog "$AERODAQ" rig check "$TMP/nope.rig"
	status_is 2
	error_contains "nope.rig: cannot open rig file"
}

test_usage_errors() {
	run_prog "$AERODAQ" rig
	status_is 2
	error_contains "expected a subcommand"
	run_prog "$AERODAQ" rig frobnicate
	status_is 2
	error_contains "unknown subcommand 'frobnicate'"
	run_prog "$AERODAQ" rig check
	status_is 2
	run_prog "$AERODAQ" rig check a.rig b.rig
	status_is 2
}

test_keys_lists_every_section() {
	run_prog "$AERODAQ" rig keys
	status_is 0
	output_contains "[rig]"
	output_contains "[channel NAME]"
	output_contains "[igniter]"
	output_contains "[balance]"
	output_contains "pulse_s"
	output_contains "0.01 .. 3"
	run_prog "$AERODAQ" rig keys --markdown
	status_is 0
	output_contains "| \`rate_hz\` | number | *required* | 1 .. 1e+07 |"
	output_contains "| \`aref\` | choice | \`ground\` | ground, common, diff, other |"
}

test_docs_match_keys() {
	# every key row of the table is in docs/rigfile.md (the C test checks too)
	run_prog "$AERODAQ" rig keys --markdown
	local k missing=
	for k in $(echo "$out" | sed -n 's/^| `\([a-z_0-9]*\)` |.*/\1/p'); do
		grep -q "| \`$k\` |" "$TOP/docs/rigfile.md" || missing="$missing $k"
	done
	[ -z "$missing" ] || fail "docs/rigfile.md lacks:$missing"
}

test_docs_example_parses() {
	# the first ```ini block of docs/rigfile.md is a complete rig
	awk '/^```ini/{n++; on=(n==1); next} /^```/{on=0} on' "$TOP/docs/rigfile.md" > "$TMP/example.rig"
	run_prog "$AERODAQ" rig check "$TMP/example.rig"
	status_is 0
	output_contains "channel    chamber      pressure    Pa"
	output_contains "igniter    dio subdevice 2 channel 0, continuity channel 7"
}

test_help() {
	run_prog "$AERODAQ" rig --help
	status_is 0
	output_contains "aerodaq rig check RIGFILE"
}

run_tests
