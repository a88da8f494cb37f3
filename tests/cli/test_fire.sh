#!/usr/bin/env bash
# test_fire.sh - `aerodaq fire` on the simulated stand: both example rigs
# at speed=max (complete run file, metadata, row count), Ctrl-C (one keeps
# the data, two cancel), a lost ssh link (the pty's SIGHUP, SIGPIPE: kept
# as after one Ctrl-C), SIGKILL (the reader reads every row flushed),
# the threshold trigger, and the refusals (bad rig, bad device, options).
. "$(dirname "$0")/lib.sh"

cd "$TOP" || exit 1	# the rigs name their motor files relative to the tree

rig_device() { sed -n 's/^device = //p' "$1"; }

# value of a "# key: value" line
meta() { sed -n "s/^# $2: //p" "$1" | head -1; }
data_rows() { grep -v '^#' "$1" | tail -n +2 | grep -c .; }

# Last time the .eng curve is at or above frac of its peak (linear
# interpolation between its points): the burnout the stop rule sees.
eng_burnout() {
	awk -v frac="$2" -v floor="$3" '
		/^;/ { next } !h { h = 1; next }
		NF == 2 { n++; t[n] = $1; f[n] = $2; if ($2 > pk) pk = $2 }
		END { lvl = frac * pk; if (lvl < floor) lvl = floor; tp = 0; fp = 0; last = 0
		      for (i = 1; i <= n; i++) {
			if (fp >= lvl && f[i] < lvl) last = tp + (fp - lvl) / (fp - f[i]) * (t[i] - tp)
			tp = t[i]; fp = f[i] }
		      print last }' "$1"
}

test_fire_50kgf_complete_run_file() {
	local run=$TMP/g80.csv
	run_prog "$AERODAQ" fire --rig rigs/stand-50kgf.rig --device "$(rig_device rigs/stand-50kgf.rig)&speed=max" -o "$run" -q
	status_is 0
	output_contains "run file: $run"
	output_contains "status: complete (burnout"
	[ "$(meta "$run" status)" = complete ] || fail "status $(meta "$run" status)"
	[ "$(meta "$run" rig_name)" = "50 kgf model-motor stand (simulated)" ] || fail "rig_name"
	[ "$(meta "$run" rate_hz)" = 5000 ] || fail "rate_hz $(meta "$run" rate_hz)"
	[ "$(meta "$run" trigger)" = command ] || fail "trigger"
	[ "$(meta "$run" pretrigger_scans)" = 5000 ] || fail "pretrigger_scans"
	[ "$(meta "$run" backend)" = sim ] || fail "backend"
	[ "$(meta "$run" channel.thrust.calibration)" = "0 98.0665" ] || fail "calibration: $(meta "$run" channel.thrust.calibration)"
	grep -q '^time_s,thrust_n,thrust_raw,pc_pa,pc_raw$' "$run" || fail "header"
	local rows; rows=$(data_rows "$run")
	[ "$rows" = "$(meta "$run" scans)" ] || fail "rows $rows vs scans $(meta "$run" scans)"
	# 1 s pre-trigger + igniter delay 0.3 s + burnout of the G80 curve + tail 1 s
	local want
	want=$(awk -v b="$(eng_burnout fixtures/motors/AeroTech_G80T.eng 0.05 5)" 'BEGIN { printf "%d", (1 + 0.3 + b + 1) * 5000 }')
	[ $((rows - want)) -le 100 ] && [ $((want - rows)) -le 100 ] || fail "rows $rows, want $want +- 100 (20 ms)"
	# first row at -1 s exactly
	[ "$(grep -v '^#' "$run" | sed -n 2p | cut -d, -f1)" = "-1.00000" ] || fail "first time"
}

