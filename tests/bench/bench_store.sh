#!/usr/bin/env bash
# bench_store.sh - the same budgets end to end through the command (a
# process start, opening with the integrity pre-check, printing): import
# of the thrustcurve-db JSON (or a generated one of the same size) and
# `aerodaq db list motors` of 10 000 motors, each beside `cat` of the
# same bytes as the baseline. Times are user+sys CPU of the command
# (GNU /usr/bin/time, 10 ms resolution; wall time when it is missing).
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
[ $fails -eq 0 ] || echo "bench_store.sh: $fails budget(s) exceeded"
exit $fails
