# guest-acq.sh - sourced by guest-tests.sh: the acquisition and igniter
# checks (1), (2), (3), (5). They need `aerodaq fire`.
if ! aerodaq help fire >/dev/null 2>&1; then
	for c in counted continuous overrun igniter; do
		fail "$c: aerodaq fire is not in this build"
	done
	return 0
fi
