#!/usr/bin/env bash
# test_arm.sh - `aerodaq fire --arm` on the simulated stand (its igniter
# output and continuity circuit: sim:stand?igniter=good|open|short): the
# whole sequence, every refusal and abort point, the arming timeout, a
# signal during the pulse, a dropped ssh link (SIGHUP) at every step, the
# output on another board ([igniter] output_device), and that without
# --arm nothing fires.
. "$(dirname "$0")/lib.sh"

RIG=$TOP/fixtures/igniter/sim-arm.rig
MOTOR=$TOP/fixtures/motors/AeroTech_F32T.eng
cd "$TOP" || exit 1

# A copy of the rig with some [igniter]/[rig] keys changed and the device
# at wall-clock speed (the abort tests need time to press a key).
rig_with() {
	local out=$TMP/$1.rig; shift
	cp "$RIG" "$out"
	for kv in "$@"; do
		local k=${kv%%=*} v=${kv#*=}
		sed -i "s|^$k = .*|$k = $v|" "$out"
	done
	echo "$out"
}
REALTIME="sim:stand?motor=$MOTOR&speed=realtime&seed=3"

test_yes_fires_and_triggers_at_the_pulse() {
	run_prog "$AERODAQ" fire --rig "$RIG" -o "$TMP/a.csv" --arm --yes
	status_is 0
	error_contains "continuity 1.163 V: good"
	error_contains "FIRING: output on for 0.5 s"
	error_contains "SAFE: pulse of"
	output_contains "status: complete (burnout"
	# pre-trigger kept (t from -0.5 s), ignition 0.3 s after the pulse (sim igniter_delay_s)
	output_contains "t = -0.5000 .."
	grep -q '^# status: complete' "$TMP/a.csv" || fail "run file not complete"
	local peak_t; peak_t=$(echo "$out" | sed -n 's/^peak: .* at t = \([0-9.]*\) s/\1/p')
	awk -v t="$peak_t" 'BEGIN { exit !(t > 0.3 && t < 2) }' || fail "peak at t=$peak_t, want after the 0.3 s igniter delay"
}

test_typed_name_fires() {
	run_prog sh -c "printf 'arm test stand\n' | '$AERODAQ' fire --rig '$RIG' -o '$TMP/b.csv' --arm"
	status_is 0
	error_contains "FIRING"
	error_contains "SAFE"
}

test_wrong_name_refuses() {
	run_prog sh -c "printf 'arm test stnad\n' | '$AERODAQ' fire --rig '$RIG' -o '$TMP/c.csv' --arm"
	status_is 1
	error_contains 'not confirmed: typed "arm test stnad"'
	case "$err" in *FIRING*) fail "fired after a wrong name";; esac
	grep -q '^# status: incomplete' "$TMP/c.csv" || fail "run file not marked incomplete"
}

test_no_input_refuses() {
	run_prog "$AERODAQ" fire --rig "$RIG" -o "$TMP/d.csv" --arm </dev/null
	status_is 1
	error_contains 'not confirmed: typed ""'
}

test_open_igniter_refuses_with_reading() {
	run_prog sh -c "printf 'arm test stand\n' | '$AERODAQ' fire --rig '$RIG' -o '$TMP/e.csv' --arm --device 'sim:stand?motor=$MOTOR&speed=max&igniter=open'"
	status_is 1
	error_contains "continuity 4.98"
	error_contains "open igniter"
	case "$err" in *FIRING*) fail "fired with an open igniter";; esac
}

test_shorted_igniter_refuses_with_reading() {
	run_prog "$AERODAQ" fire --rig "$RIG" -o "$TMP/f.csv" --arm --yes \
		--device "sim:stand?motor=$MOTOR&speed=max&igniter=short"
	status_is 1
	error_contains "continuity 0.000 V"
	error_contains "shorted firing line"
	case "$err" in *FIRING*) fail "fired with a short";; esac
}

test_yes_refused_on_hardware() {
	run_prog "$AERODAQ" fire --rig "$RIG" -o "$TMP/g.csv" --arm --yes --device comedi:/dev/comedi0
	status_is 2
	error_contains "--yes is accepted only on a simulated device"
	[ ! -e "$TMP/g.csv" ] || fail "a run file was created"
}

