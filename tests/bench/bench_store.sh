#!/usr/bin/env bash
# bench_store.sh - the store end to end through the command (a process
# start, opening, printing):
#  - import of the thrustcurve-db JSON (or a generated one of the same
#    size) and `aerodaq db list motors` of 10 000 motors, each beside `cat`
#    of the same bytes as the baseline;
#  - imports that are linear: a 5000-motor .eng beside one of 500 motors,
#    a 40 000-point curve beside one of 400 000 (ratio about 10);
#  - `db show` and `db list` that cost the rows they print, not the file:
#    the same commands on a database and on one ten times larger that
#    holds the same rows they print (ratio about 1).
# Times are user+sys CPU of the command (GNU /usr/bin/time, 10 ms
# resolution, so the short commands run REPS times; wall time when it is
# missing).
set -u
TOP=${AERODAQ_SRCDIR:-$(cd "$(dirname "$0")/../.." && pwd)}
AERODAQ=${AERODAQ:-$TOP/build/aerodaq}
TMP=$(mktemp -d /tmp/aerodaq-bench-XXXXXX)
trap 'rm -rf "$TMP"' EXIT
TCDB=${AERODAQ_TCDB:-$TOP/build/thrustcurve-db/package/thrustcurve-db.json}

# cpu CMD...: prints user+sys seconds of CMD (GNU time), its output discarded
cpu() {
	if [ -x /usr/bin/time ]; then
		/usr/bin/time -f '%U %S' -o "$TMP/t" "$@" >/dev/null 2>&1
		awk '{ printf "%.3f", $1 + $2 }' "$TMP/t"
	else
		local t0 t1
		t0=$(date +%s%N); "$@" >/dev/null 2>&1; t1=$(date +%s%N)
		awk -v d=$((t1 - t0)) 'BEGIN { printf "%.3f", d / 1e9 }'
	fi
}

fails=0
if [ ! -r "$TCDB" ]; then
	echo "bench_store.sh: no thrustcurve-db JSON ($TCDB); make thrustcurve-db to measure the real one"
else
	t=$(cpu "$AERODAQ" db --db "$TMP/a.db" import "$TCDB")
	c=$(cpu cat "$TCDB")
	echo "aerodaq db import thrustcurve-db.json: $t s CPU (budget 2 s); cat of the file $c s"
	awk -v t="$t" 'BEGIN { exit !(t <= 2.0) }' || fails=$((fails + 1))
fi

awk 'BEGIN { print "["; for (i = 0; i < 10000; i++)
	printf "{\"manufacturer\": \"Maker %d\", \"designation\": \"X%05dW\", \"commonName\": \"K%d\", \"impulseClass\": \"K\", \"diameter\": 54, \"length\": 400}%s\n", i % 40, i, i, (i < 9999 ? "," : "");
	print "]" }' >"$TMP/10k.json"
"$AERODAQ" db --db "$TMP/l.db" import "$TMP/10k.json" >/dev/null || exit 1
"$AERODAQ" db --db "$TMP/l.db" list motors >"$TMP/list.txt"
[ "$(wc -l <"$TMP/list.txt")" -eq 10001 ] || { echo "list: wrong line count"; exit 1; }
t=$(cpu "$AERODAQ" db --db "$TMP/l.db" list motors)
tj=$(cpu "$AERODAQ" db --db "$TMP/l.db" list motors --json)
c=$(cpu cat "$TMP/list.txt")
echo "aerodaq db list motors (10 000): $t s CPU (budget 0.2 s), --json $tj s; cat of the listing $c s"
awk -v t="$t" 'BEGIN { exit !(t <= 0.2) }' || fails=$((fails + 1))
t=$(cpu "$AERODAQ" db --db "$TMP/l.db" show "Maker 7 X00007W")
echo "aerodaq db show (one lookup, whole process): $t s CPU"