test_fire_2000lbf_three_channels() {
	local run=$TMP/m1297.csv
	run_prog "$AERODAQ" fire --rig rigs/stand-2000lbf.rig --device "$(rig_device rigs/stand-2000lbf.rig)&speed=max" -o "$run" --note "test M1297W" -q
	status_is 0
	[ "$(meta "$run" status)" = complete ] || fail "status"
	[ "$(meta "$run" rate_hz)" = 10000 ] || fail "rate_hz"
	[ "$(meta "$run" notes)" = "test M1297W" ] || fail "notes"
	[ "$(meta "$run" channel.case.unit)" = degC ] || fail "case unit"
	grep -q '^time_s,thrust_n,thrust_raw,pc_pa,pc_raw,case_degc,case_raw$' "$run" || fail "header"
	local rows want
	rows=$(data_rows "$run")
	want=$(awk -v b="$(eng_burnout fixtures/motors/AeroTech_M1297W.eng 0.05 50)" 'BEGIN { printf "%d", (1 + 0.3 + b + 1) * 10000 }')
	[ $((rows - want)) -le 200 ] && [ $((want - rows)) -le 200 ] || fail "rows $rows, want $want +- 200"
	# peak near the motor's 2049 N (ringing adds an overshoot at ignition)
	local peak; peak=$(echo "$out" | sed -n 's/^peak: \([0-9.]*\) N.*/\1/p')
	awk -v p="$peak" 'BEGIN { exit !(p > 1923 && p < 1923 * 1.3) }' || fail "peak $peak"
}

test_fire_refuses_to_overwrite() {
	local run=$TMP/exists.csv
	echo keep > "$run"
	run_prog "$AERODAQ" fire --rig rigs/stand-50kgf.rig --device "$(rig_device rigs/stand-50kgf.rig)&speed=max" -o "$run" -q
	status_is 2
	error_contains "--force"
	[ "$(cat "$run")" = keep ] || fail "file changed"
	run_prog "$AERODAQ" fire --rig rigs/stand-50kgf.rig --device "$(rig_device rigs/stand-50kgf.rig)&speed=max" -o "$run" -q --force
	status_is 0
}

# Realtime: the rig as it is (speed=realtime), like a real fire.
start_realtime() {
	"$AERODAQ" fire --rig rigs/stand-50kgf.rig -o "$1" -q >"$TMP/bg.out" 2>"$TMP/bg.err" &
	pid=$!
}

test_sigint_keeps_the_data() {
	local run=$TMP/int.csv pid
	start_realtime "$run"
	sleep 1.6
	kill -INT "$pid"
	wait "$pid"; status=$?
	status_is 0
	[ "$(meta "$run" status)" = complete ] || fail "status $(meta "$run" status)"
	meta "$run" reason | grep -q "stopped by the user" || fail "reason $(meta "$run" reason)"
	# the first Ctrl-C records the rig's tail (1 s) and stops: about 1.6 + 1 s of data
	local rows; rows=$(data_rows "$run")
	[ "$rows" -ge 11000 ] && [ "$rows" -le 16000 ] && [ "$rows" = "$(meta "$run" scans)" ] || fail "rows $rows"
}

test_second_sigint_cancels() {
	local run=$TMP/cancel.csv pid
	start_realtime "$run"
	sleep 1.6
	kill -INT "$pid"
	sleep 0.3	# inside the 1 s tail the first Ctrl-C records
	kill -INT "$pid"
	wait "$pid"; status=$?
	status_is 1
	[ "$(meta "$run" status)" = incomplete ] || fail "status $(meta "$run" status)"
	[ "$(meta "$run" reason)" = cancelled ] || fail "reason $(meta "$run" reason)"
	grep -q cancelled "$TMP/bg.err" || fail "no cancel message"
}

# A dropped ssh link keeps the data as the first Ctrl-C does. The
# terminal's hangup: aerodaq runs on a pty (script(1)) as its session
# leader, as under `ssh -t`; killing script closes the pty's master as a
# dying sshd does, and the kernel sends SIGHUP.
test_terminal_hangup_keeps_the_data() {
	err=
	local run=$TMP/hup.csv spid apid i
	sleep 8 | script -qfc "echo \$\$ > '$TMP/hup.pid'; exec '$AERODAQ' fire --rig rigs/stand-50kgf.rig -o '$run'" \
		/dev/null >"$TMP/hup.log" 2>&1 &
	spid=$!
	sleep 1.6
	apid=$(cat "$TMP/hup.pid")
	kill -KILL "$spid"
	for i in $(seq 60); do kill -0 "$apid" 2>/dev/null || break; sleep 0.1; done
	kill -0 "$apid" 2>/dev/null && { kill -KILL "$apid"; fail "still running 6 s after the hangup"; return; }
	[ "$(meta "$run" status)" = complete ] || fail "status '$(meta "$run" status)' (killed by SIGHUP?)"
	meta "$run" reason | grep -q "stopped by the user" || fail "reason $(meta "$run" reason)"
	# as after one Ctrl-C: the rig's 1 s tail recorded after the hangup
	local rows; rows=$(data_rows "$run")
	[ "$rows" -ge 11000 ] && [ "$rows" -le 16000 ] && [ "$rows" = "$(meta "$run" scans)" ] || fail "rows $rows"
}

