# guest-igniter.sh - sourced by guest-acq.sh: the igniter sequence of
# `aerodaq fire --arm`, observed from a second process that reads the
# output line back every 20 ms while the sequence runs, on two lines:
#   igniter      AO channel 0 of comedi_test (igniter.rig), read back by
#                `aerodaq devices --read 1/0 --watch` (comedi_test
#                returns the value last written to the channel);
#   igniter-dio  data line 3 of the emulated PC parallel port at 0x378
#                (comedi_parport on /dev/comedi1, the rig's [igniter]
#                output_device; igniter-dio.rig), read back by portpeek:
#                inb() of the port's registers, neither comedi nor aerodaq
#                in the path.
# Each runs: (a) fired, (b) Ctrl-C in the pulse, (c) a key in the
# countdown, (d) an overrun in the pulse, (e) SIGHUP (a dropped ssh link)
# in the pulse.

# The line under test: IG (check name), IG_RIG, IG_TYPE (the rig's name,
# typed to confirm), IG_WATCH (the sampler), line_read (one reading).
ign_use_ao() {
	IG=igniter IG_RIG=/vm/igniter.rig IG_TYPE="comedi igniter test" IG_LINE="AO 0"
	IG_WATCH="aerodaq devices $URI --read 1/0 --watch 0.02"
}
ign_use_dio() {
	IG=igniter-dio IG_RIG=/vm/igniter-dio.rig IG_TYPE="comedi parport igniter test"
	IG_LINE="parport data line 3"
	IG_WATCH="portpeek $PARPORT_BASE 3 0.02"
}
line_read() {
	if [ $IG = igniter ]; then aerodaq devices $URI --read 1/0 2>/dev/null
	else portpeek $PARPORT_BASE 3; fi
}
line_low() {
	r=$(line_read)
	case $r in
	"dio 0") return 0 ;;
	dio*) return 1 ;;
	esac
	awk -v v="$r" 'BEGIN { exit !(v > -0.01 && v < 0.01) }'
}

# One process reading the line back every 20 ms, each line appended and
# flushed right after its reading (the order of the merged log is the
# order of events).
sampler_start() {	# $1: log
	$IG_WATCH >> "$1" 2>> $W/sampler.err &
	SAMPLER=$!
}
sampler_stop() { kill $SAMPLER; wait $SAMPLER; }

# An armed run in the background ($1: step letter, $2: what stdin does
# after the rig's name is typed, a shell snippet; then fire's extra
# options); returns with $pid, the log in $L. The keys come through a
# fifo, not a pipe: the shell's wait for a pipeline would wait for its
# feeder's sleeps too.
arm_start() {
	step=$1 keys=$2; shift 2
	step_t0=$(now)
	L=$W/$IG-$step.log; : > $L
	sampler_start $L
	rm -f $W/keys; mkfifo $W/keys
	aerodaq fire --rig $W/$IG-$step.rig -o $W/$IG-$step.csv --arm "$@" \
		< $W/keys > $W/$IG-$step.out 2>> $L &
	pid=$!
	( printf '%s\n' "$IG_TYPE"; eval "$keys" ) > $W/keys &
	FEEDER=$!
}
arm_wait() { wait $pid; rc=$?; kill $FEEDER 2>/dev/null; sampler_stop; }
wait_firing() {
	i=0; while [ $i -lt 100 ] && ! grep -q FIRING $L; do sleep 0.05; i=$((i + 1)); done
}
# The line low now, and the merged log: high only during the pulse
# (output-check.awk).
line_check() {	# $1: min_high, $2: what
	line_low || { fail "$IG: $IG_LINE reads $(line_read) after $2"; return 1; }
	res=$(awk -v min_high=$1 -f /vm/output-check.awk $L)
	case $res in ok*) ;; *) fail "$IG ($2): ${res#bad }"; return 1 ;; esac
	echo "INFO $IG ($step) $2 [$(since $step_t0) s]: ${res#ok }"
}
rig_variant() {	# $1: step, then sed expressions
	step=$1; shift
	sed "$@" $IG_RIG > $W/$IG-$step.rig
}

