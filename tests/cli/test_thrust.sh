# CLI tests of `aerodaq thrust`: foreign CSVs (header, units, headerless),
# run files (calibration uncertainty from the metadata), --json keys,
# .eng/.rse exports re-read and checked against the rules, the plot with
# and without gnuplot, corrupt motor files, usage errors.
. "$(dirname "$0")/lib.sh"

# The trapezoid of tests/unit/test_thrust.c at 100 Hz: 0 at 0.2 s, 50 N at
# 0.4 s, flat to 1.4 s, 0 at 1.8 s, record to 2.5 s. Exact: total 65 N s,
# window 64.9625 N s, burn 1.57 s (0.21 to 1.78 s), average 41.377 N, F41.
# $1 time scale (1 = s, 1000 = ms), $2 force scale (1 = N, ...), $3 separator.
trapezoid() {
	awk -v ts="$1" -v fs="$2" -v sep="$3" 'BEGIN {
		for (i = 0; i <= 250; i++) {
			t = i / 100; f = 0
			if (t > 0.2 && t < 0.4) f = (t - 0.2) / 0.2 * 50
			else if (t >= 0.4 && t <= 1.4) f = 50
			else if (t > 1.4 && t < 1.8) f = (1.8 - t) / 0.4 * 50
			printf "%.5f%s%.9f\n", t * ts, sep, f / fs
		}
	}'
}

# JSON number of key $1 in $out.
jnum() {
	echo "$out" | sed -n "s/.*\"$1\":\([-0-9.eE+]*\).*/\1/p"
}
# |a - b| <= tol
near() {
	awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'
}

test_foreign_csv_needs_no_options() {
	{ echo "time_s,thrust_n"; trapezoid 1 1 ,; } >"$TMP/trap.csv"
	run_prog "$AERODAQ" thrust --json "$TMP/trap.csv"
	status_is 0
	near "$(jnum total_impulse_ns)" 65 1e-6 || fail "total impulse $(jnum total_impulse_ns)"
	near "$(jnum window_impulse_ns)" 64.9625 1e-6 || fail "window $(jnum window_impulse_ns)"
	near "$(jnum burn_time_s)" 1.57 1e-6 || fail "burn $(jnum burn_time_s)"
	near "$(jnum average_thrust_n)" 41.3774 1e-3 || fail "average $(jnum average_thrust_n)"
	output_contains '"designation":"F41"'
	output_contains '"impulse_class":"F"'
}

test_json_exact_keys_one_object() {
	{ echo "time_s,thrust_n"; trapezoid 1 1 ,; } >"$TMP/trap.csv"
	run_prog "$AERODAQ" thrust --json "$TMP/trap.csv"
	status_is 0
	local k
	for k in total_impulse_ns window_impulse_ns burn_time_s ignition_time_s \
		burnout_time_s average_thrust_n peak_thrust_n peak_time_s impulse_class \
		percent_of_class designation isp_s impulse_uncertainty_ns \
		stand_frequency_hz samples rate_hz; do
		case "$out" in *"\"$k\":"*) ;; *) fail "no key $k";; esac
	done
	output_contains '"isp_s":null'
	output_contains '"stand_frequency_hz":null'
	output_contains '"samples":251'
	[ "$(echo "$out" | wc -l)" -eq 1 ] || fail "more than one line on stdout"
	case "$out" in "{"*"}") ;; *) fail "stdout is not one JSON object";; esac
	run_prog "$AERODAQ" thrust --json --prop-mass 0.0339 --delay 7 "$TMP/trap.csv"
	# Isp = 65 / (0.0339 * 9.80665) = 195.52 s
	near "$(jnum isp_s)" 195.5216 1e-3 || fail "isp $(jnum isp_s)"
	output_contains '"designation":"F41-7"'
}

test_ms_and_lbf_from_header_suffixes() {
	# 1 lbf = 4.4482216152605 N: the same curve in ms and lbf
	{ echo "time_ms,thrust_lbf"; trapezoid 1000 4.4482216152605 ,; } >"$TMP/lbf.csv"
	run_prog "$AERODAQ" thrust --json "$TMP/lbf.csv"
	status_is 0
	near "$(jnum total_impulse_ns)" 65 1e-5 || fail "total impulse $(jnum total_impulse_ns)"
	near "$(jnum burn_time_s)" 1.57 1e-6 || fail "burn $(jnum burn_time_s)"
}

