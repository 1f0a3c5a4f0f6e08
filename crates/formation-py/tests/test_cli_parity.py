"""The package gives the CLI's numbers bit for bit: summary.json (but for the
wall time) and every column of timeseries.csv. Needs FORMATION_BIN."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

import formation
from conftest import cli, cli_error, read_csv, shortened

pytestmark = pytest.mark.filterwarnings("ignore::formation.ScenarioWarning")

WALL = re.compile(r'^\s*"wall_time_s": .*$', re.M)


def cli_run(binary: str, scenario: Path, out: Path) -> None:
    result = cli(binary, "run", str(scenario), "--out", str(out), "--no-figures", "--quiet")
    assert result.returncode == 0, result.stderr


def assert_same(run: formation.Run, out: Path) -> None:
    """`run` and the CLI's run folder `out` hold the same numbers."""
    text = (out / "summary.json").read_text()
    expected = json.loads(text)
    got = dict(run.summary)
    assert set(got) == set(expected)
    expected.pop("wall_time_s")
    got.pop("wall_time_s")
    assert got == expected
    # The same serialization too, character for character.
    assert WALL.sub("", run.summary_json) == WALL.sub("", text)

    header, columns = read_csv(out / "timeseries.csv")
    assert list(run.timeseries) == header
    for name, values in zip(header, columns):
        column = run.timeseries[name]
        assert column.dtype == np.float64
        assert np.array_equal(column, np.array(values, dtype=np.float64)), name
        # Bit for bit, -0.0 included.
        assert column.tobytes() == np.array(values, dtype=np.float64).tobytes(), name


# Each preset shortened to 5 s: the continuous loop; bodies, a network and
# sampled-data agents; a safety filter.
PRESETS = ["paper-formation", "turtlebot3-formation", "formation-swap"]


@pytest.mark.parametrize("name", PRESETS)
def test_a_file_run_matches_the_cli(formation_bin: str, tmp_path: Path, name: str) -> None:
    text = cli(formation_bin, "preset", name).stdout
    assert text == formation.preset(name)
    scenario = tmp_path / f"{name}.toml"
    scenario.write_text(shortened(text, 5.0))
    cli_run(formation_bin, scenario, tmp_path / "out")
    run = formation.run(scenario)
    assert_same(run, tmp_path / "out")
    assert run.scenario_toml == scenario.read_text()
    # A str path is the same file.
    assert_same(formation.run(str(scenario)), tmp_path / "out")


@pytest.mark.parametrize("name", PRESETS)
def test_a_preset_with_overrides_matches_the_cli(
    formation_bin: str, tmp_path: Path, name: str
) -> None:
    scenario = tmp_path / f"{name}.toml"
    scenario.write_text(shortened(formation.preset(name), 5.0))
    cli_run(formation_bin, scenario, tmp_path / "out")
    run = formation.run(name, overrides={"duration": 5.0})
    assert_same(run, tmp_path / "out")
    if supports_set(formation_bin):
        result = cli(
            formation_bin, "run", name, "--set", "duration=5.0",
            "--out", str(tmp_path / "set"), "--no-figures", "--quiet",
        )
        assert result.returncode == 0, result.stderr
        assert_same(run, tmp_path / "set")
        assert run.scenario_toml == (tmp_path / "set" / "scenario.toml").read_text()


def supports_set(binary: str) -> bool:
    """Whether the CLI has `--set KEY=VALUE` (overrides)."""
    return "--set" in cli(binary, "check", "--help").stdout


