#!/usr/bin/env bash
# bench_peers.sh - aerodaq beside what a user would run instead and beside
# the machine's ceiling, all measured in one run (docs/benchmarks.md):
#
#   thrust   `aerodaq thrust --json` on a 1 M-row run file against
#            peers/thrust_peer.py (pandas + numpy, the same reduction) and
#            against build/bench/linescan (read(2) + memchr of the line
#            ends: the least any reader of the file does); the 10 M-row
#            file against the 1 M-row one (cost linear in rows); peak
#            memory against the file's size.
#   damping  `aerodaq damping --json` on a 1 M-sample free decay (the run
#            file `aerodaq swing` writes, and its two-column form) against
#            peers/damping_peer.py (pandas + scipy curve_fit), at the same
#            zeta within its standard error.
#
# Times are wall clock, the best of BENCH_RUNS runs (5) for aerodaq and
# the ceiling and of BENCH_PEER_RUNS (3) for the peers, each a whole
# process (start-up and, for the peers, the Python imports included: what
# the user waits for); the CPU time (user + sys) of the same run beside
# it. Peak memory is GNU time's %M of one more run. Every figure is
# printed with its ratio to the peer or ceiling and "goal met" or "goal
# missed"; the script does not fail on a missed goal (a benchmark
# reports). It says so loudly when a peer's answer disagrees with
# aerodaq's (impulse beyond 0.1 %, zeta beyond its standard error): then
# the ratio compares different work. Without pandas the peers are skipped
# with a line saying so (scripts/deps.sh bench installs them).
set -u
TOP=${AERODAQ_SRCDIR:-$(cd "$(dirname "$0")/../.." && pwd)}
AERODAQ=${AERODAQ:-$TOP/build/aerodaq}
LINESCAN=${LINESCAN:-$(dirname "$AERODAQ")/bench/linescan}
# The peers need Debian's python3 (python3-pandas...), not another one
# that may come first on PATH.
PEER_PYTHON=${AERODAQ_PEER_PYTHON:-/usr/bin/python3}
PEERS=$TOP/tests/bench/peers
RUNS=${BENCH_RUNS:-5}
PEER_RUNS=${BENCH_PEER_RUNS:-3}
# Goals (docs/benchmarks.md)
GOAL_THRUST_PEER=20		# peer time / aerodaq time, at least
GOAL_THRUST_CEILING=3		# aerodaq time / linescan time, at most
GOAL_THRUST_LINEAR=11		# 10 M-row time / 1 M-row time, at most
GOAL_THRUST_RSS=1.5		# peak RSS / file size, at most
GOAL_DAMPING_PEER=20		# peer time / aerodaq time, at least
IMPULSE_REL_TOL=0.001		# the peer's impulse within 0.1 % of aerodaq's
T=$(mktemp -d /tmp/aerodaq-bench-XXXXXX)
trap 'rm -rf "$T"' EXIT

for x in "$AERODAQ" "$LINESCAN"; do
	[ -x "$x" ] || { echo "bench_peers.sh: $x not built (make bench builds it)" >&2; exit 1; }
done
command -v jq >/dev/null || { echo "bench_peers.sh: needs jq (scripts/deps.sh test)" >&2; exit 1; }
have_peers=0
if "$PEER_PYTHON" -c 'import pandas, numpy, scipy' 2>/dev/null; then
	have_peers=1
fi
have_gnu_time=0
[ -x /usr/bin/time ] && /usr/bin/time -f %M true 2>/dev/null && have_gnu_time=1

# ---- the files ---------------------------------------------------------
# The static test: sim:stand with the G80T of rigs/stand-50kgf.rig (noise
# and hum, no drift: over 1000 s a drift would hold the force above 5 % of
# the peak and make the whole record the burn), one channel (time_s,
# thrust_n, thrust_raw), 10 kHz, 1 s of pre-trigger, no burnout stop: the
# 1 M-row file is 100 s, the 10 M-row one 1000 s, the same burn in both.
cat >"$T/stand.rig" <<'EOF'
[rig]
name = bench stand (simulated)
device = sim:stand?motor=fixtures/motors/AeroTech_G80T.eng&noise_v=0.001&hum_v=0.002&seed=1&speed=max
rate_hz = 10000
pretrigger_s = 1
trigger = command
trigger_threshold = 0
max_duration_s = 1000
[channel thrust]
quantity = force
unit = N
channel = 0
aref = diff
cal_slope = 98.0665
cal_uncertainty = 0.05
EOF
# the free decay: bench_damping.sh's (10 releases at 10 kHz for 100 s)
sed 's/^rate_hz = .*/rate_hz = 10000/; s/^max_duration_s = .*/max_duration_s = 100/' \
	"$TOP/rigs/balance.rig" >"$T/balance.rig"