test_units_by_option() {
	{ echo "t,F"; trapezoid 1000 9.80665 ,; } >"$TMP/kgf.csv"
	run_prog "$AERODAQ" thrust --json --time-col t --force-col F --time-unit ms \
		--force-unit kgf "$TMP/kgf.csv"
	status_is 0
	near "$(jnum total_impulse_ns)" 65 1e-5 || fail "total impulse $(jnum total_impulse_ns)"
}

test_headerless_with_options() {
	trapezoid 1 1 ' ' >"$TMP/bare.txt"
	run_prog "$AERODAQ" thrust --json --time-col 1 --force-col 2 --time-unit s \
		--force-unit N "$TMP/bare.txt"
	status_is 0
	near "$(jnum total_impulse_ns)" 65 1e-6 || fail "total impulse $(jnum total_impulse_ns)"
}

test_headerless_without_units_is_exit_2() {
	trapezoid 1 1 ' ' >"$TMP/bare.txt"
	run_prog "$AERODAQ" thrust "$TMP/bare.txt"
	status_is 2
	error_contains "unit"
	[ -z "$out" ] || fail "stdout not empty"
}

test_bad_options_exit_2() {
	{ echo "time_s,thrust_n"; trapezoid 1 1 ,; } >"$TMP/trap.csv"
	run_prog "$AERODAQ" thrust --filter bandpass:3 "$TMP/trap.csv"
	status_is 2
	error_contains "lowpass:HZ"
	run_prog "$AERODAQ" thrust --mass-loss "$TMP/trap.csv"
	status_is 2
	error_contains "--prop-mass"
	run_prog "$AERODAQ" thrust --force-unit furlong "$TMP/trap.csv"
	status_is 2
	run_prog "$AERODAQ" thrust --delay 5 --plugged "$TMP/trap.csv"
	status_is 2
	run_prog "$AERODAQ" thrust
	status_is 2
	run_prog "$AERODAQ" thrust "$TMP/no-such-file.csv"
	[ "$status" -ne 0 ] || fail "a missing file succeeded"
}

test_summary_states_conventions() {
	{ echo "time_s,thrust_n"; trapezoid 1 1 ,; } >"$TMP/trap.csv"
	run_prog "$AERODAQ" thrust "$TMP/trap.csv"
	status_is 0
	output_contains "window impulse / burn time"
	output_contains "(I - lower) / (upper - lower)"
	output_contains "filter          none"
	output_contains "designation     F41"
}

test_filter_printed_when_applied() {
	{ echo "time_s,thrust_n"; trapezoid 1 1 ,; } >"$TMP/trap.csv"
	run_prog "$AERODAQ" thrust --filter lowpass:10 "$TMP/trap.csv"
	status_is 0
	output_contains "zero-phase low-pass 10 Hz"
	run_prog "$AERODAQ" thrust --json --filter notch:20:3 "$TMP/trap.csv"
	output_contains '"filter":"zero-phase notch 20 Hz, width 3 Hz"'
}

# Checks a written .eng against reference/static-test.md: 7-field header
# after ';' comments, two plain decimals per line, times strictly
# increasing from > 0, no zero before the end, last zero, <= N points.
eng_rules_ok() {
	awk -v max="$2" '
		/^;/ { if (state == 1) state = 2; next }
		state == 2 { print "text after data"; bad = 1; exit }
		state == 0 { if (NF != 7) { print "header fields " NF; bad = 1; exit } state = 1; next }
		{
			if (NF != 2) { print "fields " NF; bad = 1; exit }
			if ($1 !~ /^[0-9]*\.?[0-9]+$/ || $2 !~ /^[0-9]*\.?[0-9]+$/) { print "not plain: " $0; bad = 1; exit }
			if ($1 + 0 <= prev) { print "time " $1; bad = 1; exit }
			if (n > 0 && last == 0) { print "zero before end"; bad = 1; exit }
			prev = $1 + 0; last = $2 + 0; n++
		}
		END { if (bad) exit 1; if (n == 0 || last != 0 || n > max) { print "n " n " last " last; exit 1 } }
	' "$1"
}