# The shell's relay of SIGHUP and the SIGPIPE of a later write are the
# same lost link: one clean stop, never the second Ctrl-C's cancel.
test_lost_link_signals_stop_once() {
	err=
	local run=$TMP/hup2.csv pid
	start_realtime "$run"
	sleep 1.6
	kill -HUP "$pid"; kill -HUP "$pid"; kill -PIPE "$pid"
	wait "$pid"; status=$?
	err=$(cat "$TMP/bg.err")
	status_is 0
	[ "$(meta "$run" status)" = complete ] || fail "status $(meta "$run" status), reason $(meta "$run" reason)"
	meta "$run" reason | grep -q "stopped by the user" || fail "reason $(meta "$run" reason)"
}

# Over ssh without a terminal the lost link is the closed pipe of
# stderr: the next log line raises SIGPIPE, which stops cleanly.
test_closed_stderr_pipe_keeps_the_data() {
	err=
	local run=$TMP/pipe.csv t0 rc
	t0=$(date +%s)
	"$AERODAQ" fire --rig rigs/stand-50kgf.rig -o "$run" 2>&1 >/dev/null | head -n 2 >/dev/null
	rc=${PIPESTATUS[0]}
	[ "$rc" = 0 ] || fail "exit status $rc after the pipe closed (141: killed by SIGPIPE)"
	[ "$(meta "$run" status)" = complete ] || fail "status '$(meta "$run" status)'"
	meta "$run" reason | grep -q "stopped by the user" || fail "reason $(meta "$run" reason)"
	[ $(($(date +%s) - t0)) -le 8 ] || fail "ran on for $(($(date +%s) - t0)) s after the pipe closed"
}

test_sigkill_leaves_a_readable_file() {
	local run=$TMP/kill.csv pid
	start_realtime "$run"
	sleep 2.6	# past the trigger at 1 s and one fsync after it
	kill -KILL "$pid"
	wait "$pid" 2>/dev/null
	[ -s "$run" ] || { fail "empty file"; return; }
	grep -q '^# status' "$run" && fail "a killed run has no trailer"
	local lines; lines=$(grep -v '^#' "$run" | tail -n +2 | grep -c ',.*,.*,.*,')
	[ "$lines" -ge 5000 ] || fail "only $lines rows"
	# read it back through the run-file reader (replay backend)
	cat > "$TMP/replay.rig" <<-EOF
	[rig]
	name = replay of a killed run
	device = replay:$run?speed=max
	rate_hz = 5000
	trigger = none
	pretrigger_s = 0
	[channel thrust]
	quantity = force
	unit = N
	cal_slope = 98.0665
	EOF
	run_prog "$AERODAQ" fire --rig "$TMP/replay.rig" -o "$TMP/replayed.csv" -q
	status_is 0
	error_contains "interrupted"
	# every complete row comes back (a torn last line is dropped)
	local got; got=$(data_rows "$TMP/replayed.csv")
	[ "$got" -ge $((lines - 1)) ] && [ "$got" -le "$lines" ] || fail "replayed $got of $lines rows"
}

