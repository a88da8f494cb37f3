#!/usr/bin/env bash
# test_calibrate.sh - `aerodaq calibrate`: exact answers for synthetic
# point sets (slope, offset, residuals, the slope's standard uncertainty
# against the closed form), the rig file rewritten with only the cal lines
# changed, --dry-run, interactive mode through stdin on the simulated
# stand recovering the sim's true slope, and the refusals.
. "$(dirname "$0")/lib.sh"

cd "$TOP" || exit 1

G0=9.80665

# JSON number of key from the one-line object in $out
jnum() { echo "$out" | sed -n "s/.*\"$1\":\([-0-9.eE+]*\).*/\1/p"; }

# near A B TOL: |A - B| <= TOL
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }

test_exact_line() {
	# volts chosen so that force = 0.5 + 100 * V exactly at each mass
	local pts="" m v
	for m in 0 1 2 5 10; do
		v=$(awk -v m="$m" -v g="$G0" 'BEGIN { printf "%.15g", (m * g - 0.5) / 100 }')
		pts="$pts${pts:+,}$m:$v"
	done
	cp rigs/stand-50kgf.rig "$TMP/a.rig"
	run_prog "$AERODAQ" calibrate --rig "$TMP/a.rig" --channel thrust --points "$pts" --json --dry-run
	status_is 0
	near "$(jnum slope)" 100 1e-9 || fail "slope $(jnum slope)"
	near "$(jnum offset)" 0.5 1e-9 || fail "offset $(jnum offset)"
	near "$(jnum slope_uncertainty)" 0 1e-9 || fail "u $(jnum slope_uncertainty)"
}

