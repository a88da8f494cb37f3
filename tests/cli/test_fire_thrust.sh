#!/usr/bin/env bash
# test_fire_thrust.sh - issue 2's end-to-end test: simulated stand ->
# `aerodaq fire` -> `aerodaq thrust --json` recovers the motor file's own
# numbers with noise, ringing, drift and hum on; and, on the two example
# rigs as they are, the times the stand's physics predicts in closed form.
. "$(dirname "$0")/lib.sh"

cd "$TOP" || exit 1

jnum() { echo "$out" | sed -n "s/.*\"$1\":\([-0-9.eE+]*\).*/\1/p"; }
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }
rig_device() { sed -n 's/^device = //p' "$1"; }

# The .eng curve's own numbers by the same definitions, computed here from
# the points ((0,0) implied): trapezoid impulse; first rise above and last
# fall below L (linear interpolation); and the time the stand's output
# reaches L on the curve's first ramp F = k t: the unit-ramp response of
# x'' + 2 zeta wn x' + wn^2 x = wn^2 u is
#   y(t) = t - 2 zeta/wn + exp(-zeta wn t) ((2 zeta/wn) cos wd t + ((2 zeta^2 - 1)/wd) sin wd t)
# (Ogata, Modern Control Engineering, 5th ed., sec. 5-3), solved by bisection.
# Prints: impulse first_rise last_fall lagged_rise slope_at_last_fall
eng_facts() {
	awk -v L="$2" -v fn="${3:-0}" -v zeta="${4:-0}" '
		/^;/ { next } !h { h = 1; next }
		NF == 2 { n++; t[n] = $1; f[n] = $2 }
		END {
			tp = 0; fp = 0; imp = 0; first = -1; last = 0; sl = 0
			for (i = 1; i <= n; i++) {
				imp += 0.5 * (fp + f[i]) * (t[i] - tp)
				if (first < 0 && fp < L && f[i] >= L) first = tp + (L - fp) / (f[i] - fp) * (t[i] - tp)
				if (fp >= L && f[i] < L) { last = tp + (fp - L) / (fp - f[i]) * (t[i] - tp); sl = (f[i] - fp) / (t[i] - tp) }
				tp = t[i]; fp = f[i]
			}
			lag = first
			if (fn > 0) {
				k = f[1] / t[1]; w = 2 * 3.141592653589793 * fn; wd = w * sqrt(1 - zeta * zeta)
				lo = 0; hi = t[1]
				for (it = 0; it < 200; it++) {
					m = (lo + hi) / 2
					y = m - 2 * zeta / w + exp(-zeta * w * m) * ((2 * zeta / w) * cos(wd * m) + ((2 * zeta * zeta - 1) / wd) * sin(wd * m))
					if (k * y < L) lo = m; else hi = m
				}
				lag = lo
			}
			if (sl < 0) sl = -sl
			printf "%.12g %.12g %.12g %.12g %.12g\n", imp, first, last, lag, sl
		}' "$1"
}

# Issue 2: the motor file's own total impulse within 0.5 % and its burn
# time (5 % rule on the .eng curve itself) within two sample periods, with
# noise (0.5 mV = 49 mN rms), 50 Hz hum (0.5 mV), zero drift (0.1 mV/s) and
# ringing (a 500 Hz, zeta 0.02 stand) on; 5 kHz.
test_issue2_impulse_and_burn_time() {
	local eng=fixtures/motors/AeroTech_G80T.eng
	local dev="sim:stand?motor=$eng&fn_hz=500&zeta=0.02&noise_v=0.0005&hum_v=0.0005&drift_v_per_s=0.0001&seed=1&speed=max"
	run_prog "$AERODAQ" fire --rig rigs/stand-50kgf.rig --device "$dev" -o "$TMP/g80.csv" -q
	status_is 0
	local peak; peak=$(awk '/^;/ { next } !h { h = 1; next } NF == 2 && $2 > p { p = $2 } END { print p }' $eng)
	set -- $(eng_facts $eng "$(awk -v p="$peak" 'BEGIN { print 0.05 * p }')")
	local imp=$1 burn; burn=$(awk -v a="$2" -v b="$3" 'BEGIN { print b - a }')
	run_prog "$AERODAQ" thrust --json --drift "$TMP/g80.csv"
	status_is 0
	near "$(jnum rate_hz)" 5000 0 || fail "rate $(jnum rate_hz)"
	near "$(jnum total_impulse_ns)" "$imp" "$(awk -v i="$imp" 'BEGIN { print 0.005 * i }')" ||
		fail "impulse $(jnum total_impulse_ns), the file's $imp"
	near "$(jnum burn_time_s)" "$burn" 0.0004 || fail "burn time $(jnum burn_time_s), the file's $burn"
	[ "$(echo "$out" | sed -n 's/.*"impulse_class":"\([^"]*\)".*/\1/p')" = G ] || fail "class"
}

# The example rigs as they are (their own noise, hum, drift and stand):
# impulse within 0.5 %; ignition within two sample periods of the time the
# stand's ramp response reaches 5 % of the measured peak (igniter delay
# 0.3 s after the command at t = 0); burnout within two sample periods plus
# three noise-limited timing deviations, noise_rms / |dF/dt| at the fall.
check_rig() {
	local rig=$1 eng=$2 fn=$3 zeta=$4 rate=$5
	local run; run=$TMP/$(basename "$rig").csv
	run_prog "$AERODAQ" fire --rig "$rig" --device "$(rig_device "$rig")&speed=max" -o "$run" -q
	status_is 0
	run_prog "$AERODAQ" thrust --json --drift "$run"
	status_is 0
	local L; L=$(awk -v p="$(jnum peak_thrust_n)" 'BEGIN { print 0.05 * p }')
	set -- $(eng_facts "$eng" "$L" "$fn" "$zeta")
	local imp=$1 fall=$3 lag=$4 slope=$5 dt
	dt=$(awk -v r="$rate" 'BEGIN { print 1 / r }')
	near "$(jnum total_impulse_ns)" "$imp" "$(awk -v i="$imp" 'BEGIN { print 0.005 * i }')" ||
		fail "$rig: impulse $(jnum total_impulse_ns), the file's $imp"
	near "$(jnum ignition_time_s)" "$(awk -v l="$lag" 'BEGIN { print 0.3 + l }')" "$(awk -v d="$dt" 'BEGIN { print 2 * d }')" ||
		fail "$rig: ignition $(jnum ignition_time_s), predicted 0.3 + $lag"
	local tol; tol=$(awk -v d="$dt" -v n="$(jnum noise_rms_n)" -v s="$slope" 'BEGIN { print 2 * d + 3 * n / s }')
	near "$(jnum burnout_time_s)" "$(awk -v f="$fall" 'BEGIN { print 0.3 + f }')" "$tol" ||
		fail "$rig: burnout $(jnum burnout_time_s), predicted 0.3 + $fall +- $tol"
}

test_50kgf_rig_as_it_is() {
	check_rig rigs/stand-50kgf.rig fixtures/motors/AeroTech_G80T.eng 120 0.05 5000
	# its stand rings at 120 sqrt(1 - 0.05^2) = 119.85 Hz
	near "$(jnum stand_frequency_hz)" 119.85 1.2 || fail "ringing $(jnum stand_frequency_hz)"
}

test_2000lbf_rig_as_it_is() {
	check_rig rigs/stand-2000lbf.rig fixtures/motors/AeroTech_M1297W.eng 60 0.03 10000
}

run_tests
