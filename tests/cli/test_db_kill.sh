#!/usr/bin/env bash
# test_db_kill.sh - a SIGKILL at any moment of an import leaves the
# database exactly as it was (one transaction): integrity_check ok,
# counts and every record unchanged. Runs on a generated file in the
# thrustcurve-db format (always) and on the real thrustcurve-db JSON
# when `make thrustcurve-db` fetched it.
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

# kill_during DB FILE: import FILE into copies of DB, SIGKILL at several
# fractions of the measured import time. A killed import must leave the
# database exactly as it was before, or (killed after its COMMIT, while
# exiting) exactly as a complete import leaves it: never anything in
# between. At least two kills must land before the commit.
kill_during() {
	local base=$1 file=$2 t0 t1 ms killed=0 frac pid st
	cp "$base" "$TMP/timing.db"
	t0=$(date +%s%N)
	"$AERODAQ" db --db "$TMP/timing.db" import "$file" >/dev/null 2>&1 || { fail "import of $file failed"; return; }
	t1=$(date +%s%N)
	ms=$(( (t1 - t0) / 1000000 ))
	snapshot "$base" >"$TMP/before" || { fail "snapshot"; return; }
	snapshot "$TMP/timing.db" >"$TMP/complete" || { fail "snapshot"; return; }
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
		if [ $st -eq 137 ]; then
			if cmp -s "$TMP/before" "$TMP/after"; then
				killed=$((killed + 1))
			elif ! cmp -s "$TMP/complete" "$TMP/after"; then
				fail "kill at $frac % of ${ms} ms left a half-written database"
			fi
		elif [ $st -ne 0 ]; then
			fail "import exited $st"
		elif ! cmp -s "$TMP/complete" "$TMP/after"; then
			fail "a complete import differs from the timing run's"
		fi
	done
	[ $killed -ge 2 ] || fail "only $killed of 4 kills landed before the commit of the ${ms} ms import"
}

test_sigkill_during_generated_import_leaves_db_unchanged() {
	gen_tcdb 1200 40 >"$TMP/big.json"
	rm -f "$TMP/base.db"*
	"$AERODAQ" db --db "$TMP/base.db" import "$SEED" >/dev/null || fail "seed import"
	kill_during "$TMP/base.db" "$TMP/big.json"
}

if [ -r "$TCDB" ]; then
test_sigkill_during_thrustcurve_db_import_leaves_db_unchanged() {
	rm -f "$TMP/base2.db"*
	"$AERODAQ" db --db "$TMP/base2.db" import "$SEED" >/dev/null || fail "seed import"
	kill_during "$TMP/base2.db" "$TCDB"
}
else
	echo "SKIP sigkill_during_thrustcurve_db_import: $TCDB absent (make thrustcurve-db)"
fi

run_tests