test_yes_needs_arm() {
	run_prog "$AERODAQ" fire --rig "$RIG" -o "$TMP/h.csv" --yes
	status_is 2
}

test_arm_needs_an_igniter_section() {
	run_prog "$AERODAQ" fire --rig "$TOP/rigs/stand-50kgf.rig" -o "$TMP/i.csv" --arm --yes
	status_is 2
	error_contains "[igniter] section"
}

test_key_aborts_the_countdown() {
	local r; r=$(rig_with key countdown_s=3)
	run_prog sh -c "(printf 'arm test stand\n'; sleep 1; printf 'x'; sleep 3) | '$AERODAQ' fire --rig '$r' -o '$TMP/j.csv' --arm --device '$REALTIME'"
	status_is 1
	error_contains "ABORTED while countdown: key pressed; output low"
	case "$err" in *FIRING*) fail "fired after the abort key";; esac
	grep -q '^# status: incomplete' "$TMP/j.csv" || fail "run file not kept as incomplete"
}

test_escape_aborts_while_typing() {
	run_prog sh -c "(printf 'arm te\033'; sleep 2) | '$AERODAQ' fire --rig '$RIG' -o '$TMP/k.csv' --arm --device '$REALTIME'"
	status_is 1
	error_contains "ABORTED while armed: key pressed"
}

test_arming_times_out() {
	local r; r=$(rig_with tmo arm_timeout_s=1)
	local t0; t0=$(date +%s.%N)
	run_prog "$AERODAQ" fire --rig "$r" -o "$TMP/l.csv" --arm --device "$REALTIME" < <(sleep 4)
	status_is 1
	error_contains "arming timed out: no confirmation within 1 s"
	awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { exit !(b - a < 3.9) }' || fail "did not stop at the timeout"
}

test_sigint_while_armed() {
	"$AERODAQ" fire --rig "$RIG" -o "$TMP/m.csv" --arm --device "$REALTIME" \
		< <(sleep 5) >"$TMP/m.out" 2>"$TMP/m.err" &
	local pid=$!
	sleep 1
	kill -INT $pid
	wait $pid
	status=$?
	err=$(cat "$TMP/m.err")
	status_is 1
	error_contains "ABORTED while armed: Ctrl-C (SIGINT); output low"
}

test_sigint_during_the_pulse_drives_low_first() {
	local r; r=$(rig_with pulse pulse_s=3 countdown_s=0.5)
	(printf 'arm test stand\n'; sleep 6) | "$AERODAQ" fire --rig "$r" -o "$TMP/n.csv" --arm \
		--device "$REALTIME" >"$TMP/n.out" 2>"$TMP/n.err" &
	local pid=$! i
	for i in $(seq 60); do grep -q FIRING "$TMP/n.err" && break; sleep 0.1; done
	sleep 0.3
	kill -INT $pid
	wait $pid
	status=$?
	err=$(cat "$TMP/n.err")
	status_is 1
	error_contains "FIRING: output on for 3 s"
	error_contains "ABORTED while firing: Ctrl-C (SIGINT); output low"
	case "$err" in *SAFE:*) fail "the pulse ran to its end despite the signal";; esac
	grep -q '^# status: incomplete' "$TMP/n.csv" || fail "run file not kept"
}

# ---- a dropped ssh link (SIGHUP) aborts like Ctrl-C at every step ------

# Runs the sequence in the background ($1: name, $2: rig), typing the
# rig's name; waits for the stderr line matching $3 (empty: none, the
# armed state's prompt after 1 s).
start_armed() {
	(printf 'arm test stand\n'; sleep 8) | "$AERODAQ" fire --rig "$2" -o "$TMP/$1.csv" --arm \
		--device "$REALTIME" >"$TMP/$1.out" 2>"$TMP/$1.err" &
	pid=$!
	local i
	for i in $(seq 60); do grep -q "$3" "$TMP/$1.err" && break; sleep 0.1; done
}
finish_armed() {	# $1: name
	wait $pid
	status=$?
	err=$(cat "$TMP/$1.err")
}