@pytest.mark.parametrize(
    "overrides, sets",
    [
        ({"estimator.alpah": 1}, ["estimator.alpah=1"]),
        (
            {"estimator.alpah": 1.5, "follower.2.gains": [1, 1, 1]},
            ["estimator.alpah=1.5", "follower.2.gains=[1, 1, 1]"],
        ),
        ({"follower.4.gains": [1.0, 1.0, 1.0]}, ["follower.4.gains=[1.0, 1.0, 1.0]"]),
        ({"duration": -1.0}, ["duration=-1.0"]),
        ({"duration.x": 1}, ["duration.x=1"]),
        ({"reference.v": "1 +"}, ["reference.v=1 +"]),
    ],
)
def test_override_errors_are_the_clis(
    formation_bin: str, overrides: dict, sets: list
) -> None:
    if not supports_set(formation_bin):
        pytest.skip("this CLI has no --set")
    args = [a for s in sets for a in ("--set", s)]
    expected = cli_error(cli(formation_bin, "check", "paper-formation", *args))
    with pytest.raises(formation.ScenarioError) as e:
        formation.check("paper-formation", overrides=overrides)
    assert str(e.value) == expected


def test_aggregate_columns_and_relative_csv_tables_match_the_cli(
    formation_bin: str, tmp_path: Path
) -> None:
    # 60 followers (above 50: the aggregate columns), their offsets in a CSV
    # file beside the scenario, read from a folder that is not the cwd.
    folder = tmp_path / "swarm"
    (folder / "tables").mkdir(parents=True)
    rows = "\n".join(f"{-1.0 - (i // 10)},{(i % 10) - 4.5}" for i in range(60))
    (folder / "tables" / "offsets.csv").write_text("x,y\n" + rows + "\n")
    scenario = folder / "sixty.toml"
    scenario.write_text(SWARM)
    cli_run(formation_bin, scenario, tmp_path / "out")
    run = formation.run(scenario)
    assert run.name == "sixty"  # the file stem
    assert "max_position_error" in run.timeseries
    assert "r1_x" not in run.timeseries
    assert_same(run, tmp_path / "out")


def test_error_messages_are_the_clis(formation_bin: str, tmp_path: Path) -> None:
    typo = tmp_path / "typo.toml"
    typo.write_text(formation.preset("paper-formation").replace("alpha =", "alpah ="))
    broken = tmp_path / "broken.toml"
    broken.write_text("duration = = 1\n")
    values = tmp_path / "values.toml"
    values.write_text(
        formation.preset("paper-formation")
        .replace("sample = 0.05", "sample = 0.0125")
        .replace("gains = [0.5, 1.6, 2.0]", "gains = [0.5, -1.6, 2.0]")
    )
    for arg in [str(typo), str(broken), str(values), "no-such-preset", "missing.toml"]:
        expected = cli_error(cli(formation_bin, "check", arg))
        with pytest.raises(formation.ScenarioError) as e:
            formation.check(arg)
        assert str(e.value) == expected
        with pytest.raises(formation.ScenarioError) as e:
            formation.run(arg)
        assert str(e.value) == expected


def test_a_run_error_is_the_libraries_message(formation_bin: str, tmp_path: Path) -> None:
    scenario = tmp_path / "pole.toml"
    scenario.write_text(
        shortened(formation.preset("paper-formation"), 1.0).replace(
            'v = "3.25 - 0.25*cos(0.24*t)"', 'v = "1/(t-0.5)"'
        )
    )
    result = cli(formation_bin, "run", str(scenario), "--out", str(tmp_path / "out"))
    assert result.returncode == 1
    with pytest.raises(formation.RunError) as e:
        formation.run(scenario)
    message = str(e.value)
    assert message.startswith("the run diverged: ")
    assert cli_error(result).endswith(": " + message)


def test_presets_are_the_clis(formation_bin: str) -> None:
    listed = [line.split()[0] for line in cli(formation_bin, "presets").stdout.splitlines()]
    assert [name for name, _ in formation.presets()] == listed


SWARM = """\
duration = 2.0
dt = 0.01
sample = 0.05

[reference]
pose = [0.0, 0.0, 0.0]
v = "1.0"
omega = "0.1*sin(t)"

[leader]
pose = [0.5, 0.5, 0.2]
controller = "bioinspired"
gains = [0.5, 1.6, 2.0]

[estimator]
mode = "distributed"

[swarm]
followers = 60
shape = "csv"
offsets = "tables/offsets.csv"
topology = "path"
initial = "jitter"
jitter = [0.3, 0.1]
seed = 7
controller = "bioinspired"
gains = [2.0, 3.0, 5.0]
"""
