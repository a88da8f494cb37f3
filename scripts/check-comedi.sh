#!/bin/sh
# check-comedi.sh - `make check-comedi`: the comedi backend against the
# kernel's own comedi_test driver, with no DAQ card, no KVM and no kernel
# modules on the host (reference/comedi.md).
#
#  1. scripts/deps.sh vm: qemu-system-x86, busybox-static, cpio, libcomedi0
#     and the Debian cloud kernel (vmlinuz, comedi.ko, comedi_test.ko,
#     comedi_parport.ko);
#  2. an initramfs with build/aerodaq and build/tests/test_device and
#     their shared libraries at their real paths (ldd), comedi_config,
#     busybox, portpeek (scripts/vm/portpeek.c, static), the rig files and
#     scripts of scripts/vm/, and /init;
#  3. boots it under qemu with software emulation (TCG) under `timeout`,
#     with the pc machine's parallel port at 0x378 (-parallel null: no
#     backend, the registers are enough); the guest loads the modules,
#     attaches comedi_test (/dev/comedi0) and comedi_parport (/dev/comedi1)
#     and runs aerodaq itself (scripts/vm/guest-tests.sh), printing
#     PASS/FAIL per check;
#  4. greps the serial log: exits non-zero on any FAIL or missing line.
#
#   scripts/check-comedi.sh            the checks (docs/hardware.md §6)
#   scripts/check-comedi.sh --bench    the benchmark (tests/bench/bench_comedi.sh)
set -u
TOP=$(cd "$(dirname "$0")/.." && pwd)
VM=${AERODAQ_VM_DIR:-$TOP/build/vm}
AERODAQ_BIN=${AERODAQ:-$TOP/build/aerodaq}
# the unit test whose device conformance body also runs in the guest
TEST_DEVICE_BIN=$(dirname "$AERODAQ_BIN")/tests/test_device
MODE=check
[ "${1:-}" = "--bench" ] && MODE=bench
# A hung guest must not hang CI: the whole boot is bounded.
VM_TIMEOUT=${AERODAQ_VM_TIMEOUT:-150}
VM_MEM=512M
# The benchmark keeps 10 s of 8-channel run files on the guest's tmpfs.
[ "$MODE" = bench ] && VM_TIMEOUT=${AERODAQ_VM_TIMEOUT:-400} && VM_MEM=2048M
export AERODAQ_VM_DIR=$VM

t0=$(date +%s)
echo "check-comedi: dependencies (scripts/deps.sh vm)"
"$TOP/scripts/deps.sh" vm || { echo "FAIL check-comedi: scripts/deps.sh vm failed"; exit 1; }
if [ ! -x "$AERODAQ_BIN" ]; then
	make -C "$TOP" -j2 >/dev/null || { echo "FAIL check-comedi: build failed"; exit 1; }
