#!/usr/bin/env bash
# Instructions executed by the small-team path: `formation run paper-formation`
# shortened to 10 s (10 000 RK4 steps of 4 followers and the leader, metrics and
# output files, no figures), counted by valgrind's callgrind. Unlike a time, the
# count is the same whatever else the machine is doing, so it measures a change
# to the kernel on a noisy machine.
#
#     scripts/instructions.sh            # builds the release binary first
#     scripts/instructions.sh --top 15   # and the 15 costliest functions
#
# Needs valgrind (Debian: apt-get install valgrind).
set -euo pipefail
cd "$(dirname "$0")/.."
top=0
if [[ "${1:-}" == "--top" ]]; then top="${2:?--top needs a count}"; fi
command -v valgrind >/dev/null || { echo "instructions.sh: valgrind is not installed" >&2; exit 1; }
cargo build --release --quiet
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
valgrind --tool=callgrind --callgrind-out-file="$work/callgrind.out" \
  target/release/formation run paper-formation --set duration=10 --no-figures --quiet \
  --out "$work/run" 2>"$work/valgrind.log" ||
  { cat "$work/valgrind.log" >&2; exit 1; }
total="$(sed -n 's/^==[0-9]*== Collected : //p' "$work/valgrind.log")"
awk -v n="${total//,/}" 'BEGIN { printf "paper-formation, 10 s: %d instructions (%.1f M)\n", n, n / 1e6 }'
if (( top > 0 )); then
  callgrind_annotate "$work/callgrind.out" 2>/dev/null | grep -E '^ *[0-9,]+ \(' | sed -n "2,$((top + 1))p"
fi
