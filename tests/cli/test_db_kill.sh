#!/usr/bin/env bash
# test_db_kill.sh - a SIGKILL at any moment of an import leaves a sound
# database holding whole batches (store_import.h): integrity_check ok, and
# either exactly what was there before, or exactly what a complete import
# leaves, or a part of it marked as an interrupted import, which importing
# the same file again completes to exactly what a complete import leaves.
# Runs on a generated file in the thrustcurve-db format (always) and on the
# real thrustcurve-db JSON when `make thrustcurve-db` fetched it.
. "$(dirname "$0")/lib.sh"

SEED=$TOP/fixtures/db/seed000.ini
TCDB=${AERODAQ_TCDB:-$TOP/build/thrustcurve-db/package/thrustcurve-db.json}

# gen_tcdb N POINTS > file: N motors of POINTS samples each, same schema.
gen_tcdb() {
	awk -v n="$1" -v p="$2" 'BEGIN {
		print "["
		for (i = 0; i < n; i++) {
			printf "  {\"manufacturer\": \"Synthetic Motors\", \"manufacturerAbbrev\": \"SYN\",\n"
			printf "   \"designation\": \"S%05dW\", \"commonName\": \"K%d\", \"impulseClass\": \"K\",\n", i, 100 + i
			printf "   \"diameter\": 54, \"length\": 400, \"delays\": \"6,10,14\", \"propWeightG\": 900,\n"
			printf "   \"totalWeightG\": 1500, \"avgThrustN\": 400, \"totImpulseNs\": 1600, \"burnTimeS\": 4,\n"
			printf "   \"certOrg\": \"Uncertified\", \"type\": \"reload\", \"samples\": ["
			for (k = 1; k <= p; k++)
				printf "[%.4f, %.3f]%s", k * 4.0 / p, (k == p ? 0 : 400 + (i % 7) + 50 * sin(k)), (k < p ? ", " : "")
			printf "]}%s\n", (i < n - 1 ? "," : "")
		}
		print "]"
	}'
}

# Everything a user could see, as text: counts and every record.
snapshot() {
	for what in motors vehicles flights tests; do
		"$AERODAQ" db --db "$1" list "$what" --json || return 1
	done
	"$AERODAQ" db --db "$1" summary --json | grep -v '"database"'
}

# designations DB: the motors' designations, sorted
designations() {
	"$AERODAQ" db --db "$1" list motors --json | jqr '.[].designation' "'\\n'.join(m['designation'] for m in d)" | sort
}

jqr() {
	if command -v jq >/dev/null 2>&1; then jq -r "$1"
	else python3 -c "import json,sys; d=json.load(sys.stdin); print(eval(sys.argv[1]))" "$2"; fi
}

# kill_during DB FILE: import FILE into copies of DB, SIGKILL at several
# fractions of the measured import time. Whatever the moment: a sound file
# that is the state before, the complete state, or a part of the complete
# state marked interrupted that a second import completes. At least two
# kills must land before the end.
kill_during() {
	local base=$1 file=$2 t0 t1 ms early=0 partial=0 frac pid st
	cp "$base" "$TMP/timing.db"
	t0=$(date +%s%N)
	"$AERODAQ" db --db "$TMP/timing.db" import "$file" >/dev/null 2>&1 || { fail "import of $file failed"; return; }
	t1=$(date +%s%N)
	ms=$(( (t1 - t0) / 1000000 ))
	snapshot "$base" >"$TMP/before" || { fail "snapshot"; return; }
	snapshot "$TMP/timing.db" >"$TMP/complete" || { fail "snapshot"; return; }
	designations "$TMP/timing.db" >"$TMP/complete.names"
	cmp -s "$TMP/before" "$TMP/complete" && { fail "the import changed nothing"; return; }
	for frac in 10 35 65 90; do
		rm -f "$TMP/k.db"*
		cp "$base" "$TMP/k.db"
		"$AERODAQ" db --db "$TMP/k.db" import "$file" >/dev/null 2>&1 &
		pid=$!
		sleep "$(awk -v m="$ms" -v f="$frac" 'BEGIN { printf "%.3f", m * f / 100000 }')"
		kill -9 $pid 2>/dev/null
		{ wait $pid; } 2>/dev/null	# no "Killed" line from bash
		st=$?
		run_prog "$AERODAQ" db --db "$TMP/k.db" check
		[ "$status" -eq 0 ] || fail "after kill at $frac %: check: $err"
		snapshot "$TMP/k.db" >"$TMP/after"
		if cmp -s "$TMP/complete" "$TMP/after"; then
			[ $st -eq 0 ] || [ $st -eq 137 ] || fail "import exited $st"
		elif [ $st -ne 137 ]; then
			fail "import exited $st and left a state that is not the complete one"
		elif cmp -s "$TMP/before" "$TMP/after"; then
			early=$((early + 1))
		else
			# whole batches of the complete import, marked interrupted
			partial=$((partial + 1))
			grep -q '"imports_incomplete":[[:space:]]*1' "$TMP/after" ||
				fail "kill at $frac % left records but no interrupted import"
			designations "$TMP/k.db" | comm -23 - "$TMP/complete.names" | grep -q . &&
				fail "kill at $frac % left motors a complete import does not have"
			run_prog "$AERODAQ" db --db "$TMP/k.db" import "$file"
			status_is 0
			output_contains "an interrupted import completed"
			snapshot "$TMP/k.db" >"$TMP/resumed"
			cmp -s "$TMP/complete" "$TMP/resumed" ||
				fail "kill at $frac %, imported again: not what a complete import leaves"
		fi
	done
	[ $((early + partial)) -ge 2 ] ||
		fail "only $((early + partial)) of 4 kills landed before the end of the ${ms} ms import"
}

test_sigkill_during_generated_import_leaves_whole_batches() {
	gen_tcdb 1200 40 >"$TMP/big.json"
	rm -f "$TMP/base.db"*
	"$AERODAQ" db --db "$TMP/base.db" import "$SEED" >/dev/null || fail "seed import"
	kill_during "$TMP/base.db" "$TMP/big.json"
}

if [ -r "$TCDB" ]; then
test_sigkill_during_thrustcurve_db_import_leaves_whole_batches() {
	rm -f "$TMP/base2.db"*
	"$AERODAQ" db --db "$TMP/base2.db" import "$SEED" >/dev/null || fail "seed import"
	kill_during "$TMP/base2.db" "$TCDB"
}
else
	echo "SKIP sigkill_during_thrustcurve_db_import_leaves_whole_batches: $TCDB absent (make thrustcurve-db)"
fi

run_tests
