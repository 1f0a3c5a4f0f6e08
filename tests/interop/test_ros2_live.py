"""A simulated ROS 2 robot (`formation robot`) and an agent on its own clock
(`formation agent --pose-topic odom`), seen from an independent ROS 2 client:
the eclipse-zenoh Python session reads the rmw_zenoh keys, liveliness tokens
and attachments, and rosbags decodes and encodes the CDR messages.

- both processes appear in the ROS 2 graph as rmw_zenoh declares a node, a
  publisher and a subscription (`@ros2_lv/…` tokens), with the type hashes
  rosbags computes;
- the robot publishes nav_msgs/msg/Odometry on `<domain>/robot1/odom/…` with
  rmw_zenoh's 33-byte attachment, starting at the scenario's pose, and moves
  as a geometry_msgs/msg/Twist sent on its cmd_vel (by rosbags) says;
- the agent publishes geometry_msgs/msg/Twist commands on cmd_vel that
  rosbags decodes.

Run: FORMATION_BIN=target/release/formation python -m pytest tests/interop
(needs a formation built with the zenoh feature, eclipse-zenoh 1.10, rosbags).
"""

import math
import os
import socket
import struct
import subprocess
import threading
import time

import numpy as np
import pytest
import zenoh
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.stores.ros2_jazzy import (
    geometry_msgs__msg__Twist as Twist,
    geometry_msgs__msg__Vector3 as Vector3,
)

BIN = os.environ.get("FORMATION_BIN")
pytestmark = pytest.mark.skipif(not BIN, reason="FORMATION_BIN is not set")

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
DOMAIN = 7
ODOM_TYPE = "nav_msgs::msg::dds_::Odometry_"
TWIST_TYPE = "geometry_msgs::msg::dds_::Twist_"
# paper-formation's follower 1 starts at (5, 2) facing +x.
START = (5.0, 2.0, 0.0)


def rihs(name: str) -> str:
    return TYPESTORE.hash_rihs01(name)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def session(port: int) -> zenoh.Session:
    config = zenoh.Config()
    config.insert_json5("mode", '"peer"')
    config.insert_json5("connect/endpoints", f'["tcp/127.0.0.1:{port}"]')
    config.insert_json5("listen/endpoints", "[]")
    config.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(config)


def until(what, seconds=20.0):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        value = what()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def yaw(q) -> float:
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


