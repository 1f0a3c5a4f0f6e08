#!/usr/bin/env bash
# How large a ROS 2 team this machine drives at 10 Hz without missed periods:
# `formation launch --ros2` of the swarm-grid scenario cut to N followers and
# 10 s, agents at the default 0.1 s period, simulated drivers publishing
# odometry at 20 Hz, with PER robots in each process (1: one process per
# robot). Prints, per run, the agents' missed periods and their largest tick
# lateness, from ros2.json. Everything — drivers, agents, the observer — runs
# on this machine.
#
#   examples/ros2-team-size.sh "25 50 100" 1
#   examples/ros2-team-size.sh "100 200 400" 50
set -euo pipefail
sizes=${1:-"25 50"}
per=${2:-1}
bin=${FORMATION_BIN:-target/release/formation}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for n in $sizes; do
  python3 - "$n" > "$work/team.toml" <<'PY'
import math, re, sys
n = int(sys.argv[1])
text = open("scenarios/swarm-grid.toml").read()
text = re.sub(r"^duration = .*$", "duration = 10.0", text, count=1, flags=re.M)
text = re.sub(r"^followers = .*$", f"followers = {n}", text, count=1, flags=re.M)
text = re.sub(r"^leaders = .*$", f"leaders = {math.ceil(math.sqrt(n))}", text, count=1, flags=re.M)
print(text)
print("[network]\nperiod = 0.1")
PY
  out="$work/run-$n"
  start=$(date +%s.%N)
  "$bin" launch "$work/team.toml" --ros2 --per-process "$per" --odom-rate 20 --wait 60 --quiet --out "$out"
  end=$(date +%s.%N)
  python3 - "$out/ros2.json" "$n" "$per" "$start" "$end" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
n, per = int(sys.argv[2]), int(sys.argv[3])
own = [a["own_clock"] for a in d["agents"].values()]
missed = sum(o["missed_periods"] for o in own)
late = max(o["max_tick_lateness"] for o in own)
print(f"robots {n + 1:5d}  per process {per:4d}  agents reporting {len(own):5d}  "
      f"missed periods {missed:5d}  largest lateness {1e3 * late:7.1f} ms  "
      f"rows {d['observed']['rows']}  wall {float(sys.argv[5]) - float(sys.argv[4]):.1f} s")
PY
done