fi
if [ ! -x "$TEST_DEVICE_BIN" ]; then
	san=; case $TEST_DEVICE_BIN in */build-san/*) san=SANITIZE=1 ;; esac
	make -C "$TOP" -j2 $san "${TEST_DEVICE_BIN#$TOP/}" >/dev/null ||
		{ echo "FAIL check-comedi: cannot build $TEST_DEVICE_BIN"; exit 1; }
fi

K=$VM/kernel
ROOT=$VM/initramfs
rm -rf "$ROOT"
mkdir -p "$ROOT/bin" "$ROOT/sbin" "$ROOT/proc" "$ROOT/sys" "$ROOT/dev" "$ROOT/tmp" \
	"$ROOT/lib/modules" "$ROOT/vm" "$ROOT/etc"

# A binary and every shared library it needs, at the paths the dynamic
# loader will look for them: the real path, and the ldd path as a link to
# it (one copy: the guest unpacks every byte of the initramfs under TCG).
copy_with_libs() {
	src=$1 dst=$2
	mkdir -p "$ROOT$(dirname "$dst")"
	cp "$src" "$ROOT$dst" || return 1
	for lib in $(ldd "$src" | awk '/=> \// {print $3} /^[ \t]*\// {print $1}'); do
		real=$(readlink -f "$lib")
		if [ ! -e "$ROOT$real" ]; then
			mkdir -p "$ROOT$(dirname "$real")"
			cp -L "$lib" "$ROOT$real" || return 1
		fi
		if [ "$lib" != "$real" ] && [ ! -e "$ROOT$lib" ]; then
			mkdir -p "$ROOT$(dirname "$lib")"
			ln -s "$real" "$ROOT$lib" || return 1
		fi
	done
}
copy_with_libs "$AERODAQ_BIN" /bin/aerodaq || { echo "FAIL check-comedi: cannot copy aerodaq"; exit 1; }
copy_with_libs "$TEST_DEVICE_BIN" /bin/test_device || { echo "FAIL check-comedi: cannot copy test_device"; exit 1; }
copy_with_libs /usr/sbin/comedi_config /sbin/comedi_config ||
	{ echo "FAIL check-comedi: comedi_config missing (libcomedi0)"; exit 1; }
cp /bin/busybox "$ROOT/bin/busybox"
# static: no library of its own to copy
${CC:-gcc} -std=c11 -O2 -Wall -Wextra -Werror -static -o "$ROOT/bin/portpeek" \
	"$TOP/scripts/vm/portpeek.c" || { echo "FAIL check-comedi: cannot build portpeek"; exit 1; }
cp "$K/comedi.ko" "$K/comedi_test.ko" "$K/comedi_parport.ko" "$ROOT/lib/modules/"
cp "$TOP"/scripts/vm/*.rig "$TOP"/scripts/vm/*.sh "$TOP"/scripts/vm/*.awk "$ROOT/vm/" 2>/dev/null
cp "$TOP/scripts/vm/init" "$ROOT/init"
chmod +x "$ROOT/init" "$ROOT"/vm/*.sh
echo "$MODE" > "$ROOT/vm/mode"
(cd "$ROOT" && find . | cpio -o -H newc --quiet | gzip -1) > "$VM/initramfs.cpio.gz" ||
	{ echo "FAIL check-comedi: cannot pack the initramfs"; exit 1; }

LOG=$VM/serial-$MODE.log
echo "check-comedi: booting $(cat "$K/package" 2>/dev/null) under qemu (TCG), log $LOG"
timeout "$VM_TIMEOUT" qemu-system-x86_64 -accel tcg -cpu max -m $VM_MEM -smp 1 \
	-kernel "$K/vmlinuz" -initrd "$VM/initramfs.cpio.gz" \
	-append "console=ttyS0 panic=-1 quiet loglevel=3" \
	-nographic -no-reboot -nic none -parallel null </dev/null >"$LOG" 2>&1
qrc=$?
tr -d '\r' < "$LOG" > "$LOG.txt"
grep -E '^(PASS|FAIL|INFO|BENCH) ' "$LOG.txt"
if [ "$qrc" = 124 ]; then
	echo "FAIL check-comedi: the guest did not finish within $VM_TIMEOUT s (tail of $LOG follows)"
	tail -20 "$LOG.txt"
	exit 1
fi
if ! grep -q '^VM-DONE' "$LOG.txt"; then
	echo "FAIL check-comedi: the guest did not reach the end of its tests (tail of $LOG follows)"
	tail -30 "$LOG.txt"
	exit 1
fi
status=0
if [ "$MODE" = check ]; then
	# Every check must report, and pass.
	for c in counted continuous overrun devices conformance igniter igniter-dio; do
		if ! grep -q "^PASS $c:" "$LOG.txt"; then
			grep -q "^FAIL $c[:( ]" "$LOG.txt" || echo "FAIL $c: no result line from the guest"
			status=1
		fi
	done
fi
grep -q '^FAIL ' "$LOG.txt" && status=1
t1=$(date +%s)
if [ "$status" = 0 ]; then
	echo "check-comedi: all checks passed in $((t1 - t0)) s"
else
	echo "check-comedi: FAILED ($((t1 - t0)) s); serial log: $LOG"
fi
exit $status
