# guest-acq.sh - sourced by guest-tests.sh: checks (1) counted, (2)
# continuous + SIGINT and SIGHUP, (3) overrun, (5) igniter, all through
# `aerodaq fire`.

# A run file is readable: a header, rows of the header's field count, and
# contiguous times. Prints the row count.
rows_of() { awk -F, '/^#/ {next} !h {h=NF; next} NF != h {bad=1} {n++} END {if (bad || !h) print -1; else print n}' "$1"; }
# A trailer value (the last lines: busybox grep reads 1 MB/s under TCG).
trailer() { tail -n 8 "$1" | grep "^# $2:" | head -1 | sed "s/^# $2: *//"; }
# Waits (at most 10 s) for a run file to appear: it is created after the
# signal handlers are in place (a signal before them kills, as it should
# before anything is recorded; a slow sanitizer build starts in seconds).
wait_file() { i=0; while [ $i -lt 200 ] && [ ! -e "$1" ]; do sleep 0.05; i=$((i + 1)); done; }

# ---- (1) a counted multi-channel acquisition ----------------------------
check_counted() {
	aerodaq fire --rig /vm/waves.rig -o $W/waves.csv -q > $W/c.out 2> $W/c.err
	rc=$?
	if [ $rc != 0 ]; then fail "counted: aerodaq fire exited $rc: $(head -3 $W/c.err)"; return; fi
	grep -q '^# rate_hz: 1000$' $W/waves.csv || { fail "counted: rate_hz metadata: $(grep rate_hz $W/waves.csv)"; return; }
	# the board, and the conversion that keeps raw recoverable: comedi_test
	# has no calibration, so the range's linear one, 20 V / 65535 per count
	for m in '# backend: comedi' '# board: comedi_test' '# channel.saw.maxdata: 65535' \
		'# channel.saw.conv_source: linear' '# channel.square.range_min: -10' \
		'# channel.saw.conversion_coef: -10 0.000305180437933'; do
		grep -q "^$m" $W/waves.csv || { fail "counted: no '$m' line: $(grep "^# channel.saw.conv\|^# board" $W/waves.csv)"; return; }
	done
	res=$(awk -v amp_uv=$AMP_UV -v period_us=$PERIOD_US -v rate_hz=1000 -v rows=2000 \
		-f /vm/wave-check.awk $W/waves.csv)
	# A rate the driver adjusts (its timer has 1 us steps: 3000 Hz is
	# 333333 ns -> 333000 ns = 3003.003 Hz) is reported and recorded.
	sed -e 's/^rate_hz = 1000$/rate_hz = 3000/' -e 's/^max_duration_s = 2$/max_duration_s = 1.5/' \
		/vm/waves.rig > $W/adj.rig
	aerodaq fire --rig $W/adj.rig -o $W/adj.csv -q > $W/adj.out 2> $W/adj.err ||
		{ fail "counted: 3000 Hz run exited $?: $(head -2 $W/adj.err)"; return; }
	grep -q 'adjusted the scan rate from 3000 Hz to 3003.003003 Hz' $W/adj.err ||
		{ fail "counted: adjusted rate not reported: $(cat $W/adj.err)"; return; }
	grep -q '^# rate_hz: 3003.003003' $W/adj.csv && grep -q '^# requested_rate_hz: 3000$' $W/adj.csv ||
		{ fail "counted: adjusted rate not recorded: $(grep 'rate_hz' $W/adj.csv)"; return; }
	case $res in
	ok*) pass "counted: 3 channels, 2 s at 1 kHz (TRIG_COUNT): ${res#ok }; 3000 Hz adjusted to 3003.003 Hz, reported and recorded" ;;
	*) fail "counted: ${res#bad }" ;;
	esac
}