(
	cd "$TOP" || exit 1
	"$AERODAQ" fire -r "$T/stand.rig" -q --duration 100 -o "$T/thrust-1M.csv" &&
	"$AERODAQ" fire -r "$T/stand.rig" -q --duration 1000 -o "$T/thrust-10M.csv" &&
	"$AERODAQ" swing --rig "$T/balance.rig" -q -D 100 -o "$T/decay-run.csv" \
		-d 'sim:balance?releases=10&speed=max&turbulence_nm_rthz=2e-5&seed=3' &&
	"$AERODAQ" swing --from "$T/decay-run.csv" -o "$T/decay-two.csv"
) >"$T/make.log" 2>&1 || { echo "bench_peers.sh: making the run files failed:" >&2; cat "$T/make.log" >&2; exit 1; }

# ---- measuring -----------------------------------------------------------
# best N CMD...: "wall cpu" (s) of the fastest of N runs; its output in $T/out
TIMEFORMAT='%3R %3U %3S'
best() {
	local n=$1 i w u s bw=999999 bc=0
	shift
	for ((i = 0; i < n; i++)); do
		{ time "$@" >"$T/out.new" 2>"$T/err"; } 2>"$T/time" || {
			echo "bench_peers.sh: failed: $*" >&2; cat "$T/err" >&2; return 1; }
		read -r w u s <"$T/time"
		if awk -v w="$w" -v b="$bw" 'BEGIN { exit !(w < b) }'; then
			bw=$w
			bc=$(awk -v u="$u" -v s="$s" 'BEGIN { printf "%.3f", u + s }')
			mv "$T/out.new" "$T/out"	# the fastest run's output (the peers' phases)
		fi
	done
	echo "$bw $bc"
}
# rss CMD...: peak resident set, bytes
rss() {
	/usr/bin/time -f %M -o "$T/rss" "$@" >/dev/null 2>&1
	echo $(($(tail -1 "$T/rss") * 1024))
}
size_of() { stat -c %s "$1"; }
# calc EXPR: awk arithmetic on the shell's variables passed as -v
calc() { awk "BEGIN { printf \"%.6g\", $1 }"; }
verdict() { # verdict VALUE OP GOAL: "goal met" / "goal missed"
	if awk -v v="$1" -v g="$3" "BEGIN { exit !(v $2 g) }"; then echo "goal met"; else echo "goal missed"; fi
}
mb() { awk -v b="$1" 'BEGIN { printf "%.1f MB", b / 1e6 }'; }
jnum() { jq -r "$1" "$2"; }

la=$(cut -d' ' -f1-3 /proc/loadavg)
echo "bench_peers: $(date -u '+%Y-%m-%d %H:%M UTC'), load average $la, $(nproc) cores;" \
	"wall seconds, best of $RUNS (aerodaq, ceiling) and $PEER_RUNS (peers), CPU (user+sys) of that run in ()"
if [ $have_peers = 0 ]; then
	echo "  peers skipped: $PEER_PYTHON cannot import pandas, numpy and scipy" \
		"(scripts/deps.sh bench installs python3-pandas python3-numpy python3-scipy)"
fi

# ---- thrust ------------------------------------------------------------
f1=$T/thrust-1M.csv
f10=$T/thrust-10M.csv
rows1=$(grep -vc '^#' "$f1")
rows10=$(grep -vc '^#' "$f10")
s1=$(size_of "$f1")
s10=$(size_of "$f10")
echo "thrust, 1 M-row run file ($((rows1 - 1)) rows, $(mb "$s1")):"
read -r a_w a_c < <(best "$RUNS" "$AERODAQ" thrust --json "$f1") || exit 1
cp "$T/out" "$T/aerodaq-thrust.json"
read -r l_w l_c < <(best "$RUNS" "$LINESCAN" "$f1") || exit 1
printf '  %-34s %7.3f s (%.3f)\n' "aerodaq thrust --json" "$a_w" "$a_c"
if [ $have_peers = 1 ]; then
	read -r p_w p_c < <(best "$PEER_RUNS" "$PEER_PYTHON" "$PEERS/thrust_peer.py" --phases "$f1") || exit 1
	cp "$T/out" "$T/peer-thrust.json"
	r=$(calc "$p_w / $a_w")
	printf '  %-34s %7.3f s (%.3f)   peer / aerodaq = %.1fx   (goal >= %gx: %s)\n' \
		"peer: thrust_peer.py" "$p_w" "$p_c" "$r" "$GOAL_THRUST_PEER" \
		"$(verdict "$r" '>=' "$GOAL_THRUST_PEER")"
	read -r ph_i ph_r ph_x < <(jq -r '.phases_s | "\(.import) \(.read_csv) \(.reduction)"' "$T/peer-thrust.json")
	printf '  %-34s import %.3f s, read_csv %.3f s, reduction %.3f s; without the interpreter and imports: %.1fx\n' \
		"  the peer's own phases:" "$ph_i" "$ph_r" "$ph_x" "$(calc "($ph_r + $ph_x) / $a_w")"
