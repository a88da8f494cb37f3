#!/usr/bin/env bash
# The front end: help, --version, unknown commands, a manual page and a
# --help text for every registered command, and `make install` honouring
# PREFIX and DESTDIR.
. "$(dirname "$0")/lib.sh"

commands() { "$AERODAQ" help | awk '/^Commands:/ {on = 1; next} on && NF {print $1} on && !NF {exit}'; }

test_version() {
	run_prog "$AERODAQ" --version
	status_is 0
	case "$out" in "aerodaq "[0-9]*.[0-9]*) ;; *) fail "version line '$out'";; esac
}

test_help_lists_every_command() {
	run_prog "$AERODAQ" help
	status_is 0
	local c
	for c in calibrate damping db devices fire inertia predict rig swing thrust; do
		output_contains "  $c "
	done
}

test_no_arguments_is_a_usage_error() {
	run_prog "$AERODAQ"
	status_is 2
	error_contains "Usage: aerodaq COMMAND"
}

test_unknown_command() {
	run_prog "$AERODAQ" frobnicate
	status_is 2
	error_contains "no such command 'frobnicate'"
	run_prog "$AERODAQ" help frobnicate
	status_is 2
}

test_every_command_has_help_and_a_man_page() {
	local c n=0
	for c in $(commands); do
		n=$((n + 1))
		run_prog "$AERODAQ" help "$c"
		status_is 0
		[ -n "$out" ] || fail "'aerodaq help $c' printed nothing"
		run_prog "$AERODAQ" "$c" --help
		status_is 0
		case "$out" in *Usage:*|*usage:*) ;; *) fail "'aerodaq $c --help' has no Usage line";; esac
		[ -s "$TOP/docs/man/aerodaq-$c.1" ] || fail "no manual page docs/man/aerodaq-$c.1"
		if [ -s "$TOP/docs/man/aerodaq-$c.1" ] && command -v groff >/dev/null; then
			groff -man -Tutf8 -ww -z "$TOP/docs/man/aerodaq-$c.1" 2>"$TMP/groff" ||
				fail "groff rejects aerodaq-$c.1"
			[ -s "$TMP/groff" ] && fail "groff warns on aerodaq-$c.1: $(head -2 "$TMP/groff")"
		fi
	done
	[ "$n" -ge 10 ] || fail "only $n commands registered"
}

test_make_install_honours_prefix_and_destdir() {
	local dest="$TMP/dest"
	make -s -C "$TOP" install DESTDIR="$dest" PREFIX=/opt/aerodaq SANITIZE="${AERODAQ_SANITIZE:-}" \
		>"$TMP/make.log" 2>&1 || { fail "make install failed: $(tail -3 "$TMP/make.log")"; return; }
	[ -x "$dest/opt/aerodaq/bin/aerodaq" ] || fail "no bin/aerodaq under DESTDIR/PREFIX"
	[ -s "$dest/opt/aerodaq/share/man/man1/aerodaq-thrust.1" ] || fail "no man page installed"
	ls "$dest"/opt/aerodaq/share/aerodaq/rigs/*.rig >/dev/null 2>&1 || fail "no rigs installed"
	run_prog "$dest/opt/aerodaq/bin/aerodaq" --version
	status_is 0
}

run_tests