@pytest.fixture
def robot():
    port = free_port()
    proc = subprocess.Popen(
        [BIN, "robot", "paper-formation", "--robot", "1",
         "--ros2-domain", str(DOMAIN), "--ros2-namespace", "/robot1",
         "--listen", f"tcp/127.0.0.1:{port}", "--odom-rate", "20"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        until(lambda: socket.socket().connect_ex(("127.0.0.1", port)) == 0)
        yield port, proc
    finally:
        proc.terminate()
        out, err = proc.communicate(timeout=20)
        # SIGTERM ends the driver cleanly, with its report.
        assert proc.returncode == 0, err
        assert "robot 1:" in out and "odometry messages" in out, out


def tokens(s: zenoh.Session) -> list[str]:
    return [str(r.ok.key_expr) for r in s.liveliness().get(f"@ros2_lv/{DOMAIN}/**") if r.ok]


def test_the_robot_is_a_ros2_node_publishing_odometry_and_obeying_cmd_vel(robot):
    port, _ = robot
    s = session(port)
    try:
        found = until(lambda: [t for t in tokens(s) if "formation_robot_1" in t and "/MP/" in t])
        keys = tokens(s)
        node = [k for k in keys if "/NN/" in k]
        assert len(node) == 1, keys
        # @ros2_lv/<domain>/<zid>/<nid>/<eid>/NN/<enclave>/<namespace>/<name>
        chunks = node[0].split("/")
        assert chunks[0] == "@ros2_lv" and chunks[1] == str(DOMAIN)
        assert chunks[5:] == ["NN", "%", "%robot1", "formation_robot_1"], node
        zid = chunks[2]
        assert zid in {str(p) for p in s.info.peers_zid()}, (zid, list(s.info.peers_zid()))
        odom_hash = rihs("nav_msgs/msg/Odometry")
        publisher = found[0].split("/")
        assert publisher[2] == zid and publisher[5] == "MP"
        assert publisher[6:12] == ["%", "%robot1", "formation_robot_1", "%robot1%odom",
                                   ODOM_TYPE, odom_hash], found
        subscription = [k for k in keys if "/MS/" in k]
        assert len(subscription) == 1
        assert subscription[0].split("/")[9:12] == ["%robot1%cmd_vel", TWIST_TYPE,
                                                   rihs("geometry_msgs/msg/Twist")]

        got = []
        lock = threading.Lock()

        def on_odom(sample):
            with lock:
                got.append((time.monotonic(), bytes(sample.payload.to_bytes()),
                            bytes(sample.attachment.to_bytes())))

        sub = s.declare_subscriber(f"{DOMAIN}/robot1/odom/{ODOM_TYPE}/{odom_hash}", on_odom)
        until(lambda: len(got) >= 5)
        with lock:
            _, payload, attachment = got[-1]
        m = TYPESTORE.deserialize_cdr(payload, "nav_msgs/msg/Odometry")
        assert m.header.frame_id == "odom" and m.child_frame_id == "base_footprint"
        p = m.pose.pose
        assert (p.position.x, p.position.y, yaw(p.orientation)) == pytest.approx(START, abs=1e-12)
        assert abs(time.time() - (m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec)) < 1.0
        # rmw_zenoh's attachment: i64 sequence, i64 source time (ns), u8 16, 16-byte gid.
        assert len(attachment) == 33 and attachment[16] == 16
        seqs = [struct.unpack_from("<q", a)[0] for _, _, a in got]
        assert seqs == sorted(seqs) and len(set(seqs)) == len(seqs)

        # Drive it at 0.5 m/s straight ahead for about a second, then stop.
        twist_key = f"{DOMAIN}/robot1/cmd_vel/{TWIST_TYPE}/{rihs('geometry_msgs/msg/Twist')}"
        pub = s.declare_publisher(twist_key)

        def send(v):
            msg = Twist(linear=Vector3(x=v, y=0.0, z=0.0), angular=Vector3(x=0.0, y=0.0, z=0.0))
            cdr = TYPESTORE.serialize_cdr(msg, "geometry_msgs/msg/Twist")
            att = struct.pack("<qqB", 1, time.time_ns(), 16) + bytes(16)
            pub.put(bytes(cdr), attachment=att)

        send(0.5)
        time.sleep(1.0)
        send(0.0)
        time.sleep(0.3)
        with lock:
            _, payload, _ = got[-1]
        m = TYPESTORE.deserialize_cdr(payload, "nav_msgs/msg/Odometry")
        moved = m.pose.pose.position.x - START[0]
        # 0.5 m/s for the second between the two commands, give or take the
        # time the commands took to arrive.
        assert 0.4 < moved < 0.65, moved
        assert m.pose.pose.position.y == pytest.approx(START[1], abs=1e-12)
        assert m.twist.twist.linear.x == 0.0
        sub.undeclare()
    finally:
        s.close()


def test_an_agent_on_its_own_clock_is_in_the_graph_and_commands_in_twists(robot):
    port, _ = robot
    s = session(port)
    start = time.time() + 1.0
    agent = subprocess.Popen(
        [BIN, "agent", "paper-formation", "--robot", "1", "--connect", f"tcp/127.0.0.1:{port}",
         "--ros2-domain", str(DOMAIN), "--ros2-namespace", "/robot1",
         "--pose-topic", "odom", "--start", f"{start:.3f}", "--wait", "1"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        twists = []
        key = f"{DOMAIN}/robot1/cmd_vel/{TWIST_TYPE}/{rihs('geometry_msgs/msg/Twist')}"
        sub = s.declare_subscriber(key, lambda x: twists.append(bytes(x.payload.to_bytes())))
        agent_tokens = until(lambda: [t for t in tokens(s) if "formation_agent_1" in t])
        agent_tokens = until(lambda: [t for t in tokens(s) if "formation_agent_1" in t]
                             if len(agent_tokens) < 3 else agent_tokens)
        kinds = sorted(t.split("/")[5] for t in agent_tokens)
        assert kinds == ["MP", "MS", "NN"], agent_tokens
        ms = [t for t in agent_tokens if "/MS/" in t][0].split("/")
        assert ms[9:12] == ["%robot1%odom", ODOM_TYPE, rihs("nav_msgs/msg/Odometry")]
        until(lambda: len(twists) >= 20)
        decoded = [TYPESTORE.deserialize_cdr(b, "geometry_msgs/msg/Twist") for b in twists]
        assert all(np.isfinite([d.linear.x, d.angular.z]).all() for d in decoded)
        assert all(d.linear.y == d.linear.z == d.angular.x == d.angular.y == 0.0 for d in decoded)
        assert any(d.linear.x != 0.0 for d in decoded)
        sub.undeclare()
    finally:
        agent.kill()
        agent.communicate(timeout=20)
        s.close()


def test_a_ros2_launch_logs_its_twists_and_poses_in_mcap(tmp_path):
    """`formation launch --ros2 --mcap`: every Twist of cmd_vel.csv is in
    run.mcap as a geometry_msgs/msg/Twist (ros2msg schema, CDR) with the same
    values, and every observed row as one /tf transform per robot."""
    from mcap.reader import make_reader

    scenario = tmp_path / "team.toml"
    preset = subprocess.run([BIN, "preset", "paper-formation"], check=True,
                            capture_output=True, text=True).stdout
    scenario.write_text(preset.replace("duration = 300.0", "duration = 3.0")
                        + "\n[network]\nperiod = 0.02\n")
    out = tmp_path / "launch"
    subprocess.run([BIN, "launch", str(scenario), "--ros2", "--mcap", "--rate", "2",
                    "--ros2-domain", "9", "--quiet", "--out", str(out)], check=True)
    twists = {}
    for line in (out / "cmd_vel.csv").read_text().splitlines()[1:]:
        t, robot, v, omega = line.split(",")
        twists.setdefault(int(robot), []).append((float(v), float(omega)))
    rows = (out / "observed.csv").read_text().splitlines()[1:]
    with open(out / "run.mcap", "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        logged, tf = {}, 0
        for schema, channel, message in reader.iter_messages():
            if channel.topic.endswith("/cmd_vel"):
                assert schema.name == "geometry_msgs/msg/Twist" and schema.encoding == "ros2msg"
                assert channel.message_encoding == "cdr"
                robot = int(channel.topic.split("/")[1].removeprefix("robot"))
                m = TYPESTORE.deserialize_cdr(message.data, "geometry_msgs/msg/Twist")
                logged.setdefault(robot, []).append((m.linear.x, m.angular.z))
            elif channel.topic == "/tf":
                tf += 1
    assert sorted(logged) == [0, 1, 2, 3]
    for robot, sent in twists.items():
        assert logged[robot] == sent, robot
        assert len(sent) >= 140  # 3 s at 50 Hz
    # The reference, the leader and three followers per row.
    assert tf == 5 * len(rows) and len(rows) >= 140