fi
r=$(calc "$a_w / $l_w")
printf '  %-34s %7.3f s (%.3f)   aerodaq / ceiling = %.1fx   (goal <= %gx: %s)\n' \
	"ceiling: linescan (read + memchr)" "$l_w" "$l_c" "$r" "$GOAL_THRUST_CEILING" \
	"$(verdict "$r" '<=' "$GOAL_THRUST_CEILING")"
if [ $have_peers = 1 ]; then
	A=$T/aerodaq-thrust.json P=$T/peer-thrust.json
	ok=1
	line=""
	for k in total_impulse_ns window_impulse_ns average_thrust_n peak_thrust_n burn_time_s stand_frequency_hz; do
		va=$(jnum ".$k" "$A") vp=$(jnum ".$k" "$P")
		if [ "$va" = null ] || [ "$vp" = null ]; then
			line="$line$(printf '\n    %-20s aerodaq %s, peer %s' "$k" "$va" "$vp")"
			continue
		fi
		d=$(calc "($vp - $va) / $va")
		line="$line$(printf '\n    %-20s aerodaq %-12.7g peer %-12.7g peer - aerodaq %+.4f %%' "$k" "$va" "$vp" "$(calc "100 * $d")")"
		case $k in
		*impulse*) awk -v d="$d" -v t="$IMPULSE_REL_TOL" 'BEGIN { exit !(d <= t && d >= -t) }' || ok=0 ;;
		esac
	done
	if [ $ok = 1 ]; then
		echo "  agreement: the impulses within $(calc "100 * $IMPULSE_REL_TOL") %, the comparison holds:$line"
	else
		echo "  AGREEMENT FAILED: an impulse differs by more than $(calc "100 * $IMPULSE_REL_TOL") %;" \
			"the peer ratio above compares different answers:$line"
	fi
fi
echo "thrust, 10 M-row run file ($((rows10 - 1)) rows, $(mb "$s10")):"
read -r a10_w a10_c < <(best "$RUNS" "$AERODAQ" thrust --json "$f10") || exit 1
read -r l10_w l10_c < <(best "$RUNS" "$LINESCAN" "$f10") || exit 1
r=$(calc "$a10_w / $a_w")
printf '  %-34s %7.3f s (%.3f)   10 M / 1 M = %.2fx   (goal <= %gx: %s)\n' \
	"aerodaq thrust --json" "$a10_w" "$a10_c" "$r" "$GOAL_THRUST_LINEAR" \
	"$(verdict "$r" '<=' "$GOAL_THRUST_LINEAR")"
printf '  %-34s %7.3f s (%.3f)   10 M / 1 M = %.2fx; aerodaq / ceiling = %.1fx\n' \
	"ceiling: linescan" "$l10_w" "$l10_c" "$(calc "$l10_w / $l_w")" "$(calc "$a10_w / $l10_w")"
if [ $have_gnu_time = 1 ]; then
	echo "thrust, peak memory (GNU time %M) against the file's size:"
	for n in 1 10; do
		f=$T/thrust-${n}M.csv
		m=$(rss "$AERODAQ" thrust --json "$f")
		r=$(calc "$m / $(size_of "$f")")
		printf '  %-34s %9s = %.2fx the file (%s)   (goal <= %gx: %s)\n' "aerodaq, $n M rows" \
			"$(mb "$m")" "$r" "$(mb "$(size_of "$f")")" "$GOAL_THRUST_RSS" "$(verdict "$r" '<=' "$GOAL_THRUST_RSS")"
	done
	m=$(rss "$LINESCAN" "$f1")
	printf '  %-34s %9s = %.2fx the file\n' "ceiling: linescan, 1 M rows" "$(mb "$m")" "$(calc "$m / $s1")"
	if [ $have_peers = 1 ]; then
		m=$(rss "$PEER_PYTHON" "$PEERS/thrust_peer.py" "$f1")
		printf '  %-34s %9s = %.2fx the file\n' "peer, 1 M rows" "$(mb "$m")" "$(calc "$m / $s1")"
	fi
