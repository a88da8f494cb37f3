#!/bin/sh
# guest-tests.sh - runs inside the check-comedi guest, against comedi_test
# attached as /dev/comedi0 with AMP_UV / PERIOD_US. Each check prints one
# "PASS name: detail" or "FAIL name: why" line (the host greps them).
# aerodaq itself is under test: no separate test program.
MODE=${1:-check}
AMP_UV=2500000		# attached amplitude, microvolts
PERIOD_US=40000		# attached period, microseconds
DEV=/dev/comedi0
URI=comedi:$DEV
DIO_DEV=/dev/comedi1	# comedi_parport on qemu's parallel port
PARPORT_BASE=0x378	# the first ISA parallel port of qemu's pc machine
W=/tmp/w
mkdir -p $W
cd /vm || exit 1

pass() { echo "PASS $*"; }
fail() { echo "FAIL $*"; }
now() { cut -d' ' -f1 /proc/uptime; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

if ! comedi_config $DEV comedi_test $AMP_UV,$PERIOD_US; then
	fail "setup: comedi_config $DEV comedi_test $AMP_UV,$PERIOD_US"
	exit 0
fi
PARPORT_OK=
if comedi_config $DIO_DEV comedi_parport $PARPORT_BASE; then
	PARPORT_OK=1
else
	fail "setup: comedi_config $DIO_DEV comedi_parport $PARPORT_BASE"
fi

if [ "$MODE" = bench ]; then
	. /vm/guest-bench.sh
	exit 0
fi

# ---- (4) aerodaq devices reports the board ----------------------------
check_devices() {
	aerodaq devices $URI > $W/dev.txt 2> $W/dev.err
	rc=$?
	aerodaq devices $URI --json > $W/dev.json 2>> $W/dev.err
	rcj=$?
	aerodaq devices > $W/list.txt 2>> $W/dev.err
	if [ $rc != 0 ] || [ $rcj != 0 ]; then
		fail "devices: exit $rc/$rcj: $(head -2 $W/dev.err)"; return
	fi
	for want in "board: comedi_test" "driver: comedi_test" "subdevices: 2" \
		"subdevice 0: ai, 8 channels, maxdata 65535" "subdevice 1: ao, 8 channels" \
		"0: -10..10 V  1: -5..5 V" "streaming: input" ; do
		grep -qF "$want" $W/dev.txt || { fail "devices: text lacks '$want'"; cat $W/dev.txt; return; }
	done
	grep -q '"board":[[:space:]]*"comedi_test"' $W/dev.json &&
		grep -q '"type":[[:space:]]*"ai"' $W/dev.json &&
		grep -q '"read":[[:space:]]*true' $W/dev.json ||
		{ fail "devices: JSON lacks board/ai/read"; return; }
	grep -q "comedi:$DEV  board comedi_test" $W/list.txt ||
		{ fail "devices: the list lacks $DEV"; cat $W/list.txt; return; }
	# A missing node and a bad range are refused with the key to fix.
	aerodaq devices comedi:/dev/comedi3 > /dev/null 2> $W/miss.err
	[ $? != 0 ] && grep -q 'comedi3' $W/miss.err ||
		{ fail "devices: /dev/comedi3 (unattached) was not refused: $(cat $W/miss.err)"; return; }
	# Rig errors against the real board name the key to fix (exit 2).
	sed 's/^range = 0/range = 7/' /vm/waves.rig > $W/badrange.rig
	aerodaq fire --rig $W/badrange.rig -o $W/bad1.csv -q > /dev/null 2> $W/bad1.err
	rc=$?
	[ $rc = 2 ] && grep -q 'range = 7: subdevice 0 has 2 ranges (0..1)' $W/bad1.err ||
		{ fail "devices: range 7 gave exit $rc: $(cat $W/bad1.err)"; return; }
	sed 's/^rate_hz = 1000$/rate_hz = 300000/' /vm/waves.rig > $W/badrate.rig
	aerodaq fire --rig $W/badrate.rig -o $W/bad2.csv -q > /dev/null 2> $W/bad2.err
	rc=$?
	[ $rc = 2 ] && grep -q 'rate_hz = 300000: not achievable with 3 channels' $W/bad2.err ||
		{ fail "devices: 300 kHz x 3 gave exit $rc: $(cat $W/bad2.err)"; return; }
	[ ! -e $W/bad1.csv ] && [ ! -e $W/bad2.csv ] || { fail "devices: a refused rig left a run file"; return; }
	pass "devices: board comedi_test, 2 subdevices (ai 8 ch, ao 8 ch), ranges +-10/+-5 V, streaming ai; range 7 and 300 kHz x 3 refused naming the key"
}

# ---- the device conformance body of tests/unit/test_device.c -----------
# on comedi_test, one check per run (the body needs no fixtures this way):
# what the board can do must pass, what it cannot (the sim's fire command
# and static load) must be refused, which the body reports as SKIP.
check_conformance() {
	local c got bad= summary=
	for c in stream describe read_single output fire load; do
		AERODAQ_CONFORMANCE_URI=$URI AERODAQ_CONFORMANCE_CHANNELS=2 \
			test_device conformance_env_$c > $W/conf-$c.out 2>&1
		got=$(grep -E "^(PASS|SKIP|FAIL) conformance_env_$c" $W/conf-$c.out | cut -d' ' -f1)
		case $c:$got in
		stream:PASS|describe:PASS|read_single:PASS|output:PASS|fire:SKIP|load:SKIP)
			summary="$summary $c:$got" ;;
		*) bad="$bad $c:${got:-none}($(grep -v '^PASS' $W/conf-$c.out | head -3 | tr '\n' ' '))" ;;
		esac
	done
	if [ -z "$bad" ]; then
		pass "conformance: test_device's body on $URI:$summary"
	else
		fail "conformance:$bad"
	fi
}

t0=$(now); check_devices; echo "INFO time devices: $(since $t0) s"
t0=$(now); check_conformance; echo "INFO time conformance: $(since $t0) s"
if [ -x /vm/guest-acq.sh ] || [ -f /vm/guest-acq.sh ]; then
	. /vm/guest-acq.sh
else
	for c in counted continuous overrun igniter; do
		fail "$c: not run (guest-acq.sh missing)"
	done
fi

# A sanitizer build (AERODAQ=build-san/aerodaq scripts/check-comedi.sh)
# reports into the stderr files above: any report is a failure.
if grep -l 'ERROR: AddressSanitizer\|runtime error:\|ERROR: LeakSanitizer' $W/* 2>/dev/null; then
	fail "sanitizer: reports in $(grep -l 'Sanitizer\|runtime error:' $W/* | tr '\n' ' ')"
	grep -h -A5 'Sanitizer\|runtime error:' $W/* | head -20
fi
