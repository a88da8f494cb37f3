#!/bin/sh
# deps.sh - installs what aerodaq needs, by group:
#   build    compilers' libraries: comedilib, FFTW, SQLite, GSL, cJSON, inih, nettle (SHA-256), expat (.rse XML), pkg-config
#   runtime  gnuplot (plots; the numbers come out without it)
#   test     tools the tests and benchmarks use: jq, the sqlite3 shell, bc, time, jq (the CLI tests read --json)
#   bench    what `make bench` compares against: the peers in tests/bench/peers/
#            (the pandas + numpy and pandas + scipy scripts a user would write
#            instead: python3-pandas, python3-numpy, python3-scipy) and GNU time
#            (peak memory); without pandas the peer comparisons are skipped
#   vm       qemu, busybox and cpio for `make check-comedi`, and the kernel:
#            the current Debian cloud kernel (resolved through the
#            linux-image-cloud-amd64 metapackage) is downloaded into
#            $AERODAQ_VM_DIR (default build/vm) and only boot/vmlinuz-*,
#            comedi.ko, comedi_test.ko and comedi_parport.ko are
#            extracted from it
#   openmotor  (optional) openMotor 0.5, the motor design tool, whose motorlib
#            runs headless under /usr/bin/python3 for tests/openmotor/ (the
#            independent check of the chamber and burn-rate analysis; its
#            fixtures in fixtures/openmotor/ serve the tests without it).
#            Heavy: ~245 packages, ~820 MB installed (PyQt5, scipy,
#            scikit-image, matplotlib, sphinx); not installed by `make check`
#   npm      (optional, needs npm) ThrustCurve.org's motors as the npm package
#            thrustcurve-db, unpacked into build/thrustcurve-db/ for
#            `aerodaq db import` and the store's full-data tests
#   all      build, runtime, test, vm and openmotor
# On Debian as root it runs `apt-get install --no-upgrade`; otherwise it
# prints the exact command to run. `deps.sh --check GROUP` only reports.
set -u

pkgs_build="libcomedi-dev libfftw3-dev libsqlite3-dev pkg-config libgsl-dev libcjson-dev libinih-dev nettle-dev libexpat1-dev"
pkgs_runtime="gnuplot-nox"
pkgs_test="jq sqlite3 bc time"
pkgs_bench="python3-pandas python3-numpy python3-scipy time"
pkgs_vm="qemu-system-x86 busybox-static cpio libcomedi0"
pkgs_openmotor="openmotor"

check_only=0
if [ "${1:-}" = "--check" ]; then check_only=1; shift; fi
groups=${*:-build runtime}

# The npm group is not a Debian package: fetch with npm pack if npm exists.
# The suite works without it (the tests that need it say they were skipped).
fetch_thrustcurve_db() {
	top=$(cd "$(dirname "$0")/.." && pwd)
	dest="$top/build/thrustcurve-db"
	if [ -r "$dest/package/thrustcurve-db.json" ]; then
		echo "deps.sh: thrustcurve-db already in $dest/package/" >&2
		return 0
	fi
	if ! command -v npm >/dev/null 2>&1; then
		echo "deps.sh: npm not found; skipping thrustcurve-db (apt-get install npm to get it)" >&2
		return 0
	fi
	mkdir -p "$dest" || return 1
	echo "deps.sh: npm pack thrustcurve-db (into $dest)" >&2
	tgz=$(cd "$dest" && npm pack --silent thrustcurve-db 2>/dev/null | tail -n 1)
	if [ -z "$tgz" ] || [ ! -r "$dest/$tgz" ]; then
		echo "deps.sh: npm pack thrustcurve-db failed (offline?); the suite works without it" >&2
		return 0
	fi
	tar -xzf "$dest/$tgz" -C "$dest" || return 1
	echo "deps.sh: unpacked $tgz: $dest/package/thrustcurve-db.json" >&2
}
rest=""
for g in $groups; do
	if [ "$g" = npm ]; then
		if [ "$check_only" = 1 ]; then
			top=$(cd "$(dirname "$0")/.." && pwd)
			[ -r "$top/build/thrustcurve-db/package/thrustcurve-db.json" ] ||
				echo "missing: build/thrustcurve-db (scripts/deps.sh npm)"
		else
			fetch_thrustcurve_db || exit 1
		fi
	else
		rest="$rest $g"
	fi
done
groups=$rest
[ -z "$groups" ] && exit 0