test_uncertainty_matches_the_closed_form() {
	# a scattered set; the expected values by the textbook formulas in awk
	local pts="0:0.0012,1:0.1013,2:0.2007,5:0.5009,10:0.9996,20:2.0021"
	local want
	want=$(echo "$pts" | tr ',' '\n' | awk -F: -v g="$G0" '
		{ n++; x[n] = $2; y[n] = $1 * g; sx += x[n]; sy += y[n] }
		END { xb = sx / n; yb = sy / n
		      for (i = 1; i <= n; i++) { sxx += (x[i] - xb)^2; sxy += (x[i] - xb) * (y[i] - yb) }
		      b = sxy / sxx; a = yb - b * xb
		      for (i = 1; i <= n; i++) ss += (y[i] - a - b * x[i])^2
		      printf "%.15g %.15g %.15g %.15g", b, a, sqrt(ss / (n - 2) / sxx), y[1] - a - b * x[1] }')
	set -- $want
	cp rigs/stand-50kgf.rig "$TMP/b.rig"
	run_prog "$AERODAQ" calibrate --rig "$TMP/b.rig" --channel thrust --points "$pts" --json --dry-run
	status_is 0
	near "$(jnum slope)" "$1" 1e-9 || fail "slope $(jnum slope), want $1"
	near "$(jnum offset)" "$2" 1e-9 || fail "offset $(jnum offset), want $2"
	near "$(jnum slope_uncertainty)" "$3" 1e-9 || fail "u $(jnum slope_uncertainty), want $3"
	# the first point's residual
	local r0; r0=$(echo "$out" | sed -n 's/.*"points":\[{[^}]*"residual":\([-0-9.eE+]*\)}.*/\1/p')
	near "$r0" "$4" 1e-9 || fail "residual $r0, want $4"
	# the human table shows the same numbers
	run_prog "$AERODAQ" calibrate --rig "$TMP/b.rig" --channel thrust --points "$pts" --dry-run
	status_is 0
	output_contains "slope: $(awk -v b="$1" 'BEGIN { printf "%.9g", b }') N/V"
	output_contains "dry run"
}

test_points_file_gives_the_same_fit() {
	printf '# mass_kg volts\n0 0.0012\n1 0.1013\n2 0.2007\n\n5, 0.5009  # comma too\n10:0.9996\n20 2.0021\n' > "$TMP/p.txt"
	cp rigs/stand-50kgf.rig "$TMP/c.rig"
	run_prog "$AERODAQ" calibrate --rig "$TMP/c.rig" --channel thrust --points "0:0.0012,1:0.1013,2:0.2007,5:0.5009,10:0.9996,20:2.0021" --json --dry-run
	local s1; s1=$(jnum slope)
	run_prog "$AERODAQ" calibrate --rig "$TMP/c.rig" --channel thrust --points-file "$TMP/p.txt" --json --dry-run
	status_is 0
	[ "$(jnum slope)" = "$s1" ] || fail "slope $(jnum slope) vs $s1"
}

test_rig_file_keeps_every_other_line() {
	cp rigs/stand-50kgf.rig "$TMP/d.rig"
	run_prog "$AERODAQ" calibrate --rig "$TMP/d.rig" --channel thrust --date 2026-12-12 \
		--points "0:0.0012,1:0.1013,2:0.2007,5:0.5009,10:0.9996,20:2.0021"
	status_is 0
	output_contains "written: $TMP/d.rig [channel thrust]"
	# only the four cal lines of [channel thrust] differ
	local changed; changed=$(diff rigs/stand-50kgf.rig "$TMP/d.rig" | grep '^[<>]')
	[ "$(echo "$changed" | grep -c '^<')" = 4 ] || fail "removed lines: $changed"
	[ "$(echo "$changed" | grep -c '^>')" = 4 ] || fail "added lines: $changed"
	echo "$changed" | grep -v '^[<>] cal_\(slope\|offset\|date\|uncertainty\) = ' && fail "a non-cal line changed"
	grep -q '^cal_date = 2026-12-12' "$TMP/d.rig" || fail "cal_date"
	# the pressure channel's calibration is untouched
	grep -q '^cal_slope = 1378951.4 ' "$TMP/d.rig" || fail "pc calibration changed"
	# the rewritten file loads, and a second run reproduces the same file
	cp "$TMP/d.rig" "$TMP/d2.rig"
	run_prog "$AERODAQ" calibrate --rig "$TMP/d2.rig" --channel thrust --date 2026-12-12 \
		--points "0:0.0012,1:0.1013,2:0.2007,5:0.5009,10:0.9996,20:2.0021"
	status_is 0
	cmp -s "$TMP/d.rig" "$TMP/d2.rig" || fail "not idempotent"
}

test_dry_run_leaves_the_file() {
	cp rigs/stand-50kgf.rig "$TMP/e.rig"
	run_prog "$AERODAQ" calibrate --rig "$TMP/e.rig" --channel thrust --points "0:0,1:0.1,2:0.2" --dry-run
	status_is 0
	cmp -s rigs/stand-50kgf.rig "$TMP/e.rig" || fail "file changed"
}

test_interactive_on_the_sim_recovers_the_true_slope() {
	# the rig's stand with its noise and hum, no zero drift (drift during a
	# calibration biases the slope: docs/static-fire.md), at full speed
	local dev
	dev="$(sed -n 's/^device = //p' rigs/stand-50kgf.rig | sed 's/&drift_v_per_s=[^&]*//')&speed=max"
	cp rigs/stand-50kgf.rig "$TMP/f.rig"
	printf '0\n1\n2\n5\n10\n20\n30\ndone\n' > "$TMP/stdin"
	"$AERODAQ" calibrate --rig "$TMP/f.rig" --channel thrust --device "$dev" --json <"$TMP/stdin" >"$TMP/out" 2>"$TMP/err"
	status=$?; out=$(cat "$TMP/out"); err=$(cat "$TMP/err")
	status_is 0
	error_contains "simulated stand: the typed mass is placed on the cell"
	local s u
	s=$(jnum slope); u=$(jnum slope_uncertainty)
	# the true slope is 98.0665 N/V (rigs/stand-50kgf.rig); within 3 standard uncertainties
	awk -v s="$s" -v u="$u" 'BEGIN { d = s - 98.0665; if (d < 0) d = -d; exit !(u > 0 && d <= 3 * u && u < 0.01) }' ||
		fail "slope $s +- $u, true 98.0665"
	near "$(jnum offset)" 0 0.02 || fail "offset $(jnum offset)"
	grep -q "^cal_slope = $(awk -v s="$s" 'BEGIN { printf "%.12g", s }')" "$TMP/f.rig" || fail "slope not written"
}

test_refusals() {
	cp rigs/stand-50kgf.rig "$TMP/g.rig"
	run_prog "$AERODAQ" calibrate --rig "$TMP/g.rig" --channel thrust --points "0:0,1:abc"
	status_is 2
	error_contains "1:abc"
	run_prog "$AERODAQ" calibrate --rig "$TMP/g.rig" --channel thrust --points "0:0"
	status_is 2
	error_contains "at least 2 points"
	run_prog "$AERODAQ" calibrate --rig "$TMP/g.rig" --channel thrust --points "0:0.1,1:0.1,2:0.1"
	status_is 2
	error_contains "undetermined"
	run_prog "$AERODAQ" calibrate --rig "$TMP/g.rig" --channel nosuch --points "0:0,1:0.1"
	status_is 2
	error_contains "channels: thrust, pc"
	run_prog "$AERODAQ" calibrate --rig "$TMP/g.rig" --channel pc --points "0:0,1:0.1"
	status_is 2
	error_contains "unit = Pa"
	run_prog "$AERODAQ" calibrate --rig "$TMP/g.rig" --channel thrust --points-file fixtures/corrupt/stand/points_bad_line.txt
	status_is 2
	error_contains "points_bad_line.txt:3:"
	# an input that never ends ends with an error (a bounded read)
	run_prog timeout 20 "$AERODAQ" calibrate --rig "$TMP/g.rig" --channel thrust --points-file /dev/zero
	status_is 2
	error_contains "/dev/zero:1: binary data"
	run_prog "$AERODAQ" calibrate --rig "$TMP/g.rig" --channel thrust --points "0:0,1:0.1" --date 12/12/2026
	status_is 2
	run_prog "$AERODAQ" calibrate --rig "$TMP/g.rig"
	status_is 2
	error_contains "--channel"
	printf '0\nheavy\n' | "$AERODAQ" calibrate --rig "$TMP/g.rig" --channel thrust \
		--device "sim:stand?speed=max" >"$TMP/out" 2>"$TMP/err"
	status=$?; err=$(cat "$TMP/err")
	status_is 2
	error_contains "heavy"
	cmp -s rigs/stand-50kgf.rig "$TMP/g.rig" || fail "a refused calibration changed the file"
}

run_tests