# ---- (2) a continuous acquisition stopped by SIGINT keeps its data -------
check_continuous() {
	aerodaq fire --rig /vm/waves.rig --duration 60 -o $W/cont.csv -q > $W/s.out 2> $W/s.err &
	pid=$!
	wait_file $W/cont.csv
	sleep 2
	kill -INT $pid
	wait $pid
	rc=$?
	n=$(rows_of $W/cont.csv)
	st=$(trailer $W/cont.csv status)
	if [ $rc != 0 ]; then fail "continuous: exit $rc after one SIGINT: $(head -3 $W/s.err)"; return; fi
	case $st in complete*) ;; *) fail "continuous: status '$st'"; return ;; esac
	case $(trailer $W/cont.csv reason) in "stopped by the user"*) ;;
	*) fail "continuous: reason '$(trailer $W/cont.csv reason)', want 'stopped by the user'"; return ;; esac
	if [ "$n" -lt 1000 ] || [ "$n" -gt 4000 ]; then fail "continuous: $n rows after ~2 s at 1 kHz"; return; fi
	# the same waveforms, nothing lost in the middle (rows = what was read)
	res=$(awk -v amp_uv=$AMP_UV -v period_us=$PERIOD_US -v rate_hz=1000 -v rows=$n \
		-f /vm/wave-check.awk $W/cont.csv)
	case $res in ok*) ;; *) fail "continuous: ${res#bad }"; return ;; esac
	# A dropped ssh link (SIGHUP) keeps the data as the first Ctrl-C does.
	aerodaq fire --rig /vm/waves.rig --duration 60 -o $W/hup.csv -q > $W/h.out 2> $W/h.err &
	pid=$!
	wait_file $W/hup.csv
	sleep 1
	kill -HUP $pid
	wait $pid
	rc=$?
	nh=$(rows_of $W/hup.csv)
	[ $rc = 0 ] || { fail "continuous: exit $rc after SIGHUP: $(head -3 $W/h.err)"; return; }
	case $(trailer $W/hup.csv status)/$(trailer $W/hup.csv reason) in
	complete/stopped\ by\ the\ user*) ;;
	*) fail "continuous: after SIGHUP status '$(trailer $W/hup.csv status)', reason '$(trailer $W/hup.csv reason)'"; return ;;
	esac
	resh=$(awk -v amp_uv=$AMP_UV -v period_us=$PERIOD_US -v rate_hz=1000 -v rows=$nh \
		-f /vm/wave-check.awk $W/hup.csv)
	case $resh in
	ok*) pass "continuous: SIGINT after 2 s kept $n rows, status complete: ${res#ok }; SIGHUP after 1 s kept $nh rows the same way" ;;
	*) fail "continuous (SIGHUP): ${resh#bad }" ;;
	esac
}

# ---- (3) an overrun is detected, reported, non-zero, file readable ------
check_overrun() {
	aerodaq fire --rig /vm/fast.rig -o $W/over.csv -q > $W/o.out 2> $W/o.err &
	pid=$!
	wait_file $W/over.csv
	sleep 1.5
	kill -STOP $pid; sleep 2; kill -CONT $pid
	wait $pid
	rc=$?
	n=$(rows_of $W/over.csv)
	st=$(trailer $W/over.csv status)
	if [ $rc = 0 ]; then fail "overrun: exit 0 (not detected); stderr: $(head -3 $W/o.err)"; return; fi
	grep -qi 'overrun' $W/o.err || { fail "overrun: not reported on stderr: $(head -3 $W/o.err)"; return; }
	why=$(trailer $W/over.csv reason)
	case "$st/$why" in incomplete/overrun\ at\ t=*) ;; *) fail "overrun: status '$st', reason '$why', want incomplete, overrun at t="; return ;; esac
	if [ "$n" -le 0 ]; then fail "overrun: run file unreadable ($n rows)"; return; fi
	# It overran because of the stall (after 1.5 s), not at once.
	t_over=${why#overrun at t=}; t_over=${t_over%% *}
	awk -v t="$t_over" 'BEGIN { exit !(t >= 1.0) }' ||
		{ fail "overrun: at t=$t_over s, before the reader was stalled"; return; }
	# Every scan read before the overrun is in the file: the trailer's
	# count, and 20 kHz up to t_over (printed to 1 ms = 20 scans).
	sc=$(trailer $W/over.csv scans)
	[ "$sc" = "$n" ] || { fail "overrun: $n rows, trailer scans '$sc'"; return; }
	awk -v n="$n" -v t="$t_over" 'BEGIN { d = n - t * 20000; exit !(d >= -10 && d <= 10) }' ||
		{ fail "overrun: $n rows but the overrun was at t=$t_over s (20 kHz)"; return; }
	pass "overrun: exit $rc, '$(head -1 $W/o.err | cut -c1-110)', file readable ($n rows), status '$st' ($why)"
}

t0=$(now); check_counted; echo "INFO time counted: $(since $t0) s"
t0=$(now); check_continuous; echo "INFO time continuous: $(since $t0) s"
t0=$(now); check_overrun; echo "INFO time overrun: $(since $t0) s"
if [ -f /vm/guest-igniter.sh ]; then
	. /vm/guest-igniter.sh
else
	fail "igniter: not run (guest-igniter.sh missing)"
fi
