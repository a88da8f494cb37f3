#!/usr/bin/env bash
# test_db_hostile.sh - `aerodaq db` against hostile and unlucky input:
# names that look like ids, quotes and bad bytes in names, absurd numbers,
# edits that would break a record, a read-only directory, a damaged file.
# Every refusal exits 2 (bad input) or 1 (the system) with a message that
# names the cause; nothing is half-written.
. "$(dirname "$0")/lib.sh"

SEED=$TOP/fixtures/db/seed000.ini
EXCERPT=$TOP/fixtures/db/thrustcurve-excerpt.json

db() { run_prog "$AERODAQ" db --db "$TMP/h.db" "$@"; }

test_names_that_look_like_ids_are_refused() {
	rm -f "$TMP/h.db"*
	db add-vehicle Alpha
	status_is 0
	db add-vehicle '#5'
	status_is 2
	error_contains "may not begin with '#'"
	db add-vehicle ' #1'
	status_is 2
	db edit vehicle Alpha 'name=#1'
	status_is 2
	db add-motor Club '#7'
	status_is 2
	printf '[vehicle]\nname = #5\n' >"$TMP/ids.ini"
	db import "$TMP/ids.ini"
	status_is 2
	error_contains "ids.ini:2:"
	db list vehicles --json
	[ "$(echo "$out" | grep -c '"name"')" = 1 ] || fail "vehicles: $out"
	# "#1" is an id, never a name: it removes vehicle 1, the one called Alpha
	db remove vehicle '#1'
	status_is 0
	db list vehicles --json
	output_is "[]"
}

# A database written before the rule: "#1" is a name and another's id.
test_a_stored_name_like_an_id_is_not_removed_by_mistake() {
	rm -f "$TMP/h.db"*
	db add-vehicle Alpha
	db add-vehicle Beta
	sqlite3 "$TMP/h.db" "UPDATE vehicles SET name = '#1' WHERE name = 'Beta'" || { fail sqlite3; return; }
	db remove vehicle '#1'
	status_is 2
	error_contains "ambiguous"
	error_contains "vehicle #2"
	db list vehicles --json
	[ "$(echo "$out" | grep -c '"name"')" = 2 ] || fail "a vehicle was removed: $out"
}

# Quotes, backquotes and $( ) are data: stored and shown as they are.
test_quotes_and_backquotes_are_data() {
	rm -f "$TMP/h.db"* "$TMP/PWN"
	local name='Bob'\''s `touch PWN` $(touch PWN) "Rocket"'
	(cd "$TMP" && "$AERODAQ" db --db "$TMP/h.db" add-vehicle "$name" "note=it's \`rm\`" >/dev/null) ||
		fail "add-vehicle refused quotes"
	pushd "$TMP" >/dev/null || return
	run_prog "$AERODAQ" db --db "$TMP/h.db" show vehicle "$name"
	popd >/dev/null || return
	status_is 0
	output_contains "$name"
	[ ! -e "$TMP/PWN" ] || fail "a name ran a command"
	# control characters and bytes that are not UTF-8 are refused
	db add-vehicle "$(printf 'two\nlines')"
	status_is 2
	error_contains "control character"
	db add-vehicle "$(printf 'bad \377 byte')"
	status_is 2
	error_contains "not UTF-8"
}

test_absurd_numbers_are_refused() {
	rm -f "$TMP/h.db"*
	db add-vehicle Big diameter_m=1e308
	status_is 2
	error_contains "out of range"
	db add-vehicle Big length_m=nan
	status_is 2
	db add-vehicle Big empty_mass_kg=-1
	status_is 2
	printf '[{"manufacturer": "Club", "designation": "G1",\n  "diameter": 1e300}]\n' >"$TMP/big.json"
	db import "$TMP/big.json"
	status_is 2
	error_contains "big.json:1:"
	db summary --json
	output_contains '"vehicles":	0'
	output_contains '"motors":	0'
}

