#!/usr/bin/env bash
# test_arm.sh - `aerodaq fire --arm` on the simulated stand (its igniter
# output and continuity circuit: sim:stand?igniter=good|open|short): the
# whole sequence, every refusal and abort point, the arming timeout, a
# signal during the pulse, and that without --arm nothing fires.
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