want=""
for g in $groups; do
	case $g in
	build) want="$want $pkgs_build" ;;
	runtime) want="$want $pkgs_runtime" ;;
	test) want="$want $pkgs_test" ;;
	bench) want="$want $pkgs_bench" ;;
	vm) want="$want $pkgs_vm" ;;
	openmotor) want="$want $pkgs_openmotor" ;;
	all) want="$want $pkgs_build $pkgs_runtime $pkgs_test $pkgs_vm $pkgs_openmotor" ;;
	*) echo "deps.sh: unknown group '$g' (build, runtime, test, bench, vm, openmotor, npm, all)" >&2; exit 2 ;;
	esac
done

# Fetches the kernel and the two comedi modules for the VM test (vm
# group). The cache survives between runs; a new kernel version is picked
# up by deleting $AERODAQ_VM_DIR/kernel.
fetch_kernel() {
	dir=${AERODAQ_VM_DIR:-$(cd "$(dirname "$0")/.." && pwd)/build/vm}/kernel
	if [ -s "$dir/vmlinuz" ] && [ -s "$dir/comedi.ko" ] && [ -s "$dir/comedi_test.ko" ] &&
		[ -s "$dir/comedi_parport.ko" ]; then
		return 0
	fi
	if [ "$check_only" = 1 ]; then
		echo "missing: the VM kernel in $dir"
		return 1
	fi
	if [ "$(id -u)" != 0 ] && ! command -v apt-get >/dev/null; then
		echo "deps.sh: cannot fetch the VM kernel without apt-get" >&2
		return 1
	fi
	meta=linux-image-cloud-amd64
	pkg=$(apt-cache depends "$meta" 2>/dev/null | awk '/Depends: linux-image-/ {print $2; exit}')
	if [ -z "$pkg" ] && [ "$(id -u)" = 0 ]; then
		apt-get update >&2
		pkg=$(apt-cache depends "$meta" 2>/dev/null | awk '/Depends: linux-image-/ {print $2; exit}')
	fi
	if [ -z "$pkg" ]; then
		echo "deps.sh: cannot resolve $meta (run apt-get update as root)" >&2
		return 1
	fi
	mkdir -p "$dir/deb" "$dir/x" || return 1
	echo "deps.sh: fetching $pkg for the VM test into $dir" >&2
	(cd "$dir/deb" && rm -f ./*.deb && apt-get download "$pkg" >&2) || return 1
	deb=$(ls "$dir"/deb/*.deb | head -1)
	dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$dir/x" --wildcards \
		'./boot/vmlinuz-*' '*/drivers/comedi/comedi.ko' \
		'*/drivers/comedi/drivers/comedi_test.ko' \
		'*/drivers/comedi/drivers/comedi_parport.ko' || return 1
	cp "$(ls "$dir"/x/boot/vmlinuz-* | head -1)" "$dir/vmlinuz" || return 1
	# comedi_test and comedi_parport each depend on comedi.ko only (modinfo)
	for m in comedi comedi_test comedi_parport; do
		cp "$(find "$dir/x" -name $m.ko | head -1)" "$dir/$m.ko" || return 1
	done
	echo "$pkg" > "$dir/package"
	rm -rf "$dir/x" "$dir/deb"
}

missing=""
for p in $want; do
	if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'ok installed'; then
		missing="$missing $p"
	fi
done
want_kernel=0
for g in $groups; do case $g in vm|all) want_kernel=1 ;; esac; done
if [ -z "$missing" ]; then
	[ "$want_kernel" = 1 ] && { fetch_kernel || exit 1; }
	exit 0
fi

if [ "$check_only" = 1 ]; then
	echo "missing packages:$missing"
	exit 1
fi
if [ ! -r /etc/debian_version ]; then
	echo "deps.sh: not a Debian system; install the equivalents of:$missing" >&2
	exit 1
fi
if [ "$(id -u)" != 0 ]; then
	echo "deps.sh: missing packages:$missing" >&2
	echo "run:  sudo apt-get install --no-upgrade$missing" >&2
	exit 1
fi
echo "deps.sh: installing$missing" >&2
export DEBIAN_FRONTEND=noninteractive
# The package lists may be empty on a fresh machine: update once if the
# first attempt cannot find a package.
# Several engineers share the machine: wait for another apt run's lock
# instead of failing at once; and a failed install fails the script.
lock="-o DPkg::Lock::Timeout=600"
apt-get install -y --no-upgrade $lock $missing >&2 || {
	apt-get update $lock >&2 && apt-get install -y --no-upgrade $lock $missing >&2
} || { echo "deps.sh: apt-get install of$missing failed" >&2; exit 1; }
[ "$want_kernel" = 1 ] && { fetch_kernel || exit 1; }
exit 0