test_eng_export_rules_and_round_trip() {
	{ echo "time_s,thrust_n"; trapezoid 1 1 ,; } >"$TMP/trap.csv"
	run_prog "$AERODAQ" thrust "$TMP/trap.csv" --eng "$TMP/out.eng" --rse "$TMP/out.rse" \
		--name F41X --diameter-mm 29 --length-mm 124 --delays 4-7 --prop-mass 0.0339 \
		--total-mass 0.0721 --mfr AD --points 12
	status_is 0
	local why
	why=$(eng_rules_ok "$TMP/out.eng" 12) || fail "eng rules: $why"
	grep -q '^F41X 29 124 4-7 0.0339 0.0721 AD$' "$TMP/out.eng" || fail "header"
	grep -q '^; trap.csv: static test analysed by aerodaq' "$TMP/out.eng" || fail "provenance"
	run_prog "$AERODAQ" thrust --json "$TMP/out.eng"
	status_is 0
	near "$(jnum total_impulse_ns)" 65 0.325 || fail "eng impulse $(jnum total_impulse_ns)"
	near "$(jnum peak_thrust_n)" 50 1e-9 || fail "eng peak $(jnum peak_thrust_n)"
	run_prog "$AERODAQ" thrust --json "$TMP/out.rse"
	status_is 0
	near "$(jnum total_impulse_ns)" 65 0.325 || fail "rse impulse $(jnum total_impulse_ns)"
	grep -q 'propWt="33.9"' "$TMP/out.rse" || fail "rse propWt in grams"
	grep -q '<eng-data t="0" f="0" m="33.9"' "$TMP/out.rse" || fail "rse t=0 point"
}

test_export_missing_header_is_exit_2() {
	{ echo "time_s,thrust_n"; trapezoid 1 1 ,; } >"$TMP/trap.csv"
	run_prog "$AERODAQ" thrust "$TMP/trap.csv" --eng "$TMP/x.eng" --diameter-mm 29 \
		--length-mm 124 --delays 4 --prop-mass 0.03 --total-mass 0.07 --mfr AD
	status_is 2
	error_contains "--name"
	[ ! -e "$TMP/x.eng" ] || fail "a file was written"
	run_prog "$AERODAQ" thrust "$TMP/trap.csv" --rse "$TMP/x.rse" --name F41
	status_is 2
	error_contains "--diameter-mm, --length-mm, --delays, --prop-mass-kg, --motor-mass-kg, --manufacturer"
}

test_plot_with_gnuplot() {
	command -v gnuplot >/dev/null || return 0
	{ echo "time_s,thrust_n"; trapezoid 1 1 ,; } >"$TMP/trap.csv"
	run_prog "$AERODAQ" thrust --json "$TMP/trap.csv" --plot "$TMP/curve.png"
	status_is 0
	[ -s "$TMP/curve.png" ] || fail "no PNG"
	[ -s "$TMP/curve.gp" ] || fail "no script"
	[ -s "$TMP/curve.dat" ] || fail "no data"
	case "$out" in "{"*"}") ;; *) fail "gnuplot output mixed into --json";; esac
	run_prog "$AERODAQ" thrust "$TMP/trap.csv" --plot "$TMP/curve.svg"
	grep -q '<svg' "$TMP/curve.svg" || fail "no SVG"
}

test_plot_without_gnuplot_keeps_numbers() {
	mkdir -p "$TMP/emptybin"
	{ echo "time_s,thrust_n"; trapezoid 1 1 ,; } >"$TMP/trap.csv"
	run_prog env PATH="$TMP/emptybin" "$AERODAQ" thrust "$TMP/trap.csv" --plot "$TMP/np.png"
	# every command alike: the numbers, one warning, exit 1 (aerodaq-thrust(1), EXIT STATUS)
	status_is 1
	output_contains "total impulse"
	error_contains "warning: no plot: gnuplot not found; install it with: apt-get install gnuplot-nox"
	[ -s "$TMP/np.gp" ] || fail "no script written"
	[ ! -e "$TMP/np.png" ] || fail "an image appeared"
}

