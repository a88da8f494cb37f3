#!/usr/bin/env bash
# The foundation end to end: sim -> run file -> replay device -> run file
# again. The replayed recording must carry the same raw counts and values,
# which proves the per-channel metadata the writer stores is enough for the
# replay backend (docs/runfile.md, "Replay").
. "$(dirname "$0")/lib.sh"

rig_device() { sed -n 's/^device = \([^ ;]*\).*/\1/p' "$1"; }
data() { grep -v '^#' "$1" | tail -n +2; }	# rows without metadata and header
meta() { sed -n "s/^# $2: //p" "$1" | tail -1; }

record() {
	run_prog "$AERODAQ" fire --rig "$TOP/rigs/stand-50kgf.rig" \
		--device "$(rig_device "$TOP/rigs/stand-50kgf.rig")&speed=max" -o "$TMP/sim.csv" -q --force
	status_is 0
}

test_replay_reproduces_recording() {
	record
	sed 's/^trigger = command.*/trigger = none/' "$TOP/rigs/stand-50kgf.rig" > "$TMP/replay.rig"
	run_prog "$AERODAQ" fire --rig "$TMP/replay.rig" \
		--device "replay:$TMP/sim.csv?speed=max" -o "$TMP/replayed.csv" -q
	status_is 0
	[ "$(meta "$TMP/replayed.csv" backend)" = replay ] || fail "backend $(meta "$TMP/replayed.csv" backend)"
	[ "$(meta "$TMP/replayed.csv" rate_hz)" = "$(meta "$TMP/sim.csv" rate_hz)" ] || fail "rate_hz"
	for k in maxdata range_min range_max conversion_coef calibration; do
		[ "$(meta "$TMP/replayed.csv" channel.thrust.$k)" = "$(meta "$TMP/sim.csv" channel.thrust.$k)" ] ||
			fail "channel.thrust.$k differs"
	done
	local a b
	a=$(data "$TMP/sim.csv" | cut -d, -f2- | md5sum)
	b=$(data "$TMP/replayed.csv" | cut -d, -f2- | md5sum)
	[ "$a" = "$b" ] || fail "replayed values and raw counts differ from the recording"
	[ "$(data "$TMP/replayed.csv" | wc -l)" = "$(data "$TMP/sim.csv" | wc -l)" ] || fail "row count"
}

test_replay_realtime_paces() {
	record
	sed 's/^trigger = command.*/trigger = none/' "$TOP/rigs/stand-50kgf.rig" > "$TMP/replay.rig"
	local t0 t1
	t0=$(date +%s.%N)
	run_prog "$AERODAQ" fire --rig "$TMP/replay.rig" --duration 0.5 \
		--device "replay:$TMP/sim.csv" -o "$TMP/rt.csv" -q
	t1=$(date +%s.%N)
	status_is 0
	awk -v a="$t0" -v b="$t1" 'BEGIN { exit !(b - a >= 0.45) }' || fail "0.5 s of real-time replay took under 0.45 s"
}

test_replay_of_foreign_file_refused() {
	run_prog "$AERODAQ" fire --rig "$TOP/rigs/stand-50kgf.rig" \
		--device "replay:$TOP/fixtures/foreign/time_s-thrust_n.csv" -o "$TMP/x.csv" -q
	status_is 2
	error_contains "not an aerodaq run file"
}

test_unknown_scheme() {
	run_prog "$AERODAQ" fire --rig "$TOP/rigs/stand-50kgf.rig" --device "usb:0" -o "$TMP/y.csv" -q
	status_is 2
	error_contains "unknown scheme (known: replay:, sim:, comedi:)"
}

run_tests
