# guest-bench.sh - sourced by guest-tests.sh in --bench mode: the highest
# 8-channel scan rate sustained for 10 s without an overrun, (a) by a bare
# comedi read loop (`aerodaq devices --read-bench`: read() into a buffer,
# nothing else: the ceiling of the emulated driver) and (b) through the
# comedi backend by `aerodaq fire` (conversion, run file on tmpfs).
# comedi_test converts at most one sample per microsecond: 8 channels
# top out at 125 kHz (1 MS/s).
BENCH_S=10
NCH=8
bare=0
for r in 125000 100000 62500 50000 40000 25000 20000 10000 5000; do
	res=$(aerodaq devices $URI --read-bench $NCH,$r,$BENCH_S 2>&1)
	rc=$?
	echo "INFO bare $NCH x $r Hz: $res"
	if [ $rc = 0 ]; then bare=$r; break; fi
done
echo "BENCH bare channels=$NCH rate_hz=$bare seconds=$BENCH_S"

fire=0
for r in 5000 10000 20000 25000 40000 50000 62500 100000 125000; do	# ascending
	{
		printf '[rig]\nname = bench\ndevice = comedi:%s\nrate_hz = %s\ntrigger = none\nmax_duration_s = %s\n' \
			$DEV $r $BENCH_S
		c=0; while [ $c -lt $NCH ]; do printf '[channel c%d]\nchannel = %d\n' $c $c; c=$((c + 1)); done
	} > $W/bench.rig
	t0=$(date +%s)
	aerodaq fire --rig $W/bench.rig -o $W/bench.csv -q > $W/bench.out 2> $W/bench.err
	rc=$?
	t1=$(date +%s)
	rows=$(grep '^# scans:' $W/bench.csv 2>/dev/null | sed 's/^# scans: //')
	rm -f $W/bench.csv
	echo "INFO fire $NCH x $r Hz: exit $rc, $rows scans in $((t1 - t0)) s $(head -1 $W/bench.err)"
	if [ $rc = 0 ] && [ "$rows" = $((r * BENCH_S)) ]; then fire=$r; else break; fi
done
echo "BENCH fire channels=$NCH rate_hz=$fire seconds=$BENCH_S"