test_corrupt_motor_files_exit_2_with_line() {
	local f line
	for f in "$TOP"/fixtures/corrupt/eng/*.eng "$TOP"/fixtures/corrupt/rse/*.rse; do
		run_prog "$AERODAQ" thrust "$f"
		[ "$status" -eq 2 ] || fail "$(basename "$f"): exit $status"
		case "$err" in *"$f:"[0-9]*": "*) ;; *) fail "$(basename "$f"): no PATH:LINE in '$err'";; esac
	done
}

test_real_motor_file_analysed() {
	run_prog "$AERODAQ" thrust --json "$TOP/fixtures/motors/AeroTech_M1297W.eng" --prop-mass 2.722
	status_is 0
	# the file's own impulse (trapezoid from the implied (0,0)): 5414.00 N s
	near "$(jnum total_impulse_ns)" 5414.0 0.01 || fail "impulse $(jnum total_impulse_ns)"
	output_contains '"impulse_class":"M"'
	output_contains '"designation":"M1275"'
	# without --prop-mass, Isp from the header's propellant mass (2.722 kg):
	# 5414.00 / (2.722 x 9.80665) = 202.82 s
	run_prog "$AERODAQ" thrust --json "$TOP/fixtures/motors/AeroTech_M1297W.eng"
	status_is 0
	near "$(jnum isp_s)" "$(awk -v i="$(jnum total_impulse_ns)" 'BEGIN { printf "%.9g", i / (2.722 * 9.80665) }')" 1e-6 ||
		fail "isp from the header $(jnum isp_s)"
}

# A run file as the acquisition writes it: metadata with the channel's
# calibration and its uncertainty, pre-trigger, noise-free trapezoid.
make_runfile() {
	{
		echo "# aerodaq-run: 1"
		echo "# rig_name: test stand"
		echo "# rate_hz: 100"
		echo "# channel.thrust.quantity: force"
		echo "# channel.thrust.unit: N"
		echo "# channel.thrust.column: thrust_n"
		echo "# channel.thrust.calibration: 0 98.0665"
		echo "# channel.thrust.cal_uncertainty: 0.490332"
		echo "time_s,thrust_n"
		trapezoid 1 1 ,
		echo "# status: complete"
		echo "# scans: 251"
	} >"$1"
}

test_runfile_calibration_uncertainty() {
	make_runfile "$TMP/run.csv"
	run_prog "$AERODAQ" thrust --json "$TMP/run.csv"
	status_is 0
	# relative slope uncertainty 0.490332 / 98.0665 = 0.5 %: +- 0.325 N s
	near "$(jnum cal_rel_uncertainty)" 0.005 1e-6 || fail "rel $(jnum cal_rel_uncertainty)"
	near "$(jnum impulse_uncertainty_ns)" 0.325 1e-4 || fail "u $(jnum impulse_uncertainty_ns)"
	near "$(jnum rate_hz)" 100 0 || fail "rate $(jnum rate_hz)"
	run_prog "$AERODAQ" thrust --json --cal-uncertainty 1% "$TMP/run.csv"
	near "$(jnum impulse_uncertainty_ns)" 0.65 1e-4 || fail "u $(jnum impulse_uncertainty_ns)"
}

# sim -> aerodaq fire -> aerodaq thrust with noise, ringing (120 Hz stand),
# drift and hum on: the motor file's own impulse within 0.5 %, burnout
# within two sample periods (0.4 ms at 5 kHz) of the file's, the burn time
# within two sample periods plus the stand's lag on the ignition rise (a
# 120 Hz, zeta 0.05 stand answers the G80T's 13 ms rise about 1.4 ms late:
# y = k (t - sin(wt) / w) for a ramp), the ringing found within 1 %.
test_sim_fire_thrust_recovers_motor() {
	local uri="sim:stand?motor=$TOP/fixtures/motors/AeroTech_G80T.eng&noise_v=0.001&hum_v=0.002&drift_v_per_s=0.0001&seed=1&speed=max"
	run_prog "$AERODAQ" fire --rig "$TOP/rigs/stand-50kgf.rig" -o "$TMP/g80.csv" -d "$uri" -q
	status_is 0
	run_prog "$AERODAQ" thrust --json "$TOP/fixtures/motors/AeroTech_G80T.eng"
	local i0 b0 bo0
	i0=$(jnum total_impulse_ns); b0=$(jnum burn_time_s); bo0=$(jnum burnout_time_s)
	run_prog "$AERODAQ" thrust --json --drift "$TMP/g80.csv"
	status_is 0
	near "$(jnum total_impulse_ns)" "$i0" "$(awk -v i="$i0" 'BEGIN { print 0.005 * i }')" ||
		fail "impulse $(jnum total_impulse_ns) vs the file's $i0"
	# the sim fires 0.3 s after the command (igniter_delay_s)
	near "$(jnum burnout_time_s)" "$(awk -v b="$bo0" 'BEGIN { print b + 0.3 }')" 0.0004 ||
		fail "burnout $(jnum burnout_time_s) vs $bo0 + 0.3"
	near "$(jnum burn_time_s)" "$b0" 0.0019 || fail "burn time $(jnum burn_time_s) vs $b0"
	# damped frequency of the 120 Hz, zeta 0.05 stand: 120 sqrt(1 - 0.05^2) = 119.85 Hz
	near "$(jnum stand_frequency_hz)" 119.85 1.2 || fail "ringing $(jnum stand_frequency_hz)"
	# the rig's calibration uncertainty, 0.05 / 98.0665 of the slope
	near "$(jnum cal_rel_uncertainty)" 0.00050986 1e-7 || fail "cal $(jnum cal_rel_uncertainty)"
}

# The 2000 lbf stand (M1297W, 10 kHz, 60 Hz frame ringing under 60 Hz hum):
# impulse within 0.5 %, ringing 60 Hz sqrt(1 - 0.03^2) = 59.97 Hz within 1 %
# although the hum has the same frequency (it is as strong before ignition,
# the ring is not).
test_sim_high_power_stand() {
	local uri
	uri=$(sed -n 's/^device *= *\([^ ;]*\).*/\1/p' "$TOP/rigs/stand-2000lbf.rig")
	uri=$(echo "$uri" | sed "s|fixtures/|$TOP/fixtures/|")
	run_prog "$AERODAQ" fire --rig "$TOP/rigs/stand-2000lbf.rig" -o "$TMP/m.csv" -d "$uri&speed=max" -q
	status_is 0
	run_prog "$AERODAQ" thrust --json --drift --prop-mass 2.722 "$TMP/m.csv"
	status_is 0
	# the file's own impulse: 5414.00 N s
	near "$(jnum total_impulse_ns)" 5414.0 27.07 || fail "impulse $(jnum total_impulse_ns)"
	near "$(jnum stand_frequency_hz)" 59.97 0.6 || fail "ringing $(jnum stand_frequency_hz)"
	output_contains '"impulse_class":"M"'
}

