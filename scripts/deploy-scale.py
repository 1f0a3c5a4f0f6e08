#!/usr/bin/env python3
"""How large a team `formation launch` runs in real time on this machine.

For each team size, generates a swarm (followers on a grid, lattice links,
starting in formation), launches it at --rate 1 for DURATION seconds (one
process per robot and the world, on loopback), and prints the missed control
periods, the late agent messages and the command latency. A size "keeps up"
when no period is missed and no agent message is late.

    cargo build --release --features zenoh
    python3 scripts/deploy-scale.py 10 25 50 100
"""

import json
import pathlib
import subprocess
import sys
import tempfile

DURATION = 10.0
PERIOD = 0.02

SCENARIO = """name = "deploy-scale-{n}"
description = "{n} followers on a grid, for measuring a deployed team's timing"
duration = {duration}
dt = 0.005
sample = 0.5

[reference]
pose = [0.5, 1.0, "pi/4"]
v = "3.25 - 0.25*cos(0.24*t)"
omega = "0.1*cos(0.2*t)"

[leader]
pose = [0.5, 1.0, "pi/4"]
controller = "bioinspired"
gains = [0.5, 1.6, 2.0]

[estimator]
mode = "distributed"
xi = [1.0, 1.0, 1.0]
alpha = 20.0
beta = 5.0

[swarm]
followers = {n}
shape = "grid"
spacing = 1.5
topology = "grid"
initial = "formation"
estimate = "leader"
controller = "bioinspired"
gains = [2.0, 3.0, 5.0]

[network]
period = {period}
"""


def main(sizes):
    root = pathlib.Path(__file__).resolve().parent.parent
    program = root / "target" / "release" / "formation"
    print("followers  processes  missed periods  late messages  command latency median / p99 (ms)")
    for n in sizes:
        with tempfile.TemporaryDirectory() as tmp:
            tmp = pathlib.Path(tmp)
            scenario = tmp / "scale.toml"
            scenario.write_text(SCENARIO.format(n=n, duration=DURATION, period=PERIOD))
            out = tmp / "out"
            subprocess.run(
                [program, "launch", scenario, "--rate", "1", "--quiet", "--out", out],
                check=True,
            )
            d = json.loads((out / "summary.json").read_text())["deployment"]
            late = sum((r["agent"] or {}).get("late_messages", 0) for r in d["robots"])
            lat = d["command_latency"] or {}
            print(
                f"{n:>9}  {n + 2:>9}  {d['missed_periods']:>6} of {d['periods']:<6}"
                f"  {late:>13}  {lat.get('median_ms', float('nan')):.3f} / {lat.get('p99_ms', float('nan')):.3f}"
            )


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or [10, 25, 50, 100])
