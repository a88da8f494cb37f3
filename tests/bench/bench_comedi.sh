#!/usr/bin/env bash
# bench_comedi.sh - `make bench-comedi`: under the emulated kernel (qemu
# TCG, comedi_test), the highest 8-channel scan rate that `aerodaq fire`
# sustains for 10 s through the comedi backend with no overrun, against
# the rate a bare read loop sustains on the same emulated driver (the
# ceiling). Prints both and the ratio (docs/hardware.md has the figures).
# Not part of `make check` or `make check-comedi` (it takes minutes).
TOP=$(cd "$(dirname "$0")/../.." && pwd)
out=$("$TOP/scripts/check-comedi.sh" --bench 2>&1)
rc=$?
echo "$out" | grep -E '^(INFO|BENCH|FAIL)'
bare=$(echo "$out" | sed -n 's/^BENCH bare channels=\([0-9]*\) rate_hz=\([0-9]*\).*/\1 \2/p')
fire=$(echo "$out" | sed -n 's/^BENCH fire channels=\([0-9]*\) rate_hz=\([0-9]*\).*/\1 \2/p')
if [ $rc != 0 ] || [ -z "$bare" ] || [ -z "$fire" ]; then
	echo "bench_comedi: FAILED (no BENCH lines; see build/vm/serial-bench.log)"
	exit 1
fi
set -- $bare; bch=$1 brate=$2
set -- $fire; fch=$1 frate=$2
awk -v bc=$bch -v br=$brate -v fc=$fch -v fr=$frate 'BEGIN {
	printf "bench_comedi: bare read loop  %d ch x %d Hz = %.0f samples/s for 10 s (ceiling)\n", bc, br, bc * br
	printf "bench_comedi: aerodaq fire    %d ch x %d Hz = %.0f samples/s for 10 s, no overrun\n", fc, fr, fc * fr
	if (br > 0) printf "bench_comedi: ratio fire / bare = %.3f\n", (fc * fr) / (bc * br)
}'
