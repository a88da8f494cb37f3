#!/usr/bin/env bash
# The layers of docs/architecture.md, checked on the sources by rule:
#   common/ (base) -> common/format/ (file formats) -> daq/ (devices,
#   acquisition) -> analysis/ -> analysis/db/ (the database) ->
#   analysis/cmd/ (the command front ends)
# An include may point to its own layer or one below, never above; no
# include cycle among files; each outside library behind one module; the
# library (everything but the commands) never prints and never exits.
. "$(dirname "$0")/lib.sh"
cd "$TOP" || exit 1

# Layer of a path: its folder's rank (the deepest folder that has one).
layer() {
	case $1 in
	analysis/cmd/*) echo 5 ;;
	analysis/db/*) echo 4 ;;
	analysis/*) echo 3 ;;
	daq/*) echo 2 ;;
	common/format/*) echo 1 ;;
	common/*) echo 0 ;;
	*) echo -1 ;;
	esac
}
LAYER_DIRS="common common/format daq analysis analysis/db analysis/cmd"

srcs() { for d in $LAYER_DIRS; do ls "$d"/*.c "$d"/*.h 2>/dev/null; done; }
lib_srcs() { srcs | grep -v '^analysis/cmd/'; }
# "FILE INCLUDED" for every project include of every source.
edges() {
	local f
	for f in $(srcs); do
		sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$f" |
			while read -r inc; do echo "$f $inc"; done
	done
}

test_every_source_is_in_a_layer() {
	local f
	for f in $(git ls-files '*.c' '*.h' | grep -vE '^(tests|fixtures|scripts)/'); do
		[ "$(layer "$f")" -ge 0 ] || fail "$f is in no layer ($LAYER_DIRS)"
	done
}

test_includes_point_down() {
	local f inc lf li
	while read -r f inc; do
		[ -e "$inc" ] || { fail "$f includes $inc, which does not exist"; continue; }
		lf=$(layer "$f"); li=$(layer "$inc")
		[ "$li" -ge 0 ] || fail "$f includes $inc, outside the layers"
		[ "$li" -le "$lf" ] || fail "$f (layer $lf) includes $inc (layer $li): up"
	done < <(edges)
}

test_no_include_cycle() {
	# tsort prints the loop's members on stderr when there is one.
	local loops
	loops=$(edges | tsort 2>&1 >/dev/null)
	[ -z "$loops" ] || fail "include cycle: $(echo "$loops" | tr '\n' ' ')"
	# and none between folders: the folder graph of the same edges
	loops=$(edges | while read -r f inc; do
		a=${f%/*}; b=${inc%/*}; [ "$a" = "$b" ] || echo "$a $b"; done | sort -u |
		tsort 2>&1 >/dev/null)
	[ -z "$loops" ] || fail "folder cycle: $(echo "$loops" | tr '\n' ' ')"
}

# The rule fails on a planted violation (the check itself can fail).
test_the_rule_catches_an_upward_include() {
	[ "$(layer common/format/x.c)" -lt "$(layer daq/device.h)" ] ||
		fail "format is not below daq"
	[ "$(layer analysis/db/store.c)" -lt "$(layer analysis/cmd/cli.h)" ] ||
		fail "the database is not below the commands"
	printf 'a b\nb a\n' | tsort >/dev/null 2>&1 && fail "tsort does not see a loop"
	return 0
}

only() {	# only PATTERN FILE... : the sources that match PATTERN are exactly these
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

# Inside analysis/db/ the database is three layers of its own (store.h):
# the core (the file, schema, transactions: store_core*, store_sql.h,
# store_schema.c), the records above it, the importers above those, and
# store.h, the header the commands include, on top.
db_rank() {
	case ${1#analysis/db/} in
	store_core* | store_sql.h | store_schema.c) echo 0 ;;
	store_import* | store_export*) echo 2 ;;
	store.h) echo 3 ;;
	*) echo 1 ;;
	esac
}

test_only_the_database_core_includes_sqlite() {
	only '#include <sqlite3.h>' analysis/db/store_core_int.h
	local f
	for f in $(grep -l '"analysis/db/store_core_int.h"' $(srcs)); do
		case $f in analysis/db/store_core*) ;; *) fail "$f includes the core's SQLite header" ;; esac
	done
	return 0
}

test_database_layers_point_down() {
	local f inc
	while read -r f inc; do
		case $f/$inc in analysis/db/*/analysis/db/*) ;; *) continue ;; esac
		[ "$(db_rank "$inc")" -le "$(db_rank "$f")" ] ||
			fail "$f (database layer $(db_rank "$f")) includes $inc (layer $(db_rank "$inc")): up"
	done < <(edges)
	[ "$(db_rank analysis/db/store_core.c)" -lt "$(db_rank analysis/db/store_motor.c)" ] &&
		[ "$(db_rank analysis/db/store_motor.c)" -lt "$(db_rank analysis/db/store_import.c)" ] ||
		fail "the ranks do not order core < records < importers"
}

test_only_the_rse_reader_includes_expat() {
	only '#include <expat.h>' common/format/motor_rse.c
}

test_only_the_plot_code_runs_programs() {
	only '\b(popen|execv|execvp|execlp|posix_spawn|posix_spawnp|system) *\(' analysis/plot.c
}

# Libraries never print and never exit (STYLE.md §4): a rule over every
# library file, no exemptions. The child side of plot.c's fork ends with
# _exit, which is how a forked child must end; nothing else may.
test_libraries_never_print_or_exit() {
	local f hits
	for f in $(lib_srcs | grep '\.c$'); do
		hits=$(grep -nE '(^|[^a-z_])(printf|puts|putchar|perror|exit|abort) *\(|f(printf|puts|write|putc) *\( *[^,]*, *(stdout|stderr)\b|f(printf|puts) *\( *(stdout|stderr)|(^|[^a-z_])(stdout|stderr)\b' "$f" |
			grep -vE '^[0-9]+:[[:space:]]*(\*|/\*)')
		[ -z "$hits" ] || fail "$f prints or exits: $hits"
	done
}

test_commands_are_not_in_the_library() {
	local f
	for f in $(lib_srcs | grep '\.c$'); do
		grep -qE 'AD_COMMAND(_NAMED)?\(' "$f" && fail "$f registers a command"
	done
	return 0
}

# docs/architecture.md stays true to the code: every folder and file it
# names exists, and it names every layer's folder.
test_architecture_doc_names_what_exists() {
	local doc=docs/architecture.md p d
	[ -r "$doc" ] || { fail "$doc missing"; return; }
	for p in $(grep -oE '`[a-z_]+(/[a-z_]+)*(/|\.[ch]|\.sh)`' "$doc" | tr -d '`' | sort -u); do
		case $p in */) [ -d "$p" ] || fail "$doc names $p, which is gone" ;;
		*/*) [ -e "$p" ] || fail "$doc names $p, which is gone" ;;
		*) [ -n "$(for d in $LAYER_DIRS; do ls "$d/$p" 2>/dev/null; done)" ] ||
			fail "$doc names $p, which is in no layer" ;; esac
	done
	for d in $LAYER_DIRS; do
		grep -q "\`$d/\`" "$doc" || fail "$doc does not name the layer $d/"
	done
}

run_tests