else
	echo "thrust, peak memory: skipped (needs GNU time as /usr/bin/time: scripts/deps.sh bench)"
fi

# ---- damping -----------------------------------------------------------
for form in run two; do
	f=$T/decay-$form.csv
	rows=$(grep -vc '^#' "$f")
	what=$([ $form = run ] && echo "the run file aerodaq swing writes, 7 columns" || echo "time_s,angle_deg")
	echo "damping, 1 M-sample free decay, 10 releases ($what: $((rows - 1)) rows, $(mb "$(size_of "$f")")):"
	read -r a_w a_c < <(best "$RUNS" "$AERODAQ" damping --json --inertia 9.1e-4 "$f") || exit 1
	cp "$T/out" "$T/aerodaq-damping.json"
	read -r l_w l_c < <(best "$RUNS" "$LINESCAN" "$f") || exit 1
	printf '  %-34s %7.3f s (%.3f)\n' "aerodaq damping --json" "$a_w" "$a_c"
	if [ $have_peers = 1 ]; then
		read -r p_w p_c < <(best "$PEER_RUNS" "$PEER_PYTHON" "$PEERS/damping_peer.py" --phases "$f") || exit 1
		cp "$T/out" "$T/peer-damping.json"
		r=$(calc "$p_w / $a_w")
		printf '  %-34s %7.3f s (%.3f)   peer / aerodaq = %.1fx   (goal >= %gx: %s)\n' \
			"peer: damping_peer.py" "$p_w" "$p_c" "$r" "$GOAL_DAMPING_PEER" \
			"$(verdict "$r" '>=' "$GOAL_DAMPING_PEER")"
		read -r ph_i ph_r ph_x < <(jq -r '.phases_s | "\(.import) \(.read_csv) \(.fits)"' "$T/peer-damping.json")
		printf '  %-34s import %.3f s, read_csv %.3f s, fits %.3f s; without the interpreter and imports: %.1fx\n' \
			"  the peer's own phases:" "$ph_i" "$ph_r" "$ph_x" "$(calc "($ph_r + $ph_x) / $a_w")"
	fi
	printf '  %-34s %7.3f s (%.3f)   aerodaq / ceiling = %.1fx   (no goal set)\n' \
		"ceiling: linescan (read + memchr)" "$l_w" "$l_c" "$(calc "$a_w / $l_w")"
	if [ $have_gnu_time = 1 ]; then
		m=$(rss "$AERODAQ" damping --json --inertia 9.1e-4 "$f")
		printf '  %-34s %9s = %.2fx the file   (no goal set)\n' "aerodaq peak memory" "$(mb "$m")" \
			"$(calc "$m / $(size_of "$f")")"
	fi
	if [ $have_peers = 1 ]; then
		A=$T/aerodaq-damping.json P=$T/peer-damping.json
		read -r za zsa fa fsa na < <(jq -r '.summary | "\(.damping_ratio) \(.damping_ratio_stderr) \(.natural_frequency_hz) \(.natural_frequency_stderr_hz) \(.n_releases)"' "$A")
		read -r zp zsp fp fsp np_ < <(jq -r '.summary | "\(.damping_ratio) \(.damping_ratio_stderr) \(.natural_frequency_hz) \(.natural_frequency_stderr_hz) \(.n_releases)"' "$P")
		dz=$(calc "$zp - $za")
		detail=$(printf 'zeta aerodaq %.5f +- %.5f, peer %.5f +- %.5f (peer - aerodaq = %+.2f standard errors); f_n aerodaq %.5f +- %.5f Hz, peer %.5f +- %.5f Hz (%+.2f); releases %s / %s' \
			"$za" "$zsa" "$zp" "$zsp" "$(calc "$dz / $zsa")" "$fa" "$fsa" "$fp" "$fsp" \
			"$(calc "($fp - $fa) / $fsa")" "$na" "$np_")
		if [ "$na" = "$np_" ] && awk -v d="$dz" -v s="$zsa" 'BEGIN { exit !(d <= s && d >= -s) }'; then
			echo "  agreement: the same zeta within its standard error, the comparison holds:"
		else
			echo "  AGREEMENT FAILED: zeta differs by more than its standard error (or the release count);" \
				"the peer ratio above compares different answers:"
		fi
		echo "    $detail"
	fi
done
exit 0