# ---- imports are linear ----------------------------------------------
# gen_eng N POINTS: N motors of POINTS points each
gen_eng() {
	awk -v n="$1" -v p="$2" 'BEGIN { for (i = 0; i < n; i++) {
		printf "; synthetic motor %d\nX%06dW 54 400 6-10-14 0.9 1.5 SYN\n", i, i
		for (k = 1; k <= p; k++) printf "%.6f %.3f\n", k * 4.0 / p, (k == p ? 0 : 400 + 50 * sin(k + i)) } }'
}
IMPORT_BUDGET_ENG=5.0	# s CPU for the 5000-motor .eng (43 s before imports were linear)
IMPORT_BUDGET_CURVE=1.0	# s CPU for the 40 000-point curve (6.6 s before)
LINEAR_MAX=15		# ten times the input may cost at most this many times the time
gen_eng 500 20 >"$TMP/m500.eng"
gen_eng 5000 20 >"$TMP/m5000.eng"
gen_eng 1 400000 >"$TMP/c400k.eng"
gen_eng 1 40000 >"$TMP/c40k.eng"
rm -f "$TMP"/i*.db*
t1=$(cpu "$AERODAQ" db --db "$TMP/i1.db" import "$TMP/m500.eng")
t2=$(cpu "$AERODAQ" db --db "$TMP/i2.db" import "$TMP/m5000.eng")
c=$(cpu cat "$TMP/m5000.eng")
echo "aerodaq db import of a 5000-motor .eng: $t2 s CPU (budget $IMPORT_BUDGET_ENG s); 500 motors $t1 s, ratio $(awk -v a="$t2" -v b="$t1" 'BEGIN { printf "%.1f", (b > 0 ? a / b : 0) }'); cat $c s"
awk -v t="$t2" -v b="$IMPORT_BUDGET_ENG" 'BEGIN { exit !(t <= b) }' || fails=$((fails + 1))
awk -v a="$t2" -v b="$t1" -v m=$LINEAR_MAX 'BEGIN { exit !(b <= 0.02 || a / b <= m) }' || fails=$((fails + 1))
t1=$(cpu "$AERODAQ" db --db "$TMP/i3.db" import "$TMP/c40k.eng")
t2=$(cpu "$AERODAQ" db --db "$TMP/i4.db" import "$TMP/c400k.eng")
echo "aerodaq db import of a 40 000-point curve: $t1 s CPU (budget $IMPORT_BUDGET_CURVE s); 400 000 points $t2 s, ratio $(awk -v a="$t2" -v b="$t1" 'BEGIN { printf "%.1f", (b > 0 ? a / b : 0) }')"
awk -v t="$t1" -v b="$IMPORT_BUDGET_CURVE" 'BEGIN { exit !(t <= b) }' || fails=$((fails + 1))
awk -v a="$t2" -v b="$t1" -v m=$LINEAR_MAX 'BEGIN { exit !(b <= 0.02 || a / b <= m) }' || fails=$((fails + 1))

# ---- show and list cost the rows they print, not the file ---------------
# gen_sized N: N motors with 30-point curves; motors 0..9 are class Q (the
# same ten in every size), the rest A..P
gen_sized() {
	awk -v n="$1" 'BEGIN { print "["; for (i = 0; i < n; i++) {
		printf "{\"manufacturer\": \"Maker %d\", \"designation\": \"Z%06d\", \"impulseClass\": \"%s\", \"samples\": [", i % 40, i, (i < 10 ? "Q" : sprintf("%c", 65 + i % 16))
		for (k = 1; k <= 30; k++) printf "[%.3f, %.2f]%s", k * 0.1, (k == 30 ? 0 : 100 + k), (k < 30 ? ", " : "")
		printf "]}%s\n", (i < n - 1 ? "," : "") }; print "]" }'
}
REPS=20
SIZE_RATIO_MAX=1.5	# the larger file may cost at most this much more per command
# reps CMD...: CPU of REPS runs of CMD
reps() {
	local i
	printf '#!/bin/sh\nfor i in $(seq %d); do "$@" >/dev/null 2>&1 || exit 1; done\n' $REPS >"$TMP/reps.sh"
	cpu sh "$TMP/reps.sh" "$@"
}
gen_sized 2000 >"$TMP/s1.json"
gen_sized 20000 >"$TMP/s10.json"
rm -f "$TMP"/s*.db*
for k in 1 10; do
	"$AERODAQ" db --db "$TMP/s$k.db" import "$TMP/s$k.json" "$TOP/fixtures/db/seed000.ini" >/dev/null ||
		{ echo "bench_store.sh: import for the size benchmark failed"; exit 1; }
done
b1=$(stat -c %s "$TMP/s1.db"); b10=$(stat -c %s "$TMP/s10.db")
for what in "show Z000007" "show vehicle Swift" "list vehicles" "list motors --class Q" "list flights"; do
	# shellcheck disable=SC2086
	a=$(reps "$AERODAQ" db --db "$TMP/s1.db" $what)
	# shellcheck disable=SC2086
	b=$(reps "$AERODAQ" db --db "$TMP/s10.db" $what)
	r=$(awk -v a="$a" -v b="$b" 'BEGIN { printf "%.2f", (a > 0 ? b / a : 0) }')
	echo "aerodaq db $what: $(awk -v t="$a" -v n=$REPS 'BEGIN { printf "%.1f", t / n * 1000 }') ms CPU on $((b1 / 1024)) KiB, $(awk -v t="$b" -v n=$REPS 'BEGIN { printf "%.1f", t / n * 1000 }') ms on $((b10 / 1024)) KiB: ratio $r (budget $SIZE_RATIO_MAX)"
	awk -v a="$a" -v b="$b" -v m=$SIZE_RATIO_MAX 'BEGIN { exit !(a < 0.02 || b / a <= m) }' ||
		fails=$((fails + 1))
done
[ $fails -eq 0 ] || echo "bench_store.sh: $fails budget(s) exceeded"
exit $fails
