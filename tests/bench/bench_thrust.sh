# bench_thrust.sh - `aerodaq thrust` on a generated 1 M-row run file
# (issue 2: goal <= 0.3 s on the 2-core machine), reported with the ratio
# to `wc -l` and to `cat` of the same file measured in the same run.
#
# The file: 10 kHz for 100 s, the layout `aerodaq fire` writes (time_s,
# thrust_n, thrust_raw), 1 s of pre-trigger, a 3 s burn seen through a
# 120 Hz, zeta 0.05 stand (so it rings after the 50 ms ignition ramp), 50 Hz
# hum and noise; the rest of the record is the tail.
#
# The curve is piecewise linear, u(t) = sum_k s_k (t - t_k)+ with slope
# changes s_k at the corners t_k, so the stand's output is the same sum of
# its unit-ramp responses (Ogata, Modern Control Engineering, 5th ed.,
# sec. 5-3): R(t) = t - 2 zeta/wn + exp(-zeta wn t) ((2 zeta/wn) cos wd t
# + ((2 zeta^2 - 1)/wd) sin wd t). The stand conserves the impulse
# (H(0) = 1 and u(end) = 0): the exact total impulse stays that of the
# curve, 2181.875 N s; the damped frequency is 120 sqrt(1 - 0.05^2) =
# 119.85 Hz.
set -eu
TOP=${AERODAQ_SRCDIR:-$(cd "$(dirname "$0")/../.." && pwd)}
AERODAQ=${AERODAQ:-$TOP/build/aerodaq}
TMP=$(mktemp -d /tmp/aerodaq-bench-XXXXXX)
trap 'rm -rf "$TMP"' EXIT
RUN=$TMP/run-1M.csv
ROWS=1000000

awk -v rows=$ROWS 'BEGIN {
	srand(1)
	print "# aerodaq-run: 1"
	print "# rig_name: bench stand"
	print "# rate_hz: 10000"
	print "# channel.thrust.quantity: force"
	print "# channel.thrust.unit: N"
	print "# channel.thrust.column: thrust_n"
	print "# channel.thrust.raw_column: thrust_raw"
	print "# channel.thrust.calibration: 0 98.0665"
	print "# channel.thrust.cal_uncertainty: 0.05"
	print "time_s,thrust_n,thrust_raw"
	pi = 3.141592653589793
	z = 0.05; wn = 2 * pi * 120; wd = wn * sqrt(1 - z * z)
	nk = split("0 0.05 2.8 3.0", tk, " "); split("18000 -18100 -3025 3125", sk, " ")
	for (i = 0; i < rows; i++) {
		t = i / 10000 - 1; f = 0
		for (k = 1; k <= nk; k++) {
			x = t - tk[k]
			if (x > 0)
				f += sk[k] * (x - 2 * z / wn + exp(-z * wn * x) * \
					((2 * z / wn) * cos(wd * x) + ((2 * z * z - 1) / wd) * sin(wd * x)))
		}
		f += 0.5 * sin(2 * pi * 50 * t) + 0.3 * (rand() + rand() + rand() - 1.5)
		printf "%.4f,%.3f,%d\n", t, f, int(f / 0.0305) + 32768
	}
	print "# status: complete"
	print "# scans: " rows
}' >"$RUN"

# wall and CPU (user + sys) seconds of one run of a command, via bash's time
TIMEFORMAT='%R %U %S'
measure() { { time "$@" >/dev/null 2>"$TMP/err"; } 2>&1 | tail -1; }
read -r wc_w wc_u wc_s <<<"$(measure wc -l "$RUN")"
read -r cat_w cat_u cat_s <<<"$(measure cat "$RUN")"
read -r th_w th_u th_s <<<"$(measure "$AERODAQ" thrust --json "$RUN")"
"$AERODAQ" thrust --json "$RUN" >"$TMP/out.json"
size_mb=$(du -m "$RUN" | cut -f1)
awk -v rows=$ROWS -v mb="$size_mb" -v tw="$th_w" -v tu="$th_u" -v ts="$th_s" \
	-v ww="$wc_w" -v wu="$wc_u" -v ws="$wc_s" -v cw="$cat_w" 'BEGIN {
	tc = tu + ts; wcc = wu + ws
	printf "bench_thrust: %d rows (%d MB): aerodaq thrust %.3f s wall, %.3f s CPU (goal <= 0.3 s)\n", rows, mb, tw, tc
	printf "  wc -l %.3f s wall, %.3f s CPU: thrust / wc = %.1f (wall), %.1f (CPU); cat %.3f s wall\n", ww, wcc, tw / ww, (wcc > 0 ? tc / wcc : 0), cw
	if (tw > 0.3) printf "  note: above the 0.3 s goal in wall time (the machine is shared: compare the CPU time)\n"
}'
sed -e 's/.*"total_impulse_ns":\([0-9.]*\).*"stand_frequency_hz":\([0-9.a-z]*\).*/  total impulse \1 N s, stand ringing \2 Hz (true 119.85 Hz; exact impulse 2181.875 N s)/' "$TMP/out.json"
