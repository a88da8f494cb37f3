#!/usr/bin/env bash
# bench_damping.sh - `aerodaq damping` on a 1 M-sample record (issue 4:
# goal <= 0.2 s). Two records of the simulated balance at 10 kHz, 100 s,
# 10 releases: the run file `aerodaq swing` writes (7 columns: time, angle,
# pitot, temperature and their raw counts) and the same converted to
# time_s,angle_deg (`swing --from`). Best of 3 runs each, CPU (user+sys)
# and wall time, against `wc -l` and `cat` of the same file in the same
# run (the machine is shared: wall times vary with its load).
set -eu
TOP=${AERODAQ_SRCDIR:-$(cd "$(dirname "$0")/../.." && pwd)}
AERODAQ=${AERODAQ:-$TOP/build/aerodaq}
T=$(mktemp -d /tmp/aerodaq-bench-XXXXXX)
trap 'rm -rf "$T"' EXIT

sed 's/^rate_hz = .*/rate_hz = 10000/; s/^max_duration_s = .*/max_duration_s = 100/' \
	"$TOP/rigs/balance.rig" >"$T/b10k.rig"
"$AERODAQ" swing --rig "$T/b10k.rig" -q -D 100 -o "$T/run.csv" \
	-d 'sim:balance?releases=10&speed=max&turbulence_nm_rthz=2e-5&seed=3' >/dev/null
"$AERODAQ" swing --from "$T/run.csv" -o "$T/two.csv" >/dev/null

best() { # command...: prints "wall cpu" of the fastest of 3 runs
	local b=999 bc=999 i
	for i in 1 2 3; do
		/usr/bin/time -f "%e %U %S" -o "$T/t" "$@" >/dev/null 2>&1
		read -r w u s <"$T/t"
		c=$(awk -v u="$u" -v s="$s" 'BEGIN { print u + s }')
		if awk -v w="$w" -v b="$b" 'BEGIN { exit !(w < b) }'; then b=$w; bc=$c; fi
	done
	echo "$b $bc"
}

echo "aerodaq damping, 1 000 000 samples (10 releases):"
for f in run two; do
	rows=$(grep -vc '^#' "$T/$f.csv")
	size=$(stat -c %s "$T/$f.csv")
	read -r dw dc < <(best "$AERODAQ" damping --inertia 9.1e-4 "$T/$f.csv")
	read -r ww wc_ < <(best wc -l "$T/$f.csv")
	read -r cw cc < <(best cat "$T/$f.csv")
	printf '  %-28s %8d rows %6.1f MB: damping %.2f s wall %.2f s cpu; wc -l %.2f s; cat %.2f s (damping = %.1f x wc -l)\n' \
		"$([ $f = run ] && echo 'run file (7 columns)' || echo 'time_s,angle_deg')" \
		"$((rows - 1))" "$(awk -v s="$size" 'BEGIN { print s / 1e6 }')" "$dw" "$dc" "$ww" "$cw" \
		"$(awk -v a="$dw" -v b="$ww" 'BEGIN { print (b > 0 ? a / b : 0) }')"
done
