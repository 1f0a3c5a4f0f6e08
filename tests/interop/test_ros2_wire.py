"""The ROS 2 wire format of formation-zenoh, checked with an independent
implementation: rosbags (pure Python CDR and ROS 2 Jazzy message definitions).

- every CDR fixture in crates/formation-zenoh/tests/data/ros2/ deserializes to
  the values in values.json, and serializing those values gives the fixture
  back byte for byte (little or big endian, as the fixture is);
- the RIHS01 type hashes in crates/formation-zenoh/src/ros2/*.rs are the ones
  rosbags computes for ROS 2 Jazzy.

Run: python -m pytest tests/interop/test_ros2_wire.py (needs rosbags 0.11, numpy).
"""

import json
import math
import pathlib
import re

import numpy as np
import pytest
from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_typestore

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT / "crates/formation-zenoh/tests/data/ros2"
SOURCES = sorted((ROOT / "crates/formation-zenoh/src/ros2").glob("*.rs"))

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
VALUES = json.loads((DATA / "values.json").read_text())
FIXTURES = sorted(k for k in VALUES if not k.startswith("_"))


def fixture_bytes(name: str) -> bytes:
    """Hex pairs separated by whitespace; '#' starts a comment."""
    text = (DATA / VALUES[name]["file"]).read_text()
    digits = "".join(re.sub(r"#.*", "", line) for line in text.splitlines())
    return bytes.fromhex(digits)


def build(typename: str, value):
    """A rosbags message of `typename` from its values.json dict."""
    cls = TYPESTORE.types[typename]
    fields = {}
    for name, typ in TYPESTORE.fielddefs[typename][1]:
        v = value[name]
        kind, spec = typ
        if kind == Nodetype.NAME:  # a nested message
            fields[name] = build(spec, v)
        elif kind == Nodetype.ARRAY:  # here only the float64[36] covariances
            fields[name] = np.array(v, dtype=np.float64)
        else:
            fields[name] = v
    return cls(**fields)


def check(message, value, path=""):
    """`message` (from rosbags) has exactly the values of `value`."""
    if isinstance(value, dict):
        for key, v in value.items():
            check(getattr(message, key), v, f"{path}.{key}")
    elif isinstance(value, list):
        assert np.array_equal(np.asarray(message), np.array(value)), path
    elif isinstance(value, float):
        # Bit for bit: the JSON floats are the shortest repr of the doubles.
        assert np.float64(message).tobytes() == np.float64(value).tobytes(), f"{path}: {message!r} != {value!r}"
    else:
        assert message == value, f"{path}: {message!r} != {value!r}"


@pytest.mark.parametrize("name", FIXTURES)
def test_fixture_deserializes_to_its_values(name):
    entry = VALUES[name]
    message = TYPESTORE.deserialize_cdr(fixture_bytes(name), entry["type"])
    check(message, entry["message"], name)


@pytest.mark.parametrize("name", FIXTURES)
def test_values_serialize_to_the_fixture(name):
    entry = VALUES[name]
    message = build(entry["type"], entry["message"])
    raw = TYPESTORE.serialize_cdr(message, entry["type"], little_endian=entry["little_endian"])
    assert bytes(raw) == fixture_bytes(name)


@pytest.mark.parametrize("name", [k for k in FIXTURES if "planar" in VALUES[k] and "theta" in VALUES[k]["planar"]])
def test_planar_values_follow_from_the_message(name):
    entry = VALUES[name]
    message, planar = entry["message"], entry["planar"]
    header = message["header"]
    assert planar["unix_ns"] == header["stamp"]["sec"] * 10**9 + header["stamp"]["nanosec"]
    pose = message["pose"]["pose"] if "covariance" in message["pose"] else message["pose"]
    q = pose["orientation"]
    n = math.sqrt(sum(q[k] ** 2 for k in "xyzw"))
    x, y, z, w = (q[k] / n for k in "xyzw")
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    assert math.isclose(yaw, planar["theta"], abs_tol=1e-12)
    assert (pose["position"]["x"], pose["position"]["y"]) == (planar["x"], planar["y"])


def test_encoded_odometry_is_planar():
    """odometry_encoded.hex is what encode_odometry writes: z = 0, the
    quaternion of the yaw, zero covariances, only v and omega in the twist."""
    entry = VALUES["odometry_encoded"]
    m = TYPESTORE.deserialize_cdr(fixture_bytes("odometry_encoded"), entry["type"])
    theta = entry["planar"]["theta"]
    q = m.pose.pose.orientation
    assert (q.x, q.y, q.z, q.w) == (0.0, 0.0, math.sin(theta / 2), math.cos(theta / 2))
    assert m.pose.pose.position.z == 0.0
    assert not m.pose.covariance.any() and not m.twist.covariance.any()
    t = m.twist.twist
    assert (t.linear.x, t.linear.y, t.linear.z) == (entry["planar"]["v"], 0.0, 0.0)
    assert (t.angular.x, t.angular.y, t.angular.z) == (0.0, 0.0, entry["planar"]["omega"])


def rust_constants():
    """NAME -> value of every `NAME: &str = "..."` in the ros2 sources."""
    found = {}
    for path in SOURCES:
        text = path.read_text()
        for name, value in re.findall(r'pub const (\w+): &str =\s*"([^"]*)"', text):
            found[name] = value
    return found


@pytest.mark.parametrize(
    "prefix, typename, dds",
    [
        ("TWIST", "geometry_msgs/msg/Twist", "geometry_msgs::msg::dds_::Twist_"),
        ("ODOMETRY", "nav_msgs/msg/Odometry", "nav_msgs::msg::dds_::Odometry_"),
        ("POSE_STAMPED", "geometry_msgs/msg/PoseStamped", "geometry_msgs::msg::dds_::PoseStamped_"),
    ],
)
def test_type_hashes_and_names_match_the_rust_constants(prefix, typename, dds):
    constants = rust_constants()
    assert constants[f"{prefix}_HASH"] == TYPESTORE.hash_rihs01(typename)
    assert re.fullmatch(r"RIHS01_[0-9a-f]{64}", constants[f"{prefix}_HASH"])
    assert constants[f"{prefix}_TYPE"] == dds