test_sighup_while_armed() {
	"$AERODAQ" fire --rig "$RIG" -o "$TMP/h1.csv" --arm --device "$REALTIME" \
		< <(sleep 5) >"$TMP/h1.out" 2>"$TMP/h1.err" &
	pid=$!
	local i
	for i in $(seq 60); do grep -q ARMED "$TMP/h1.err" && break; sleep 0.1; done
	sleep 0.3
	kill -HUP $pid
	finish_armed h1
	status_is 1
	error_contains "ABORTED while armed: SIGHUP (terminal lost); output low"
	grep -q '^# status: incomplete' "$TMP/h1.csv" || fail "run file not kept as incomplete"
}

test_sighup_in_the_countdown_never_fires() {
	local r; r=$(rig_with hcd countdown_s=3)
	start_armed h2 "$r" COUNTDOWN
	sleep 0.5
	kill -HUP $pid
	finish_armed h2
	status_is 1
	error_contains "ABORTED while countdown: SIGHUP (terminal lost); output low"
	case "$err" in *FIRING*) fail "fired after the hangup";; esac
}

test_sighup_after_the_pulse_keeps_the_data() {
	start_armed h5 "$RIG" "SAFE:"
	sleep 0.3
	kill -HUP $pid
	finish_armed h5
	status_is 0
	case "$err" in *ABORTED*) fail "aborted after the pulse";; esac
	grep -q '^# status: complete' "$TMP/h5.csv" || fail "run file: $(tail -2 "$TMP/h5.csv")"
}

# The shell's relay of SIGHUP and the SIGPIPE of the next write are the
# same lost link: one abort (output low, reported), never a cancel that
# would end the run under the sequence.
test_lost_link_in_the_pulse_aborts_once() {
	local r; r=$(rig_with hpulse pulse_s=3 countdown_s=0.5)
	start_armed h3 "$r" FIRING
	sleep 0.3
	kill -HUP $pid; kill -HUP $pid; kill -PIPE $pid
	finish_armed h3
	status_is 1
	error_contains "ABORTED while firing: SIGHUP (terminal lost); output low"
	case "$err" in *SAFE:*|*FAILED*) fail "not one abort: $(grep 'SAFE\|FAILED' "$TMP/h3.err")";; esac
	grep -q '^# reason: ABORTED while firing: SIGHUP (terminal lost); output low' "$TMP/h3.csv" ||
		fail "run file reason: $(grep '^# reason' "$TMP/h3.csv")"
}

# The real thing: the sequence on a pty (script(1)) as its session
# leader, as under `ssh -t`; killing script closes the master as a dying
# sshd does and the kernel sends SIGHUP. stderr went with the terminal:
# the run file's reason tells what happened.
test_terminal_hangup_in_the_pulse_aborts() {
	local r; r=$(rig_with htty pulse_s=3 countdown_s=0.5)
	local run=$TMP/h4.csv spid apid i
	err=
	(printf 'arm test stand\n'; sleep 10) |
		script -qfc "echo \$\$ > '$TMP/h4.pid'; exec '$AERODAQ' fire --rig '$r' -o '$run' --arm --device '$REALTIME'" \
			/dev/null >"$TMP/h4.log" 2>&1 &
	spid=$!
	for i in $(seq 80); do grep -q FIRING "$TMP/h4.log" && break; sleep 0.1; done
	grep -q FIRING "$TMP/h4.log" || { fail "never fired on the pty: $(tail -c 300 "$TMP/h4.log")"; return; }
	sleep 0.3
	apid=$(cat "$TMP/h4.pid")
	kill -KILL "$spid"
	for i in $(seq 50); do kill -0 "$apid" 2>/dev/null || break; sleep 0.1; done
	kill -0 "$apid" 2>/dev/null && { kill -KILL "$apid"; fail "still running 5 s after the hangup"; return; }
	grep -q '^# status: incomplete' "$run" || fail "run file status: $(grep '^# status' "$run")"
	grep -q '^# reason: ABORTED while firing: SIGHUP (terminal lost); output low' "$run" ||
		fail "run file reason: $(grep '^# reason' "$run")"
}

# ---- [igniter] output_device: the relay on another board -------------

# The rig with the output on a second simulated stand ([igniter] is the
# last section: the key is appended to it).
rig_with_output_device() {	# $1: name, $2: URI
	local r; r=$(rig_with "$1")
	printf 'output_device = %s\n' "$2" >> "$r"
	echo "$r"
}