# An HX711 logger's file (fixtures/foreign): Arduino millis and grams-force
# at 80 Hz with a tare; the F32T curve comes back: impulse within 1 % of
# the file's 56.72 N s (80 Hz sampling of the 20 ms ignition rise costs
# a little), the tare 153.2 gf = 1.5024 N, rate 80 Hz, class F.
test_hx711_foreign_file() {
	run_prog "$AERODAQ" thrust --json --time-col millis --time-unit ms --force-col grams \
		--force-unit gf "$TOP/fixtures/foreign/hx711_f32t_80hz.csv"
	status_is 0
	near "$(jnum total_impulse_ns)" 56.725 0.567 || fail "impulse $(jnum total_impulse_ns)"
	near "$(jnum tare_n)" 1.50238 0.002 || fail "tare $(jnum tare_n)"
	near "$(jnum rate_hz)" 80 0.1 || fail "rate $(jnum rate_hz)"
	output_contains '"impulse_class":"F"'
	# the logger's own header words are units (common/units.h): no option needed
	run_prog "$AERODAQ" thrust --json "$TOP/fixtures/foreign/hx711_f32t_80hz.csv"
	status_is 0
	near "$(jnum total_impulse_ns)" 56.725 0.567 || fail "impulse without options $(jnum total_impulse_ns)"
	near "$(jnum tare_n)" 1.50238 0.002 || fail "tare without options $(jnum tare_n)"
}

# Stiff stands (the defect: a 400 or 1000 Hz stand read 17.7 / 17.8 Hz,
# what the 70 ms moving median leaves of the G80T curve's own shape):
# sim -> fire -> thrust finds the damped frequency fn sqrt(1 - zeta^2)
# within 1 %; and the same curve at 5 kHz with noise and hum but a stand so
# stiff (fn = 20 kHz, above the band) that nothing rings reports null.
stiff_stand() {
	local fn=$1
	local uri="sim:stand?motor=$TOP/fixtures/motors/AeroTech_G80T.eng&fn_hz=$fn&zeta=0.02&noise_v=0.001&hum_v=0.002&seed=1&speed=max"
	run_prog "$AERODAQ" fire --rig "$TOP/rigs/stand-50kgf.rig" -o "$TMP/s$fn.csv" -d "$uri" -q
	status_is 0
	run_prog "$AERODAQ" thrust --json "$TMP/s$fn.csv"
	status_is 0
}
test_sim_stiff_stand_400hz() {
	stiff_stand 400
	# 400 sqrt(1 - 0.02^2) = 399.92 Hz
	near "$(jnum stand_frequency_hz)" 399.92 4.0 || fail "ringing $(jnum stand_frequency_hz)"
}
test_sim_stiff_stand_1000hz() {
	stiff_stand 1000
	# 1000 sqrt(1 - 0.02^2) = 999.80 Hz
	near "$(jnum stand_frequency_hz)" 999.80 10.0 || fail "ringing $(jnum stand_frequency_hz)"
}
test_sim_no_resonance_in_band_is_null() {
	stiff_stand 20000
	output_contains '"stand_frequency_hz":null'
}

run_tests
