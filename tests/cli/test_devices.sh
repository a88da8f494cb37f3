#!/usr/bin/env bash
# test_devices.sh - `aerodaq devices` without hardware: the refusals a
# user meets before a board works (no such node, not a comedi node,
# permission, bad URI options, bad --read), and the shape of the output.
# The board description itself is checked against the real comedi_test
# driver under qemu (make check-comedi).
. "$(dirname "$0")/lib.sh"

test_missing_node_is_named() {
	run_prog "$AERODAQ" devices comedi:/dev/comedi97
	status_is 1
	error_contains "/dev/comedi97: no such device"
	error_contains "comedi_config"
}

test_not_a_comedi_node() {
	# /dev/null is a character device that answers no comedi ioctl.
	run_prog "$AERODAQ" devices comedi:/dev/null
	status_is 1
	error_contains "/dev/null"
	run_prog "$AERODAQ" devices comedi:$TMP
	status_is 1
	error_contains "not a comedi device node"
}

test_permission_names_the_iocard_group() {
	# Needs root to make the node and to drop to nobody; CI runs as root.
	[ "$(id -u)" = 0 ] && command -v setpriv >/dev/null || { fail "needs root and setpriv"; return; }
	mkdir -m 755 "$TMP/dev"
	mknod -m 600 "$TMP/dev/comedi0" c 98 0
	cp "$AERODAQ" "$TMP/dev/aerodaq" && chmod 755 "$TMP" "$TMP/dev/aerodaq"
	run_prog setpriv --reuid=65534 --regid=65534 --clear-groups "$TMP/dev/aerodaq" devices "comedi:$TMP/dev/comedi0"
	status_is 1
	error_contains "permission denied"
	error_contains "iocard group"
}

test_unknown_uri_option() {
	run_prog "$AERODAQ" devices "comedi:/dev/comedi0?bufer_kb=4"
	status_is 2
	error_contains "bufer_kb"
}

test_bad_buffer_kb() {
	run_prog "$AERODAQ" devices "comedi:/dev/null?buffer_kb=0" --read 0/0
	status_is 2
	error_contains "buffer_kb"
	run_prog "$AERODAQ" devices "comedi:/dev/null?buffer_kb=4k" --read 0/0
	status_is 2
	error_contains "buffer_kb"
}

test_empty_path() {
	run_prog "$AERODAQ" devices "comedi:"
	status_is 2
	error_contains "expected a device node"
}

test_bad_read_spec() {
	run_prog "$AERODAQ" devices comedi:/dev/comedi0 --read 0
	status_is 2
	error_contains "SUBDEVICE/CHANNEL"
	run_prog "$AERODAQ" devices comedi:/dev/comedi0 --read 0/x
	status_is 2
	run_prog "$AERODAQ" devices --read 0/1
	status_is 2
	error_contains "need a URI"
}

test_bad_read_bench_spec() {
	run_prog "$AERODAQ" devices comedi:/dev/comedi0 --read-bench 8,0,1
	status_is 2
	error_contains "CHANNELS,RATE_HZ,SECONDS"
}

test_two_uris_is_usage() {
	run_prog "$AERODAQ" devices comedi:/dev/comedi0 comedi:/dev/comedi1
	status_is 2
}

test_list_without_boards() {
	# No /dev/comedi* on a machine without boards: the list says how to get one.
	if ls /dev/comedi* >/dev/null 2>&1; then return; fi
	run_prog "$AERODAQ" devices
	status_is 0
	output_contains "no comedi devices"
	output_contains "sim:stand"
	run_prog "$AERODAQ" devices --json
	status_is 0
	echo "$out" | jq -e '.devices | length == 0' >/dev/null || fail "JSON: $out"
}

test_sim_stand_is_described() {
	run_prog "$AERODAQ" devices sim:stand
	status_is 0
	output_contains "board: sim stand"
	output_contains "channel 3: maxdata 65535, range -10..10 V, linear conversion"
	run_prog "$AERODAQ" devices sim:stand --json
	status_is 0
	echo "$out" | jq -e '.backend == "sim" and (.channels | length) == 4' >/dev/null || fail "JSON: $out"
}

test_read_single_on_the_sim_continuity_circuit() {
	# docs/sim.md: 5 V, 3.3 kOhm pull-up; 1 kOhm + 1 Ohm igniter || 1 MOhm ADC
	# good: 5 * 1000.0 / 4301.0 = 1.1625 V; open: 5 * 1e6 / 1003300 = 4.9836 V
	run_prog "$AERODAQ" devices "sim:stand?igniter=good" --read 0/2
	status_is 0
	awk -v v="$out" 'BEGIN { exit !(v > 1.1615 && v < 1.1635) }' || fail "good igniter reads $out"
	run_prog "$AERODAQ" devices "sim:stand?igniter=open" --read 0/2 --json
	status_is 0
	echo "$out" | jq -e '.value > 4.9826 and .value < 4.9846' >/dev/null || fail "open igniter: $out"
	run_prog "$AERODAQ" devices sim:stand --read 0/9
	[ "$status" -ne 0 ] || fail "channel 9 read on the sim"
	error_contains "channel 9"
}

test_watch_repeats_until_sigterm() {
	timeout -s TERM 1 "$AERODAQ" devices "sim:stand?igniter=short" --read 0/2 --watch 0.05 >"$TMP/w.out" 2>"$TMP/w.err"
	# a shorted line reads 0 V: within one LSB (20 V / 65535) of it
	local n; n=$(awk '$1 + 0 > -0.00031 && $1 + 0 < 0.00031 && /^-?[0-9]+\.[0-9]+$/' "$TMP/w.out" | wc -l)
	[ "$n" -ge 5 ] || fail "$n readings in 1 s at 0.05 s: $(head -3 "$TMP/w.out")"
	[ "$n" = "$(wc -l < "$TMP/w.out")" ] || fail "other lines: $(head -5 "$TMP/w.out")"
	run_prog "$AERODAQ" devices sim:stand --watch 0.1
	status_is 2
	error_contains "--watch goes with --read"
}

test_help() {
	run_prog "$AERODAQ" devices --help
	status_is 0
	output_contains "aerodaq devices [URI] [--json]"
}

run_tests