# db show prints every digit it is asked for, whatever the number's size.
test_show_does_not_cut_numbers() {
	rm -f "$TMP/h.db"*
	db add-vehicle Wide
	# written by another program: 2^1000 is no vehicle's inertia, but it is in
	# the file; 2^50 multiplied 20 times is exact in binary floating point
	local e want
	e=$(printf '1125899906842624.0%.0s*' $(seq 20))
	sqlite3 "$TMP/h.db" "UPDATE vehicles SET inertia_kgm2 = ${e%\*}" || { fail sqlite3; return; }
	# bc computes the same number independently, every digit
	want=$(echo '2^1000' | BC_LINE_LENGTH=0 bc)
	[ ${#want} -eq 302 ] || { fail "bc: $want"; return; }
	db show vehicle Wide
	status_is 0
	output_contains "I_L $want.000000 kg m^2"
}

test_edits_that_would_break_a_record_are_refused() {
	rm -f "$TMP/h.db"*
	db import "$SEED"
	db edit flight '#1' vehicle=nosuch
	status_is 2
	error_contains "'nosuch'"
	db list flights --json
	output_contains '"vehicle":	"Hypersonic 2300"'
	db edit flight '#1' vehicle=Swift
	status_is 0
	db show vehicle Swift --json
	[ "$(echo "$out" | grep -c '"motor":')" = 2 ] || fail "the flight did not move: $out"
	db import "$EXCERPT"
	db edit motor "AeroTech I65W" prop_mass_kg=5
	status_is 2
	error_contains "exceeds the total mass"
	db show "AeroTech I65W" --json
	output_contains '"prop_mass_kg":	0.3697'
	db add-flight Swift G40 date=not-a-date
	status_is 2
	error_contains "ISO 8601"
}

test_records_file_rules() {
	rm -f "$TMP/h.db"*
	printf '[vehicle]\nname = A\nname = B\n' >"$TMP/dup.ini"
	db import "$TMP/dup.ini"
	status_is 2
	error_contains "dup.ini:3:"
	error_contains "line 2"
	printf '[vehicle]\nname = A\n[flight]\nvehicle = A\nmotor = G40\ndate = not-a-date\n' >"$TMP/date.ini"
	db import "$TMP/date.ini"
	status_is 2
	error_contains "date.ini:6:"
	printf '\357\273\277[vehicle]\nname = With BOM\n' >"$TMP/bom.ini"
	db import "$TMP/bom.ini"
	status_is 0
	output_contains "1 vehicles"
	printf '\357\273\277[{"manufacturer": "Club", "designation": "G2"}]\n' >"$TMP/bom.json"
	db import "$TMP/bom.json"
	status_is 0
	output_contains "1 motors added"
}

# A directory the user may not write is said to be one, not "corrupt".
test_read_only_places_are_named_as_such() {
	if [ "$(id -u)" -eq 0 ]; then
		command -v setpriv >/dev/null 2>&1 || { skip "root without setpriv: no user to be"; return; }
		as_user() { setpriv --reuid=65534 --regid=65534 --clear-groups "$@"; }
	else
		as_user() { "$@"; }
	fi
	chmod 755 "$TMP"
	rm -rf "$TMP/ro"
	mkdir "$TMP/ro"
	"$AERODAQ" db --db "$TMP/ro/x.db" import "$SEED" >/dev/null || { fail "import"; return; }
	chmod 555 "$TMP/ro"
	[ "$(id -u)" -eq 0 ] || chmod 444 "$TMP/ro/x.db"
	run_prog as_user "$AERODAQ" db --db "$TMP/ro/x.db" list vehicles
	status_is 1
	error_contains "directory $TMP/ro is not writable"
	case "$err" in *corrupt*) fail "called corrupt" ;; esac
	run_prog as_user "$AERODAQ" db --db "$TMP/ro/x.db" add-vehicle Foo
	status_is 1
	error_contains "not writable"
	chmod 755 "$TMP/ro"
	# a read-only file in a writable directory: read, not written
	if [ "$(id -u)" -eq 0 ]; then chown 65534 "$TMP/ro"; fi
	chmod 444 "$TMP/ro/x.db"
	run_prog as_user "$AERODAQ" db --db "$TMP/ro/x.db" list vehicles
	status_is 0
	output_contains "Swift"
	run_prog as_user "$AERODAQ" db --db "$TMP/ro/x.db" add-vehicle Foo
	status_is 1
	error_contains "read-only for this user"
	chmod 755 "$TMP/ro"
}

# A damaged page: found by the import before it writes and by db check.
test_damaged_file_found_by_import_and_check() {
	rm -f "$TMP/d.db"*
	"$AERODAQ" db --db "$TMP/d.db" import "$EXCERPT" >/dev/null || { fail import; return; }
	head -c 4096 /dev/urandom | dd of="$TMP/d.db" bs=4096 seek=2 conv=notrunc 2>/dev/null
	cp "$TMP/d.db" "$TMP/d.copy"
	run_prog "$AERODAQ" db --db "$TMP/d.db" import "$SEED"
	status_is 2
	error_contains "not imported"
	error_contains "corrupt"
	cmp -s "$TMP/d.db" "$TMP/d.copy" || fail "the damaged file was written"
	run_prog "$AERODAQ" db --db "$TMP/d.db" check
	[ "$status" -ne 0 ] || fail "db check passed a damaged file"
	cmp -s "$TMP/d.db" "$TMP/d.copy" || fail "db check wrote the damaged file"
}

run_tests
