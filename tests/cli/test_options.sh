#!/usr/bin/env bash
# The one option mechanism (analysis/cmd/cli_opt.h) seen from outside, for
# every command: each manual page's SYNOPSIS is its table's (`aerodaq CMD
# --synopsis`; scripts/man-synopsis.sh writes it) and describes every
# option; --help lists every option; a missing value, a malformed or
# out-of-range number, an unknown option and a conflict are one line and
# exit 2; every option and old spelling is in docs/options.md, and an old
# spelling works and says its new name.
. "$(dirname "$0")/lib.sh"

commands() { "$AERODAQ" help | awk '/^Commands:/ {on = 1; next} on && NF {print $1} on && !NF {exit}'; }

# The SYNOPSIS section of a manual page, without its heading.
man_synopsis() { awk '/^\.SH SYNOPSIS$/ {on = 1; next} on && /^\.SH / {exit} on' "$1"; }
# The page without its SYNOPSIS.
man_body() { awk '/^\.SH SYNOPSIS$/ {skip = 1; next} skip && /^\.SH / {skip = 0} !skip' "$1"; }
# Long option names of a synopsis, one a line ("diameter-mm").
synopsis_options() { grep -oE '\\fB\\-\\-([a-z0-9]|\\-)+' | sed 's/\\fB\\-\\-//; s/\\-/-/g' | sort -u; }

test_man_synopsis_is_the_table() {
	local c page
	for c in $(commands); do
		page="$TOP/docs/man/aerodaq-$c.1"
		[ -s "$page" ] || { fail "no $page"; continue; }
		run_prog "$AERODAQ" "$c" --synopsis
		status_is 0
		[ -n "$out" ] || fail "$c: empty synopsis"
		[ "$(man_synopsis "$page")" = "$out" ] ||
			fail "docs/man/aerodaq-$c.1's SYNOPSIS is not its table's (run scripts/man-synopsis.sh)"
	done
}

test_every_option_is_described_in_its_page_and_help() {
	local c o page
	for c in $(commands); do
		page="$TOP/docs/man/aerodaq-$c.1"
		"$AERODAQ" "$c" --help >"$TMP/help"
		for o in $("$AERODAQ" "$c" --synopsis | synopsis_options); do
			man_body "$page" | grep -q -- "\\\\-\\\\-${o//-/\\\\-}\\b" ||
				fail "$c: --$o is not described in docs/man/aerodaq-$c.1"
			grep -q -- "--$o\\b" "$TMP/help" || fail "$c: --$o is not in --help"
		done
	done
}

# The check can fail: a synopsis names an option the page must then describe.
test_the_page_check_sees_a_missing_option() {
	printf '.SH SYNOPSIS\n[\\fB\\-\\-json\\fR]\n[\\fB\\-\\-frob\\-mm\\fR \\fIMM\\fR]\n.SH OPTIONS\n.B \\-\\-json\n' >"$TMP/x.1"
	[ "$(man_synopsis "$TMP/x.1" | synopsis_options | tr '\n' ' ')" = "frob-mm json " ] ||
		fail "synopsis options: $(man_synopsis "$TMP/x.1" | synopsis_options | tr '\n' ' ')"
	man_body "$TMP/x.1" | grep -q -- '\\-\\-frob\\-mm' && fail "a missing option was found"
	man_body "$TMP/x.1" | grep -q -- '\\-\\-json' || fail "a described option was not found"
}

# The synopsis forms of a command, one a line: "SUB<TAB>opt opt ..." with
# the options that take a value (SUB "." for a command without subcommands:
# read would drop an empty first field).
value_options() {
	"$AERODAQ" "$1" --synopsis |
		awk '/^\.br$/ {print ""; next} /^\.B / {next} {printf "%s ", $0} END {print ""}' |
		while IFS= read -r line; do
			[ -n "$line" ] || continue
			sub=$(echo "$line" | grep -oE '(^|[]}] )\\fB[a-z]([a-z]|\\-)*\\fR' | sed 's/.*\\fB//; s/\\fR//; s/\\-/-/g' | head -1)
			printf '%s\t%s\n' "${sub:-.}" \
				"$(echo "$line" | grep -oE '\\fB\\-\\-([a-z0-9]|\\-)+\\fR \\fI' |
					sed 's/\\fB\\-\\-//; s/\\fR \\fI//; s/\\-/-/g' | tr '\n' ' ')"
		done
}

# Every option that takes a value, given last without one: "--OPT needs a value", exit 2.
test_missing_value_is_named() {
	local c sub opts o n=0
	for c in $(commands); do
		while IFS=$'\t' read -r sub opts; do
			[ "$sub" = . ] && sub=
			for o in $opts; do
				n=$((n + 1))
				run_prog "$AERODAQ" "$c" $sub "--$o" </dev/null
				[ "$status" -eq 2 ] || fail "$c $sub --$o (no value): exit $status"
				case "$err" in *"--$o needs a value"*) ;; *) fail "$c $sub --$o: '$err'";; esac
			done
		done < <(value_options "$c")
	done
	[ "$n" -ge 100 ] || fail "only $n options with a value"
	run_prog "$AERODAQ" fire --rig rigs/stand-50kgf.rig -o
	status_is 2
	error_contains "-o needs a value"
	# the next token an option: not taken as the value
	run_prog "$AERODAQ" thrust --plot --json "$TOP/fixtures/foreign/time_s-thrust_n.csv"
	status_is 2
	error_contains "--plot needs a value"
}

