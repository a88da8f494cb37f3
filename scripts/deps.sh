#!/bin/sh
# deps.sh - installs what aerodaq needs, by group:
#   build    compilers' libraries: comedilib, FFTW, SQLite, GSL, cJSON, inih, nettle (SHA-256), pkg-config
#   runtime  gnuplot (plots; the numbers come out without it)
#   vm       qemu, busybox and cpio for `make check-comedi`
#   all      all of the above
# On Debian as root it runs `apt-get install --no-upgrade`; otherwise it
# prints the exact command to run. `deps.sh --check GROUP` only reports.
set -u

pkgs_build="libcomedi-dev libfftw3-dev libsqlite3-dev pkg-config libgsl-dev libcjson-dev libinih-dev nettle-dev"
pkgs_runtime="gnuplot-nox"
pkgs_vm="qemu-system-x86 busybox-static cpio libcomedi0"

check_only=0
if [ "${1:-}" = "--check" ]; then check_only=1; shift; fi
groups=${*:-build runtime}

want=""
for g in $groups; do
	case $g in
	build) want="$want $pkgs_build" ;;
	runtime) want="$want $pkgs_runtime" ;;
	vm) want="$want $pkgs_vm" ;;
	all) want="$want $pkgs_build $pkgs_runtime $pkgs_vm" ;;
	*) echo "deps.sh: unknown group '$g' (build, runtime, vm, all)" >&2; exit 2 ;;
	esac
done

missing=""
for p in $want; do
	if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'ok installed'; then
		missing="$missing $p"
	fi
done
[ -z "$missing" ] && exit 0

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
apt-get install -y --no-upgrade $missing >&2 || {
	apt-get update >&2 && apt-get install -y --no-upgrade $missing >&2
}
