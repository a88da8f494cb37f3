# wave-check.awk - checks a run file of waves.rig against what the
# kernel's comedi_test driver generates (drivers/comedi/drivers/
# comedi_test.c: fake_sawtooth, fake_squarewave, fake_flatline), with
#   -v amp_uv=.. period_us=.. rate_hz=.. rows=..
# for range 0 (+-10 V, 16 bits):
#   binary amplitude A = floor(maxdata * amp_uv / 20e6 uV), offset 32767;
#   square: exactly offset - A and offset + A, each for half a period;
#   sawtooth: floor(t * 2A / period) + offset - A, wrapping every period,
#   so its peak-to-peak over one period is 2A (P - dt) / P (+-1 LSB);
#   flat: offset. The volts columns are the linear conversion of raw.
# Prints "ok ..." or "bad ...", one line.
BEGIN {
	FS = ","; maxdata = 65535; off = int(maxdata / 2); bad = ""
	A = int(maxdata * amp_uv / 20000000)
	qlo = off - A; qhi = off + A
	P = period_us * rate_hz / 1e6; half = P / 2
	pp = 2 * A * (P - 1) / P
	ppmin = 1e9; ppmax = -1
}
/^# status:/ { status = $0 }
/^# scans:/ { scans = $0 }
/^#/ { next }
!hdr { for (i = 1; i <= NF; i++) col[$i] = i; hdr = 1; next }
{
	n++
	t = $col["time_s"] + 0
	s = $col["saw_raw"] + 0; q = $col["square_raw"] + 0; f = $col["flat_raw"] + 0
	sv = $col["saw_v"] + 0; qv = $col["square_v"] + 0
	if (n == 1) t0 = t
	# time base: exactly one scan period per row
	if (bad == "" && (t - t0 - (n - 1) / rate_hz > 0.6 / rate_hz || t - t0 - (n - 1) / rate_hz < -0.6 / rate_hz))
		bad = "time_s of row " n " is " t
	# volts = -10 + raw * 20 / maxdata (the range's linear conversion)
	ev = -10 + s * 20 / maxdata; d = sv - ev; if (d < 0) d = -d
	if (bad == "" && d > 0.0002) bad = "saw_v " sv " is not the conversion of raw " s
	ev = -10 + q * 20 / maxdata; d = qv - ev; if (d < 0) d = -d
	if (bad == "" && d > 0.0002) bad = "square_v " qv " is not the conversion of raw " q
	if (bad == "" && f != off) bad = "flat raw " f " at row " n ", want " off
	# square: two levels, runs of exactly half a period
	if (n > 1 && q != lastq) { if (qrun_start) { len = n - qrun_start; runs++; if (len != half) badrun = len } ; qrun_start = n }
	lastq = q
	if (q != qlo && q != qhi && bad == "") bad = "square raw " q " at row " n ", want " qlo " or " qhi
	# sawtooth: wraps where it falls
	if (n > 1 && s < lasts) { if (wrap) { p = n - wrap; periods++; if (p != P) badp = p; if (pmax - pmin > ppmax) ppmax = pmax - pmin; if (pmax - pmin < ppmin) ppmin = pmax - pmin } ; wrap = n; pmin = s; pmax = s }
	if (s < pmin) pmin = s; if (s > pmax) pmax = s
	lasts = s
}
END {
	if (n != rows) bad = bad (bad ? "; " : "") "rows " n ", want " rows
	if (scans !~ (" " rows "$")) bad = bad (bad ? "; " : "") "trailer '" scans "'"
	if (status !~ /complete/ || status ~ /incomplete/) bad = bad (bad ? "; " : "") "'" status "'"
	if (runs < 2 || badrun) bad = bad (bad ? "; " : "") "square runs " runs ", a run of " badrun " scans, want " half
	if (periods < 2 || badp) bad = bad (bad ? "; " : "") "sawtooth periods " periods ", one of " badp " scans, want " P
	if (ppmax - pp > 1 || pp - ppmin > 1) bad = bad (bad ? "; " : "") "sawtooth p-p " ppmin ".." ppmax " LSB, want " pp " +-1"
	if (bad != "") { print "bad " bad; exit 1 }
	printf "ok %d rows; square %d/%d raw in runs of %d scans; sawtooth period %d scans, p-p %d..%d LSB (driver %.2f)\n", n, qlo, qhi, half, P, ppmin, ppmax, pp
}
