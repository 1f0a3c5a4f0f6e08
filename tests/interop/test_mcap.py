"""`formation run --mcap`, read back by an independent MCAP reader.

Runs the binary named by `FORMATION_BIN` (skipped when unset), reads its
`run.mcap` with Python's `mcap` package (CRCs validated, every message read)
and checks it against the run's own `timeseries.csv`: the channels and
schemas, the summary's statistics, one message per row (per robot on `/tf`
and `/formation/commands`), the log times, and every value, row by row, to
the precision the CSV prints. The formation points, which the CSV does not
hold, are checked against the scenario's offsets and against `E`.

    FORMATION_BIN=target/release/formation python -m pytest tests/interop/test_mcap.py
"""

import csv
import json
import math
import os
import subprocess
import tomllib
from collections import defaultdict
from decimal import Decimal
from pathlib import Path

import pytest
from mcap.reader import make_reader

BIN = os.environ.get("FORMATION_BIN")
pytestmark = pytest.mark.skipif(not BIN, reason="FORMATION_BIN is not set")

REPO = Path(__file__).resolve().parents[2]

JSON_CHANNELS = {
    "/tf": "foxglove.FrameTransform",
    "/formation/commands": "formation.Command",
    "/formation/points": "foxglove.PosesInFrame",
    "/formation/estimates": "foxglove.PosesInFrame",
    "/formation/error": "formation.FormationError",
}


