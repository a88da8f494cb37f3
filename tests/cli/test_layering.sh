#!/usr/bin/env bash
# The layering rules of STYLE.md §4-5, checked on the sources: only the
# comedi backend includes comedilib, only the spectrum code FFTW, only the
# store SQLite, only the plot code runs gnuplot (or any program); and the
# library modules never print to stdout/stderr (commands do).
. "$(dirname "$0")/lib.sh"
cd "$TOP" || exit 1

srcs() { ls common/*.c common/*.h daq/*.c daq/*.h analysis/*.c analysis/*.h; }
only() {	# only PATTERN FILE... : the files that match PATTERN are exactly these
	local pat=$1; shift
	local got want
	got=$(srcs | xargs grep -lE "$pat" | sort | tr '\n' ' ')
	want=$(printf '%s\n' "$@" | sort | tr '\n' ' ')
	[ "$got" = "$want" ] || fail "'$pat' in: $got (allowed: $want)"
}

test_only_the_comedi_backend_includes_comedilib() {
	only '#include <comedilib.h>' daq/comedi.c
}

test_only_the_spectrum_code_includes_fftw() {
	only '#include <fftw3.h>' analysis/spectrum.c
}

test_only_the_store_includes_sqlite() {
	only '#include <sqlite3.h>' analysis/store.c
}

test_only_the_plot_code_runs_programs() {
	only '\b(popen|execv|execvp|execlp|posix_spawn|posix_spawnp|system) *\(' analysis/plot.c
}

test_libraries_never_print() {
	local f hits
	for f in $(srcs | grep '\.c$' | grep -vE '/cmd_|daq/fire_arm\.c|common/(cli|aerodaq|log)\.c'); do
		hits=$(grep -nE '(^|[^a-z_])(printf|puts|putchar|perror) *\(|f(printf|puts|write) *\( *(stdout|stderr)' "$f")
		[ -z "$hits" ] || fail "$f prints: $hits"
	done
}

run_tests