# (a) the whole sequence: high only during the pulse, low after
ign_fire() {
	rig_variant a -e ''
	arm_start a true
	arm_wait
	[ $rc = 0 ] || { fail "$IG: fire --arm exited $rc: $(grep -v '^dio\|^[-0-9]' $L | tail -2)"; return 1; }
	[ "$(trailer $W/$IG-a.csv status)" = complete ] || { fail "$IG: run file not complete"; return 1; }
	# t = 0 at the pulse, the pre-trigger kept
	first_t=$(awk -F, '/^#/ {next} !h {h=1; next} {print $1; exit}' $W/$IG-a.csv)
	awk -v t="$first_t" 'BEGIN { exit !(t < -0.45 && t > -0.55) }' ||
		{ fail "$IG: first row at t=$first_t, want the 0.5 s pre-trigger"; return 1; }
	line_check 10 fired
}

# A signal during a 3 s pulse: low at once, reported after.
ign_signal() {	# $1: step, $2: signal, $3: the abort report
	rig_variant $1 -e 's/^pulse_s = 1/pulse_s = 3/'
	arm_start $1 "sleep 8"
	wait_firing
	sleep 0.6
	kill -$2 $pid
	arm_wait
	line_check 3 "SIG$2 in the pulse" || return 1
	[ $rc != 0 ] || { fail "$IG: exit 0 after SIG$2 during the pulse"; return 1; }
	grep -q "$3" $L || { fail "$IG: no '$3': $(grep -v '^dio\|^[-0-9]' $L | tail -2)"; return 1; }
}

# (c) a key during the countdown: never high
ign_key() {
	rig_variant c -e 's/^countdown_s = 1/countdown_s = 3/'
	arm_start c "sleep 1; printf x; sleep 5"
	arm_wait
	[ $rc != 0 ] || { fail "$IG: exit 0 after an abort key"; return 1; }
	grep -q 'ABORTED while countdown: key pressed' $L ||
		{ fail "$IG: no key abort: $(grep -v '^dio\|^[-0-9]' $L | tail -2)"; return 1; }
	line_check 0 "a key in the countdown"
}

# (d) an error during the pulse (an overrun: small buffer, stalled
# reader): low first, then reported, non-zero exit
ign_error() {
	rig_variant d -e 's/^pulse_s = 1/pulse_s = 3/' -e 's/^rate_hz = 1000/rate_hz = 20000/'
	arm_start d "sleep 8" --device "comedi:$DEV?buffer_kb=16"
	wait_firing
	sleep 0.2
	kill -STOP $pid; sleep 1.2; kill -CONT $pid
	arm_wait
	# (the output stays high while the process is stopped: the interlock
	# and the relay's own limit are the answer to that, docs/hardware.md)
	[ $rc != 0 ] || { fail "$IG: exit 0 after an overrun in the pulse"; return 1; }
	grep -q 'FAILED while firing: overrun' $L ||
		{ fail "$IG: no failure report: $(grep -v '^dio\|^[-0-9]' $L | tail -2)"; return 1; }
	line_check 3 "an overrun in the pulse"
}

ign_all() {
	ign_fire && ign_signal b INT 'ABORTED while firing: Ctrl-C (SIGINT)' && ign_key && ign_error &&
		ign_signal e HUP 'ABORTED while firing: SIGHUP (terminal lost); output low'
}

ign_use_ao
t0=$(now)
if ign_all; then
	pass "igniter: AO high only during the firing pulse; low after a Ctrl-C in the pulse, a key in the countdown, an overrun in the pulse and a SIGHUP in the pulse ($(since $t0) s)"
fi
ign_use_dio
t0=$(now)
if [ -z "$PARPORT_OK" ]; then
	fail "igniter-dio: not run (comedi_parport not attached)"
elif ign_all; then
	pass "igniter-dio: parport data line 3 (comedi_parport DIO, [igniter] output_device), read by inb(), high only during the firing pulse; low after a Ctrl-C, a key in the countdown, an overrun and a SIGHUP ($(since $t0) s)"
fi
