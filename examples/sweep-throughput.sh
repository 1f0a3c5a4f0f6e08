#!/bin/bash
# Sweep throughput on this machine: runs per second of a sweep of full
# paper-formation runs (300 s at dt = 1 ms each) at --jobs 1 and --jobs 2, and
# the time per run of a bare `formation run` of the same scenario, medians of
# REPEATS tries. The sweep's overhead per run is its time per run at --jobs 1
# minus the bare run's.
#
#   cargo build --release && examples/sweep-throughput.sh [target/release/formation] [REPEATS]
set -euo pipefail
bin=$(realpath "${1:-target/release/formation}")
repeats=${2:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
cat > sweep.toml <<'TOML'
base = "paper-formation"
[[axis]]
key = "estimator.alpha"
linspace = [5.0, 27.0, 12]
TOML
median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
# Seconds of a command's wall time.
seconds() { local t0 t1; t0=$(date +%s.%N); "$@" >/dev/null; t1=$(date +%s.%N); awk "BEGIN {print $t1 - $t0}"; }
for jobs in 1 2; do
  rate=$(for _ in $(seq "$repeats"); do
    rm -rf out
    "$bin" sweep sweep.toml --out out --jobs "$jobs" --no-figures | sed -n 's/.*(\([0-9.]*\) runs\/s.*/\1/p'
  done | median)
  echo "sweep of 12 paper-formation runs, --jobs $jobs: $rate runs/s (median of $repeats)"
  if [ "$jobs" = 1 ]; then per_run=$(awk "BEGIN {print 1 / $rate}"); fi
done
bare=$(for _ in $(seq "$repeats"); do
  seconds "$bin" run paper-formation --out bare --no-figures -q
done | median)
printf 'bare formation run paper-formation --no-figures: %.3f s (median of %s)\n' "$bare" "$repeats"
printf 'sweep overhead per run at --jobs 1: %.3f s\n' "$(awk "BEGIN {print $per_run - $bare}")"
