# guest-igniter.sh - sourced by guest-acq.sh: check (5), the igniter
# sequence on comedi_test's AO subdevice, observed by reading the AO value
# back (`aerodaq devices --read 1/0`: comedi_test returns the value last
# written to the channel) from a second process (`--watch`) while
# `aerodaq fire --arm` runs.
NAME="comedi igniter test"

# One process reading the AO back every 20 ms, each line appended and
# flushed right after its reading (the order of the merged log is the
# order of events).
sampler_start() {	# $1: log
	aerodaq devices $URI --read 1/0 --watch 0.02 >> "$1" 2>> $W/sampler.err &
	SAMPLER=$!
}
sampler_stop() { kill $SAMPLER; wait $SAMPLER; }
ao_low() { awk -v v="$(ao_read)" 'BEGIN { exit !(v > -0.01 && v < 0.01) }'; }

# (a) the whole sequence: high only during the pulse, low after
ign_fire() {
	L=$W/ign-a.log; : > $L
	sampler_start $L
	printf '%s\n' "$NAME" | aerodaq fire --rig /vm/igniter.rig -o $W/ign-a.csv --arm \
		> $W/ign-a.out 2>> $L
	rc=$?
	sampler_stop
	res=$(awk -v min_high=10 -f /vm/output-check.awk $L)
	[ $rc = 0 ] || { fail "igniter: fire --arm exited $rc: $(grep -v '^ao' $L | tail -2)"; return 1; }
	case $res in ok*) ;; *) fail "igniter: ${res#bad }"; return 1 ;; esac
	ao_low || { fail "igniter: AO reads $(ao_read) V after the sequence"; return 1; }
	grep -q '^# status: complete' $W/ign-a.csv || { fail "igniter: run file not complete"; return 1; }
	# t = 0 at the pulse, the pre-trigger kept
	first_t=$(awk -F, '/^#/ {next} !h {h=1; next} {print $1; exit}' $W/ign-a.csv)
	awk -v t="$first_t" 'BEGIN { exit !(t < -0.45 && t > -0.55) }' ||
		{ fail "igniter: first row at t=$first_t, want the 0.5 s pre-trigger"; return 1; }
	echo "INFO igniter (a) fired: ${res#ok }"
}

# (b) Ctrl-C during a 3 s pulse: low at once, reported after
ign_sigint() {
	sed 's/^pulse_s = 1/pulse_s = 3/' /vm/igniter.rig > $W/ign-b.rig
	L=$W/ign-b.log; : > $L
	sampler_start $L
	( printf '%s\n' "$NAME"; sleep 8 ) | aerodaq fire --rig $W/ign-b.rig -o $W/ign-b.csv --arm \
		> $W/ign-b.out 2>> $L &
	pid=$!
	i=0; while [ $i -lt 100 ] && ! grep -q FIRING $L; do sleep 0.05; i=$((i + 1)); done
	sleep 0.6
	kill -INT $pid
	wait $pid
	rc=$?
	sampler_stop
	res=$(awk -v min_high=3 -f /vm/output-check.awk $L)
	[ $rc != 0 ] || { fail "igniter: exit 0 after Ctrl-C during the pulse"; return 1; }
	grep -q 'ABORTED while firing: Ctrl-C' $L || { fail "igniter: no abort report: $(grep -v '^ao' $L | tail -2)"; return 1; }
	case $res in ok*) ;; *) fail "igniter (Ctrl-C in the pulse): ${res#bad }"; return 1 ;; esac
	ao_low || { fail "igniter: AO reads $(ao_read) V after the abort"; return 1; }
	echo "INFO igniter (b) Ctrl-C in the pulse: ${res#ok }"
}

# (c) a key during the countdown: never high
ign_key() {
	sed 's/^countdown_s = 1/countdown_s = 3/' /vm/igniter.rig > $W/ign-c.rig
	L=$W/ign-c.log; : > $L
	sampler_start $L
	( printf '%s\n' "$NAME"; sleep 1; printf 'x'; sleep 5 ) |
		aerodaq fire --rig $W/ign-c.rig -o $W/ign-c.csv --arm > $W/ign-c.out 2>> $L
	rc=$?
	sampler_stop
	res=$(awk -v min_high=0 -f /vm/output-check.awk $L)
	[ $rc != 0 ] || { fail "igniter: exit 0 after an abort key"; return 1; }
	grep -q 'ABORTED while countdown: key pressed' $L || { fail "igniter: no key abort: $(grep -v '^ao' $L | tail -2)"; return 1; }
	case $res in ok*) ;; *) fail "igniter (key in the countdown): ${res#bad }"; return 1 ;; esac
	ao_low || { fail "igniter: AO reads $(ao_read) V after the abort"; return 1; }
	echo "INFO igniter (c) key in the countdown: ${res#ok }"
}

# (d) an error during the pulse (an overrun: small buffer, stalled
# reader): low first, then reported, non-zero exit
ign_error() {
	sed -e 's/^pulse_s = 1/pulse_s = 3/' -e 's/^rate_hz = 1000/rate_hz = 20000/' /vm/igniter.rig > $W/ign-d.rig
	L=$W/ign-d.log; : > $L
	sampler_start $L
	( printf '%s\n' "$NAME"; sleep 8 ) | aerodaq fire --rig $W/ign-d.rig -o $W/ign-d.csv --arm \
		--device "comedi:$DEV?buffer_kb=8" > $W/ign-d.out 2>> $L &
	pid=$!
	i=0; while [ $i -lt 100 ] && ! grep -q FIRING $L; do sleep 0.05; i=$((i + 1)); done
	sleep 0.2
	kill -STOP $pid; sleep 0.6; kill -CONT $pid
	wait $pid
	rc=$?
	sampler_stop
	# (the output stays high while the process is stopped: the interlock
	# and the relay's own limit are the answer to that, docs/hardware.md)
	res=$(awk -v min_high=3 -f /vm/output-check.awk $L)
	[ $rc != 0 ] || { fail "igniter: exit 0 after an overrun in the pulse"; return 1; }
	grep -q 'FAILED while firing: overrun' $L || { fail "igniter: no failure report: $(grep -v '^ao' $L | tail -2)"; return 1; }
	case $res in ok*) ;; *) fail "igniter (error in the pulse): ${res#bad }"; return 1 ;; esac
	ao_low || { fail "igniter: AO reads $(ao_read) V after the error"; return 1; }
	echo "INFO igniter (d) overrun in the pulse: ${res#ok }"
}

if ign_fire && ign_sigint && ign_key && ign_error; then
	pass "igniter: AO high only during the firing pulse; low after a Ctrl-C in the pulse, a key in the countdown and an overrun in the pulse"
fi
