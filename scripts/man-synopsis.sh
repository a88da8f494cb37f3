#!/usr/bin/env bash
# man-synopsis.sh - writes the SYNOPSIS section of every docs/man/aerodaq-CMD.1
# from the command's option table (`aerodaq CMD --synopsis`, analysis/cmd/cli_opt.c).
# Run it after changing an option table; tests/cli/test_options.sh fails
# while a page and its table disagree.
#   scripts/man-synopsis.sh [build/aerodaq]
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
aerodaq=${1:-$top/build/aerodaq}
for page in "$top"/docs/man/aerodaq-*.1; do
	cmd=${page##*/aerodaq-}
	cmd=${cmd%.1}
	syn=$("$aerodaq" "$cmd" --synopsis)
	tmp=$(mktemp "$page.XXXXXX")
	# the text through the environment: awk -v would read its backslashes as escapes
	SYN=$syn awk '
		/^\.SH SYNOPSIS$/ { print; print ENVIRON["SYN"]; skip = 1; next }
		skip && /^\.SH / { skip = 0 }
		!skip { print }' "$page" >"$tmp"
	cat "$tmp" >"$page"	# the page keeps its mode
	rm -f "$tmp"
done