def run(out: Path, *args: str) -> str:
    """`formation run ARGS --mcap --out OUT --no-figures`; returns stdout."""
    done = subprocess.run(
        [BIN, "run", *args, "--mcap", "--out", str(out), "--no-figures"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    """The header and the rows, values kept as the text the CSV prints."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return list(reader.fieldnames), list(reader)


def read_mcap(path: Path):
    """The header, the summary, and every message as (schema, channel, message)."""
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        header = reader.get_header()
        summary = reader.get_summary()
        messages = list(reader.iter_messages(log_time_order=False))
    return header, summary, messages


def close(value: float, text: str, slack: float = 0.0) -> bool:
    """Whether `value` is the number the CSV prints as `text`, to the CSV's
    precision plus `slack`. The CSV prints each `f64` as the shortest decimal
    that reads back as the same `f64`, so its precision is the number itself:
    a value copied from the run must be equal, one computed from it within
    `slack`."""
    return abs(value - float(text)) <= slack


def wrap(angle: float) -> float:
    """`angle` wrapped into [−π, π)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def yaw(theta: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(theta / 2), math.cos(theta / 2))


def same_rotation(q: dict, theta_text: str) -> bool:
    """`q` is the yaw quaternion of the heading the CSV prints, to a few ulps
    (two libms' sine and cosine)."""
    expected = yaw(float(theta_text))
    got = (q["x"], q["y"], q["z"], q["w"])
    return all(abs(a - b) <= 1e-15 for a, b in zip(got, expected))


def followers_of(header: list[str]) -> list[int]:
    """The followers with columns of their own, in increasing number."""
    return sorted(
        {int(c[1:].split("_")[0]) for c in header if c.startswith("r") and c.endswith("_xhat")}
    )


class Log:
    """A run folder's `run.mcap` beside its `timeseries.csv`."""

    def __init__(self, out: Path):
        self.out = out
        self.header, self.rows = read_csv(out / "timeseries.csv")
        self.mcap_header, self.summary, self.messages = read_mcap(out / "run.mcap")
        self.followers = followers_of(self.header)
        self.frames = ["reference", "leader"] + [f"follower_{i}" for i in self.followers]
        self.prefix = {"reference": "ref", "leader": "r0"}
        self.prefix.update({f"follower_{i}": f"r{i}" for i in self.followers})
        self.by_topic = defaultdict(list)
        for schema, channel, message in self.messages:
            self.by_topic[channel.topic].append((message, json.loads(message.data)))

    def check_file(self, team: bool):
        """Channels, schemas, statistics, counts and log times."""
        assert self.mcap_header.library.startswith("formation-mcap ")
        expected = dict(JSON_CHANNELS)
        if not self.followers:
            del expected["/formation/points"], expected["/formation/estimates"]
        if not team:
            del expected["/formation/error"]
        channels = self.summary.channels.values()
        assert {c.topic for c in channels} == set(expected)
        for c in channels:
            schema = self.summary.schemas[c.schema_id]
            assert c.message_encoding == "json"
            assert (schema.name, schema.encoding) == (expected[c.topic], "jsonschema")
            assert json.loads(schema.data)["title"] == schema.name
        for schema in self.summary.schemas.values():
            if schema.name.startswith("foxglove."):
                # The Foxglove schema as vendored, byte for byte.
                vendored = REPO / "crates/formation-mcap/schemas" / (schema.name[9:] + ".json")
                assert schema.data == vendored.read_bytes()
        assert all(c.compression == "zstd" for c in self.summary.chunk_indexes)
        assert self.summary.chunk_indexes, "chunked"

        rows, frames = len(self.rows), len(self.frames)
        per_row = {"/tf": frames, "/formation/commands": frames}
        counts = {topic: len(m) for topic, m in self.by_topic.items()}
        assert counts == {topic: rows * per_row.get(topic, 1) for topic in expected}
        stats = self.summary.statistics
        assert stats.message_count == len(self.messages)
        by_id = {c.id: c.topic for c in channels}
        assert {by_id[i]: n for i, n in stats.channel_message_counts.items()} == counts
        assert stats.channel_count == len(expected)
        assert stats.message_start_time == 0
        assert stats.message_end_time == self.ns(self.rows[-1]["t"])

        # Every topic's k-th row (robot) is logged at the CSV's k-th t.
        for topic, messages in self.by_topic.items():
            n = per_row.get(topic, 1)
            for k, row in enumerate(self.rows):
                t = self.ns(row["t"])
                for message, data in messages[k * n : (k + 1) * n]:
                    assert message.log_time == t and message.publish_time == t
                    if "timestamp" in data:
                        stamp = data["timestamp"]
                        assert stamp["sec"] * 10**9 + stamp["nsec"] == t

    @staticmethod
    def ns(t: str) -> int:
        """The CSV's time in nanoseconds (s from the run's start)."""
        return round(Decimal(t) * 10**9)

    def row_messages(self, topic: str):
        """Each CSV row with its messages on `topic`."""
        n = len(self.frames) if topic in ("/tf", "/formation/commands") else 1
        messages = [data for _, data in self.by_topic[topic]]
        for k, row in enumerate(self.rows):
            yield row, messages[k * n : (k + 1) * n]

    def check_poses_and_commands(self):
        for row, transforms in self.row_messages("/tf"):
            assert [m["child_frame_id"] for m in transforms] == self.frames
            for m in transforms:
                p = self.prefix[m["child_frame_id"]]
                assert m["parent_frame_id"] == "world"
                assert close(m["translation"]["x"], row[f"{p}_x"]), (row["t"], m)
                assert close(m["translation"]["y"], row[f"{p}_y"]), (row["t"], m)
                assert m["translation"]["z"] == 0.0
                assert same_rotation(m["rotation"], row[f"{p}_theta"]), (row["t"], m)
        for row, commands in self.row_messages("/formation/commands"):
            assert [m["robot"] for m in commands] == self.frames
            for m in commands:
                p = self.prefix[m["robot"]]
                assert close(m["v"], row[f"{p}_v"]) and close(m["omega"], row[f"{p}_omega"])

    def check_error_and_estimates(self):
        for row, [m] in self.row_messages("/formation/error"):
            assert close(m["E"], row["E"]), (row["t"], m)
        if not self.followers:
            return
        for row, [m] in self.row_messages("/formation/estimates"):
            assert m["frame_id"] == "world" and len(m["poses"]) == len(self.followers)
            for i, pose in zip(self.followers, m["poses"]):
                assert close(pose["position"]["x"], row[f"r{i}_xhat"])
                assert close(pose["position"]["y"], row[f"r{i}_yhat"])
                assert pose["position"]["z"] == 0.0
                assert same_rotation(pose["orientation"], row[f"r{i}_thetahat"])

    def formation_points(self):
        """Each row with its followers' formation points (x, y)."""
        for row, [m] in self.row_messages("/formation/points"):
            assert m["frame_id"] == "world" and len(m["poses"]) == len(self.followers)
            for pose in m["poses"]:
                assert same_rotation(pose["orientation"], row["r0_theta"])
                assert pose["position"]["z"] == 0.0
            yield row, [(p["position"]["x"], p["position"]["y"]) for p in m["poses"]]

    def offsets_seen(self):
        """Each row's `R(θ_0)ᵀ (point_i − p_0)`: the followers' offsets, as logged."""
        for row, points in self.formation_points():
            x0, y0, th = (float(row[c]) for c in ("r0_x", "r0_y", "r0_theta"))
            c, s = math.cos(th), math.sin(th)
            yield row, [
                (c * (x - x0) + s * (y - y0), -s * (x - x0) + c * (y - y0)) for x, y in points
            ]

    def position_errors(self):
        """Each row's `ρ_i` of the followers logged, from the logged points."""
        for row, points in self.formation_points():
            yield row, [
                math.hypot(float(row[f"r{i}_x"]) - x, float(row[f"r{i}_y"]) - y)
                for i, (x, y) in zip(self.followers, points)
            ]


def test_paper_formation(tmp_path):
    out = tmp_path / "paper"
    stdout = run(out, "paper-formation", "--set", "duration=20")
    assert str(out / "run.mcap") in stdout, "the run reports run.mcap"
    log = Log(out)
    assert len(log.rows) == 401 and log.followers == [1, 2, 3]
    log.check_file(team=True)
    log.check_poses_and_commands()
    log.check_error_and_estimates()

    # The points are p_0 + R(θ_0)·o_i with the scenario's offsets …
    scenario = tomllib.loads((out / "scenario.toml").read_text())
    offsets = [f["offset"] for f in scenario["follower"]]
    for row, seen in log.offsets_seen():
        for (ox, oy), (sx, sy) in zip(offsets, seen):
            assert abs(sx - ox) < 1e-9 and abs(sy - oy) < 1e-9, (row["t"], seen)
    # … and give back E with the headings: E² = Σ ρ_i² + wrap(θ_i − θ_0)².
    for row, rho in log.position_errors():
        th0 = float(row["r0_theta"])
        e2 = sum(
            r * r + wrap(float(row[f"r{i}_theta"]) - th0) ** 2 for i, r in zip(log.followers, rho)
        )
        assert close(math.sqrt(e2), row["E"], slack=1e-9), row["t"]


def test_bodies_log_the_velocities_the_robots_moved_at(tmp_path):
    """TurtleBot3 bodies over a network: the logged (v, ω) is the CSV's v, omega
    (what the body did), not the controller's command, beside it as v_cmd."""
    out = tmp_path / "turtlebot3"
    run(out, "turtlebot3-formation", "--set", "duration=20")
    log = Log(out)
    # The bodies' limits make the two differ, so the check below tells them apart.
    assert any(r["r2_v"] != r["r2_v_cmd"] for r in log.rows)
    log.check_file(team=True)
    log.check_poses_and_commands()
    log.check_error_and_estimates()


SWARM = [
    str(REPO / "scenarios/swarm-grid.toml"),
    "--set", "swarm.followers=60",
    "--set", "swarm.leaders=8",
    "--set", "duration=10",
    "--set", "sample=0.1",
]


def test_a_large_team_logs_the_followers_of_robots(tmp_path):
    """Above 50 followers the CSV holds the `--robots` followers only, and so
    does the log."""
    out = tmp_path / "swarm"
    run(out, *SWARM, "--robots", "60,3,17")
    log = Log(out)
    assert len(log.rows) == 101 and log.followers == [3, 17, 60]
    assert log.frames == ["reference", "leader", "follower_3", "follower_17", "follower_60"]
    log.check_file(team=True)
    log.check_poses_and_commands()
    log.check_error_and_estimates()
    # The offsets the points carry stay what they were at t = 0 …
    seen = list(log.offsets_seen())
    first = seen[0][1]
    for row, offsets in seen:
        for (ax, ay), (bx, by) in zip(first, offsets):
            assert abs(ax - bx) < 1e-9 and abs(ay - by) < 1e-9, row["t"]
    # … and no logged follower is farther from its point than the team's worst.
    for row, rho in log.position_errors():
        assert max(rho) <= float(row["max_position_error"]) + 1e-9, row["t"]


def test_a_large_team_without_robots_logs_the_leader_and_e(tmp_path):
    out = tmp_path / "swarm-default"
    run(out, *SWARM)
    log = Log(out)
    assert log.followers == [] and log.frames == ["reference", "leader"]
    log.check_file(team=True)
    log.check_poses_and_commands()
    log.check_error_and_estimates()


def test_a_leader_alone_has_no_formation_topics(tmp_path):
    out = tmp_path / "alone"
    run(out, "paper-leader-tracking", "--set", "duration=5")
    log = Log(out)
    log.check_file(team=False)
    log.check_poses_and_commands()