test_malformed_and_out_of_range_values() {
	run_prog "$AERODAQ" thrust --points abc x.csv
	status_is 2
	error_contains "aerodaq thrust: --points: expected an integer, got 'abc'"
	error_contains "Try 'aerodaq thrust --help'."
	run_prog "$AERODAQ" thrust --points 2 x.csv
	status_is 2
	error_contains "--points: expected an integer in [3, 100000], got '2'"
	run_prog "$AERODAQ" damping --pressure-pa 5 x.csv
	status_is 2
	error_contains "--pressure-pa: expected a number in [100, 1e+07] (Pa), got '5'"
	run_prog "$AERODAQ" damping --angle-unit grad x.csv
	status_is 2
	error_contains "--angle-unit: expected deg or rad, got 'grad'"
	run_prog "$AERODAQ" thrust --filter lowpass:-3 x.csv
	status_is 2
	error_contains "--filter: expected lowpass:HZ or notch:HZ[:WIDTH]"
	run_prog "$AERODAQ" thrust --plot x.jpg x.csv
	status_is 2
	error_contains "--plot: expected an image name ending in .png, .svg, .pdf or .txt, got 'x.jpg'"
	# the old spelling in its own unit: the range said in metres
	run_prog "$AERODAQ" predict --diameter -1
	status_is 2
	error_contains "--diameter: expected a number > 0 (m), got '-1'"
	run_prog "$AERODAQ" thrust --json=1 x.csv
	status_is 2
	error_contains "--json takes no value"
}

test_unknown_option_and_conflicts() {
	local c
	for c in $(commands); do
		run_prog "$AERODAQ" "$c" --frobnicate
		status_is 2
		case "$err" in
		*"unknown option '--frobnicate'"*|*"expected a "*|*"unknown subcommand"*) ;;
		*) fail "$c --frobnicate: '$err'";;
		esac
	done
	run_prog "$AERODAQ" thrust --delay-s 5 --plugged x.csv
	status_is 2
	error_contains "--delay-s and --plugged conflict: give one of them"
	run_prog "$AERODAQ" calibrate --rig r --channel c --points 0:0 --points-file f
	status_is 2
	error_contains "--points and --points-file conflict"
	run_prog "$AERODAQ" db export X --eng --rse
	status_is 2
	error_contains "--eng and --rse conflict"
	run_prog "$AERODAQ" calibrate --channel c
	status_is 2
	error_contains "--rig RIG is required (-r RIG)"
}

test_old_spelling_works_and_names_the_new() {
	local a b
	# predict --diameter in metres is --diameter-mm converted: the same flight
	run_prog "$AERODAQ" predict --thrust-n 65 --burn-time-s 10.8 --motor-mass-kg 0.755 \
		--prop-mass-kg 0.378 --mass-kg 0.68 --cd 0.48 --diameter-mm 62 --json
	status_is 0
	case "$err" in *note:*) fail "new spellings said something: $err";; esac
	a=$out
	run_prog "$AERODAQ" predict --thrust 65 --burn-time 10.8 --motor-mass 0.755 \
		--prop-mass 0.378 --mass 0.68 --cd 0.48 --diameter 0.062 --json
	status_is 0
	b=$out
	[ "$a" = "$b" ] || fail "old and new spellings predict differently"
	error_contains "aerodaq predict: note: --diameter is now --diameter-mm (0.062 m read as 62 mm)"
	error_contains "aerodaq predict: note: --mass is now --mass-kg"
	[ "$(echo "$err" | grep -c 'note:')" = 6 ] || fail "one note an old spelling: $err"
	# a flag's synonym is no old spelling: no note
	run_prog "$AERODAQ" fire --overwrite --help
	status_is 0
	run_prog "$AERODAQ" thrust --time-col 1 --force-col 2 --json "$TOP/fixtures/foreign/time_s-thrust_n.csv"
	error_contains "note: --time-col is now --time-column"
	error_contains "note: --force-col is now --force-column"
}

# docs/options.md lists every option of every command with its old spellings.
test_options_doc_lists_every_option() {
	local c cmd name unit aliases row a
	for c in $(commands); do
		"$AERODAQ" "$c" --option-list
	done >"$TMP/options"
	[ "$(wc -l <"$TMP/options")" -ge 100 ] || fail "only $(wc -l <"$TMP/options") options"
	while IFS=$'\t' read -r cmd name unit aliases; do
		row=$(grep -F -- "\`$name\`" "$TOP/docs/options.md" | grep -F -- "${cmd%% *}")
		[ -n "$row" ] || { fail "docs/options.md: no row with \`$name\` for ${cmd%% *}"; continue; }
		for a in ${aliases//,/ }; do
			case "$row" in *"\`$a\`"*) ;; *) fail "docs/options.md: $name of $cmd lacks $a";; esac
		done
	done <"$TMP/options"
}

run_tests
