#!/usr/bin/env bash
# test_db_concurrent.sh - two processes at the database at once. A long
# import commits in batches, so `thrust --store` and `db add-vehicle` get
# in while it runs, and both complete; a writer that finds the database
# locked waits, says so on stderr, and only gives up after the wait limit
# ($AERODAQ_DB_WAIT_S), and then a measured result is not lost: `thrust
# --store` exits 1 and names the run file and the command that stores it.
. "$(dirname "$0")/lib.sh"

jqr() {
	if command -v jq >/dev/null 2>&1; then jq -r "$1"
	else python3 -c "import json,sys; d=json.load(sys.stdin); print(eval(sys.argv[1]))" "$2"; fi
}

# A static test as a foreign CSV: 50 N from 0.1 s to 2.0 s, 1 kHz.
static_csv() {
	echo "time_s,thrust_n"
	awk 'BEGIN { for (i = -500; i <= 3000; i++) { t = i / 1000.0; f = 0
		if (t > 0 && t < 0.1) f = 500 * t; else if (t >= 0.1 && t <= 2.0) f = 50
		else if (t > 2.0 && t < 2.1) f = 50 - 500 * (t - 2.0)
		printf "%.3f,%.4f\n", t, f } }'
}

# gen_eng N POINTS: N motors of POINTS points each, one file.
gen_eng() {
	awk -v n="$1" -v p="$2" 'BEGIN { for (i = 0; i < n; i++) {
		printf "; synthetic motor %d\nX%06dW 54 400 6-10-14 0.9 1.5 SYN\n", i, i
		for (k = 1; k <= p; k++) printf "%.4f %.3f\n", k * 4.0 / p, (k == p ? 0 : 400 + 50 * sin(k + i)) } }'
}

# hold_lock DB SECONDS: a process that holds the write lock for SECONDS;
# returns once it has it (its pid in $holder).
hold_lock() {
	rm -f "$TMP/held"
	sqlite3 "$1" "BEGIN IMMEDIATE;" ".shell touch '$TMP/held'; sleep $2" "COMMIT;" >/dev/null 2>&1 &
	holder=$!
	for _ in $(seq 100); do [ -e "$TMP/held" ] && return 0; sleep 0.05; done
	fail "the lock holder did not start"
}

test_writers_get_in_while_an_import_runs() {
	rm -f "$TMP/c.db"*
	gen_eng 20000 20 >"$TMP/big.eng"
	static_csv >"$TMP/f50.csv"
	"$AERODAQ" db --db "$TMP/c.db" summary >/dev/null
	"$AERODAQ" db --db "$TMP/c.db" import "$TMP/big.eng" >"$TMP/import.out" 2>&1 &
	local pid=$! running
	# wait for its first batch: the import is under way
	for _ in $(seq 200); do
		"$AERODAQ" db --db "$TMP/c.db" summary --json 2>/dev/null | grep -q '"imports_incomplete":	1' && break
		sleep 0.05
	done
	run_prog "$AERODAQ" thrust "$TMP/f50.csv" --store --motor "Club F50" --db "$TMP/c.db"
	status_is 0
	output_contains "stored"
	run_prog "$AERODAQ" db --db "$TMP/c.db" add-vehicle "Meanwhile"
	status_is 0
	kill -0 $pid 2>/dev/null && running=1 || running=0
	wait $pid || fail "import: $(cat "$TMP/import.out")"
	[ $running -eq 1 ] || { skip "the import ended before the writers (machine too fast for 20000 motors)"; return; }
	run_prog "$AERODAQ" db --db "$TMP/c.db" summary --json
	[ "$(echo "$out" | jqr .motors "d['motors']")" = 20001 ] || fail "motors: $out"
	[ "$(echo "$out" | jqr .vehicles "d['vehicles']")" = 1 ] || fail "vehicles: $out"
	[ "$(echo "$out" | jqr .static_tests "d['static_tests']")" = 1 ] || fail "tests: $out"
	[ "$(echo "$out" | jqr .imports_incomplete "d['imports_incomplete']")" = 0 ] || fail "incomplete: $out"
}

test_a_writer_waits_and_says_so() {
	rm -f "$TMP/w.db"*
	"$AERODAQ" db --db "$TMP/w.db" summary >/dev/null
	hold_lock "$TMP/w.db" 2.5
	local t0 t1
	t0=$(date +%s%N)
	run_prog "$AERODAQ" db --db "$TMP/w.db" add-vehicle Patient
	t1=$(date +%s%N)
	wait $holder
	status_is 0
	error_contains "waiting for another process to finish writing"
	[ $(( (t1 - t0) / 1000000 )) -ge 1500 ] || fail "returned after $(( (t1 - t0) / 1000000 )) ms: did not wait"
	run_prog "$AERODAQ" db --db "$TMP/w.db" show vehicle Patient
	status_is 0
}

test_a_failed_store_names_the_run_file_and_stores_later() {
	rm -f "$TMP/s.db"*
	static_csv >"$TMP/f50.csv"
	"$AERODAQ" db --db "$TMP/s.db" summary >/dev/null
	hold_lock "$TMP/s.db" 3
	AERODAQ_DB_WAIT_S=0.5 run_prog "$AERODAQ" thrust "$TMP/f50.csv" --store --motor "Club F50" \
		--db "$TMP/s.db"
	wait $holder
	status_is 1
	error_contains "gave up after"
	error_contains "NOT stored"
	error_contains "The run file $TMP/f50.csv is unchanged"
	error_contains "store it later with: aerodaq thrust $TMP/f50.csv --store --motor 'Club F50'"
	run_prog "$AERODAQ" db --db "$TMP/s.db" list tests --json
	output_is "[]"
	# the command it names stores the test
	run_prog "$AERODAQ" thrust "$TMP/f50.csv" --store --motor "Club F50" --db "$TMP/s.db"
	status_is 0
	run_prog "$AERODAQ" db --db "$TMP/s.db" summary --json
	[ "$(echo "$out" | jqr .static_tests "d['static_tests']")" = 1 ] || fail "tests: $out"
}

run_tests