test_output_device_drives_the_other_board() {
	# The same sequence as test_yes_fires_and_triggers_at_the_pulse, but
	# the relay on a second stand: the streamed stand's motor is never lit
	# (its output is not touched), so no thrust after the pulse.
	local r; r=$(rig_with_output_device od "sim:stand?igniter=good&speed=max")
	run_prog "$AERODAQ" rig check "$r"
	output_contains "igniter    dio subdevice 1 channel 0 of sim:stand?igniter=good&speed=max"
	run_prog "$AERODAQ" fire --rig "$r" -o "$TMP/od.csv" --arm --yes --duration 3
	status_is 0
	error_contains "FIRING: output on for 0.5 s"
	error_contains "SAFE: pulse of"
	output_contains "t = -0.5000 .."
	local peak; peak=$(echo "$out" | sed -n 's/^peak: \([0-9.-]*\) N.*/\1/p')
	awk -v p="$peak" 'BEGIN { exit !(p != "" && p < 5) }' ||
		fail "peak '$peak' N: the streamed stand's motor was lit by the other board's output"
	# the [rig] device's own URI is that device, not a second one: lit
	r=$(rig_with_output_device odsame "$(sed -n 's/^device = //p' "$RIG")")
	run_prog "$AERODAQ" fire --rig "$r" -o "$TMP/odsame.csv" --arm --yes --duration 3
	status_is 0
	peak=$(echo "$out" | sed -n 's/^peak: \([0-9.-]*\) N.*/\1/p')
	awk -v p="$peak" 'BEGIN { exit !(p > 20) }' || fail "peak '$peak' N with output_device = [rig] device"
}

test_output_device_refusals() {
	local r; r=$(rig_with_output_device odbad "usb:0")
	run_prog "$AERODAQ" fire --rig "$r" -o "$TMP/odbad.csv" --arm </dev/null
	status_is 2
	error_contains "[igniter] output_device = usb:0: device URI 'usb:0': unknown scheme"
	[ ! -e "$TMP/odbad.csv" ] || fail "a run file was created"
	# --yes only where every device of the sequence is simulated
	r=$(rig_with_output_device odhw "comedi:/dev/comedi9")
	run_prog "$AERODAQ" fire --rig "$r" -o "$TMP/odhw.csv" --arm --yes
	status_is 2
	error_contains "--yes is accepted only on a simulated device (sim:...); on comedi:/dev/comedi9"
	run_prog "$AERODAQ" fire --rig "$r" -o "$TMP/odhw.csv" --arm </dev/null
	status_is 2
	error_contains "[igniter] output_device = comedi:/dev/comedi9: "
	[ ! -e "$TMP/odhw.csv" ] || fail "a run file was created"
}

test_device_error_in_the_pulse_drives_low_then_reports() {
	# sim overrun_at_s: the stream fails at t = 1.4 s, inside the pulse
	# (armed at 0.2 s, 1 s countdown, 0.5 s pulse, 0.2 s chunks at speed=max)
	run_prog "$AERODAQ" fire --rig "$RIG" -o "$TMP/p.csv" --arm --yes \
		--device "sim:stand?motor=$MOTOR&speed=max&seed=3&overrun_at_s=1.4"
	status_is 1
	error_contains "FIRING: output on for 0.5 s"
	error_contains "FAILED while firing: overrun at t="
	error_contains "; output low"
	case "$err" in *"SAFE: pulse"*) fail "the pulse ended normally: no error in it";; esac
	grep -q '^# status: incomplete' "$TMP/p.csv" || fail "run file not kept as incomplete"
}

test_without_arm_the_igniter_never_fires() {
	# A good igniter and a live motor: any output_set(1) would light it
	# (sim: rising edge -> ignition after igniter_delay_s). Without --arm
	# the threshold trigger never comes and no thrust is seen.
	local r; r=$(rig_with noarm trigger=threshold)
	run_prog "$AERODAQ" fire --rig "$r" -o "$TMP/o.csv" --duration 3
	status_is 0
	output_contains "trigger: never came"
	# and only the igniter sequence calls the device's output functions
	local callers
	callers=$(grep -rl 'daq_output_set\|daq_output_configure' "$TOP"/common "$TOP"/daq "$TOP"/analysis --include='*.c' | xargs -n1 basename | sort | tr '\n' ' ')
	[ "$callers" = "cmd_fire_arm.c device.c igniter.c " ] || fail "output functions called from: $callers"
}

run_tests
