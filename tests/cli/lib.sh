# lib.sh - helpers for the command-line tests (libgpiod's gpio-tools-test
# habit): run_prog runs a command capturing stdout, stderr and status;
# the check_* functions report and count. Each tests/cli/test_*.sh sources
# this, defines test_NAME functions and ends with `run_tests`.
# Output lines are "PASS name" / "FAIL name: why", as the C tests print.

set -u
TOP=${AERODAQ_SRCDIR:-$(cd "$(dirname "$0")/../.." && pwd)}
AERODAQ=${AERODAQ:-$TOP/build/aerodaq}
TMP=$(mktemp -d /tmp/aerodaq-cli-XXXXXX)
trap 'rm -rf "$TMP"' EXIT
export AERODAQ_DB="$TMP/default.db"	# never touch the user's database

out=; err=; status=0
_failed=0

run_prog() {
	"$@" >"$TMP/out" 2>"$TMP/err"
	status=$?
	out=$(cat "$TMP/out")
	err=$(cat "$TMP/err")
}

fail() {
	_failed=1
	echo "  ${FUNCNAME[1]}: $*"
	if [ -n "$err" ]; then echo "  stderr: $(echo "$err" | head -5)"; fi
}

status_is() { [ "$status" -eq "$1" ] || fail "exit status $status, want $1"; }
output_contains() { case "$out" in *"$1"*) ;; *) fail "stdout lacks '$1'";; esac; }
error_contains() { case "$err" in *"$1"*) ;; *) fail "stderr lacks '$1'";; esac; }
output_is() { [ "$out" = "$1" ] || fail "stdout is '$out', want '$1'"; }

# skip REASON: the calling test is skipped (its independent truth is absent
# here); it prints "SKIP name: REASON" instead of PASS. Return right after.
skip() { _skipped="$*"; }

run_tests() {
	local t any=0
	for t in $(declare -F | awk '{print $3}' | grep '^test_'); do
		_failed=0; _skipped=
		"$t"
		if [ "$_failed" -ne 0 ]; then echo "FAIL ${t#test_}"; any=1
		elif [ -n "$_skipped" ]; then echo "SKIP ${t#test_}: $_skipped"
		else echo "PASS ${t#test_}"; fi
	done
	exit $any
}
