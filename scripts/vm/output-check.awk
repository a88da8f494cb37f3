# output-check.awk - reads the merged log of an armed `aerodaq fire`
# (its stderr) and of a sampler reading the igniter's output back, lines
# appended in time order: just a number, volts (an AO read back through
# comedi_test's loopback; high above 2.5 V), or "dio 0" / "dio 1" (a
# digital line read by portpeek; "dio-bad ..." when another line is high),
# and
# checks that the output was high only during the firing pulse:
#   - no high reading before the "FIRING" report (the igniter reports
#     FIRING before it raises the output);
#   - after the end report (SAFE, ABORTED or FAILED: the output is driven
#     low BEFORE it is reported) at most one reading in flight may still
#     be high, and none after a low one;
# with -v min_high=N at least N high readings during the pulse (the
# sampler takes one every ~0.1 s), with min_high=0 none at all, with
# min_high=-1 any number.
# Prints "ok ..." or "bad ...".
BEGIN { phase = 0; high = 0; bad = "" }
/^dio-bad/ { if (bad == "") bad = "a line other than the igniter's is high: " $0; next }
/^-?[0-9]+\.[0-9]+$|^dio [01]$/ {
	if ($1 == "dio") { v = $2; h = $2 == 1 } else { v = $1 + 0; h = v > 2.5 }
	if (phase == 0 && h && bad == "") bad = "output high (" v ") before FIRING was reported"
	if (phase == 1 && h) high++
	if (phase == 2) {
		after++
		if (h && (seen_low || after > 1) && bad == "") bad = "output high (" v ") after the end of the sequence"
		if (!h) seen_low = 1
	}
	n++
	next
}
/FIRING:/ { if (phase == 0) phase = 1 }
/SAFE: pulse|ABORTED|FAILED|not confirmed|continuity .* outside/ { if (phase < 2) { phase = 2; endline = $0 } }
END {
	if (phase < 2 && bad == "") bad = "no end of the sequence in the log"
	if (min_high > 0 && high < min_high && bad == "") bad = "only " high " high readings during the pulse"
	if (!min_high && high > 0 && bad == "") bad = high " high readings"
	if (bad != "") { print "bad " bad; exit 1 }
	printf "ok %d readings, %d high during the pulse, low after '%s'\n", n, high, substr(endline, 1, 60)
}