test_threshold_trigger() {
	cat > "$TMP/thr.rig" <<-EOF
	[rig]
	name = lit by another system
	device = sim:stand?motor=fixtures/motors/AeroTech_G80T.eng&fire_at_s=2&igniter_delay_s=0&noise_v=0.001&speed=max
	rate_hz = 5000
	pretrigger_s = 0.5
	trigger = threshold
	trigger_threshold = 20
	tail_s = 0.5
	[channel thrust]
	quantity = force
	unit = N
	cal_slope = 98.0665
	EOF
	run_prog "$AERODAQ" fire --rig "$TMP/thr.rig" -o "$TMP/thr.csv" -q
	status_is 0
	local run=$TMP/thr.csv
	[ "$(meta "$run" trigger)" = threshold ] || fail "trigger"
	[ "$(meta "$run" pretrigger_scans)" = 2500 ] || fail "pretrigger_scans $(meta "$run" pretrigger_scans)"
	# row 2501 is t = 0, at or above 20 N; the one before is below
	local r0 r1
	r0=$(grep -v '^#' "$run" | sed -n 2501p)
	r1=$(grep -v '^#' "$run" | sed -n 2502p)
	[ "${r1%%,*}" = "0.00000" ] || fail "t=0 row is '$r1'"
	awk -F, -v a="$r0" -v b="$r1" 'BEGIN { split(a, x, ","); split(b, y, ","); exit !(x[2] < 20 && y[2] >= 20) }' ||
		fail "threshold rows '$r0' / '$r1'"
	# the sim lit it at 2.0 s: the trigger scan is just after scan 10000
	local ts; ts=$(meta "$run" trigger_scan)
	# (the G80 reaches 20 N 3 ms after ignition; the stand's 120 Hz response lags a little)
	[ "$ts" -gt 10010 ] && [ "$ts" -lt 10040 ] || fail "trigger_scan $ts"
}

test_duration_option() {
	run_prog "$AERODAQ" fire --rig rigs/stand-50kgf.rig --device "$(rig_device rigs/stand-50kgf.rig)&speed=max" -o "$TMP/dur.csv" -q --duration 1.5
	status_is 0
	output_contains "maximum duration 1.5 s"
	# 1.5 s from the start, the trigger at 1 s: all 7500 scans, 5000 before t = 0
	[ "$(data_rows "$TMP/dur.csv")" = 7500 ] || fail "rows $(data_rows "$TMP/dur.csv")"
}

test_bad_rig_names_file_and_line() {
	run_prog "$AERODAQ" fire --rig fixtures/corrupt/stand/unknown_key.rig -o "$TMP/x.csv"
	status_is 2
	error_contains "unknown_key.rig:6"
	error_contains "trigger_treshold"
	[ -e "$TMP/x.csv" ] && fail "run file created"
	run_prog "$AERODAQ" fire --rig "$TMP/no-such.rig" -o "$TMP/x.csv"
	status_is 2
	error_contains "no-such.rig"
}

test_bad_device_names_the_key() {
	run_prog "$AERODAQ" fire --rig fixtures/corrupt/stand/bad_device_option.rig -o "$TMP/x.csv"
	status_is 2
	error_contains "[rig] device"
	error_contains "fn_hz"
	run_prog "$AERODAQ" fire --rig rigs/stand-50kgf.rig --device "sim:stand?motor=$TMP/none.eng" -o "$TMP/x.csv"
	status_is 2
	error_contains "--device"
	error_contains "none.eng"
	run_prog "$AERODAQ" fire --rig rigs/stand-50kgf.rig --device "nosuch:thing" -o "$TMP/x.csv"
	status_is 2
	error_contains "nosuch"
	[ -e "$TMP/x.csv" ] && fail "run file created"
	# a channel the device does not have names the channel
	sed 's/^channel = 1 .*/channel = 9/' rigs/stand-50kgf.rig > "$TMP/badch.rig"
	run_prog "$AERODAQ" fire --rig "$TMP/badch.rig" --device "$(rig_device rigs/stand-50kgf.rig)&speed=max" -o "$TMP/x.csv"
	status_is 2
	error_contains "channel 'pc'"
}

test_usage_errors() {
	run_prog "$AERODAQ" fire -o "$TMP/x.csv"
	status_is 2
	error_contains "--rig"
	run_prog "$AERODAQ" fire --rig rigs/stand-50kgf.rig
	status_is 2
	run_prog "$AERODAQ" fire --rig rigs/stand-50kgf.rig -o "$TMP/x.csv" --duration abc
	status_is 2
	run_prog "$AERODAQ" fire --help
	status_is 0
	output_contains "Usage: aerodaq fire"
}

run_tests
