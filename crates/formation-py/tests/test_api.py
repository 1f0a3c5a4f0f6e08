"""The Python API: inputs, overrides, results, errors, presets, check."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import formation

SHORT = {"duration": 2.0}


def test_presets_lists_the_nine_presets() -> None:
    listed = formation.presets()
    assert len(listed) == 9
    names = [name for name, _ in listed]
    assert names[:2] == ["paper-leader-tracking", "paper-formation"]
    assert len(set(names)) == 9
    for name, description in listed:
        assert isinstance(name, str) and isinstance(description, str) and description
        assert formation.preset(name).startswith(f'name = "{name}"')


def test_a_run_has_summary_timeseries_and_text() -> None:
    run = formation.run("paper-formation", overrides=SHORT)
    assert run.name == "paper-formation"
    assert run.summary["scenario"] == "paper-formation"
    assert run.summary["steps"] == 2000
    assert run.summary["followers"] == 3
    assert isinstance(run.summary["wall_time_s"], float)
    assert len(run) == 41  # 2 s every 0.05 s, both ends
    assert run.columns[:2] == ["t", "ref_x"] and run.columns[-1] == "E"
    assert len(run.columns) == 11 + 3 * 5 + 3 * 4 + 1
    for name, column in run.timeseries.items():
        assert isinstance(column, np.ndarray), name
        assert column.dtype == np.float64 and column.shape == (41,), name
    assert run.timeseries["t"][-1] == 2.0
    assert run.summary["formation"]["final_E"] == run.timeseries["E"][-1]
    assert "duration = 2.0" in run.scenario_toml
    assert repr(run) == "<formation.Run paper-formation: 41 rows x 39 columns>"


def test_the_default_is_paper_formation() -> None:
    assert formation.run(overrides=SHORT).name == "paper-formation"


def test_overrides_of_every_kind() -> None:
    run = formation.run(
        "paper-formation",
        overrides={
            "duration": 2,  # an int where a real goes
            "estimator.alpha": np.float64(10.0),
            "follower.2.gains": [1.0, 1.0, 1.0],
            "follower.3.gains": (1, 2.0, "3"),  # a tuple, with an expression
            "follower.1.offset": np.array([-2.0, 2.5]),
            "leader.controller": "backstepping",
            "description": "overridden",
        },
    )
    text = run.scenario_toml
    assert "alpha = 10.0" in text
    assert "gains = [1.0, 1.0, 1.0]" in text
    assert 'gains = [1, 2.0, "3"]' in text
    assert "offset = [-2.0, 2.5]" in text
    assert 'description = "overridden"' in text
    assert run.summary["steps"] == 2000
    plain = formation.run("paper-formation", overrides=SHORT)
    assert not np.array_equal(run.timeseries["r2_x"], plain.timeseries["r2_x"])
    # A table: a [network] section from a dict, and a bool.
    sampled = formation.run(
        "paper-formation",
        overrides={"duration": 1.0, "network": {"period": 0.1, "loss": 0.0}},
    )
    assert sampled.summary["network"]["period"] == 0.1
    swap = formation.check(
        "paper-formation",
        overrides={
            "robot": {"max_speed": 5.0, "max_turn_rate": 5.0},
            "safety": {"filter": "cbf", "distance": 0.3, "gamma": 100.0},
        },
    )
    assert swap["safety"] is True
    # A bool stays a TOML boolean (not 1): the format refuses it for a number.
    with pytest.raises(formation.ScenarioError, match="`duration`"):
        formation.check("paper-formation", overrides={"duration": True})


def test_overrides_are_validated_like_a_file() -> None:
    with pytest.raises(formation.ScenarioError) as e:
        formation.run("paper-formation", overrides={"estimator.alpah": 1.0})
    message = str(e.value)
    assert "`estimator.alpah`" in message and "unknown field `alpah`" in message
    # As `formation check paper-formation --set estimator.alpah=1.0`: the
    # source lists the overrides; no line:column (they would point into the
    # rewritten text).
    source = "preset paper-formation with estimator.alpah = 1.0"
    assert message == (
        f"invalid scenario {source}: 1 problem\n  {source}: `estimator.alpah`: unknown field "
        "`alpah`, expected one of `mode`, `xi`, `alpha`, `beta`, `sign_width`"
    )
    with pytest.raises(formation.ScenarioError, match="must be positive"):
        formation.run("paper-formation", overrides={"duration": -1.0})


def test_a_follower_that_does_not_exist() -> None:
    with pytest.raises(formation.ScenarioError) as e:
        formation.run("paper-formation", overrides={"follower.4.gains": [1.0, 1.0, 1.0]})
    source = "preset paper-formation with follower.4.gains = [1.0, 1.0, 1.0]"
    assert str(e.value) == (
        f"invalid scenario {source}: 1 problem\n  {source}: `follower.4.gains`: "
        "`follower` has 3 element(s), there is no number 4 (counted from 1)"
    )
    with pytest.raises(formation.ScenarioError, match="there is no number 0"):
        formation.run("paper-formation", overrides={"follower.0.gains": [1.0, 1.0, 1.0]})
    with pytest.raises(formation.ScenarioError, match="`duration` is not a table"):
        formation.run("paper-formation", overrides={"duration.x": 1.0})


def test_an_unsupported_value_is_a_type_error_naming_the_key() -> None:
    with pytest.raises(TypeError, match=r"override `estimator\.alpha`: .* NoneType"):
        formation.run("paper-formation", overrides={"estimator.alpha": None})
    with pytest.raises(TypeError, match=r"override `follower\.1\.gains`: .* object"):
        formation.run("paper-formation", overrides={"follower.1.gains": [1.0, object(), 1.0]})
    with pytest.raises(TypeError, match="override `network`: a table's keys must be str"):
        formation.run("paper-formation", overrides={"network": {1: 2}})
    with pytest.raises(OverflowError, match="override `duration`"):
        formation.run("paper-formation", overrides={"duration": 2**70})
    with pytest.raises(TypeError, match="an override's key must be a str"):
        formation.run("paper-formation", overrides={1: 2})
    with pytest.raises(TypeError, match="overrides must be a mapping"):
        formation.run("paper-formation", overrides=[("duration", 1.0)])  # type: ignore[arg-type]


def test_an_unknown_preset() -> None:
    with pytest.raises(formation.ScenarioError) as e:
        formation.run("paper-formatoin")
    assert str(e.value).startswith(
        '"paper-formatoin" is neither a scenario file nor a preset; '
        'no preset named "paper-formatoin" (presets: paper-leader-tracking, paper-formation,'
    )
    with pytest.raises(formation.ScenarioError, match="cannot read nowhere/x.toml: no such file"):
        formation.check("nowhere/x.toml")
    with pytest.raises(formation.ScenarioError, match='no preset named "nope"'):
        formation.preset("nope")
    # ScenarioError is a ValueError, RunError a RuntimeError.
    assert issubclass(formation.ScenarioError, ValueError)
    assert issubclass(formation.RunError, RuntimeError)
    assert formation.ScenarioError.__module__ == "formation"


def test_a_toml_syntax_error() -> None:
    with pytest.raises(formation.ScenarioError) as e:
        formation.run("duration = = 1\n")
    assert str(e.value).startswith("invalid scenario <text>: 1 problem\n  <text>:1:")
    # The text is checked before the overrides are applied: its own lines.
    with pytest.raises(formation.ScenarioError) as with_overrides:
        formation.run("duration = = 1\n", overrides=SHORT)
    assert str(with_overrides.value) == str(e.value)


def test_a_file_that_does_not_exist_as_a_path_object(tmp_path: Path) -> None:
    missing = tmp_path / "missing.toml"
    with pytest.raises(formation.ScenarioError) as e:
        formation.run(missing)
    assert str(e.value).startswith(f"invalid scenario {missing}: 1 problem\n  {missing}: ")
    assert "cannot read the file" in str(e.value)
    with pytest.raises(TypeError, match="scenario must be"):
        formation.run(42)  # type: ignore[arg-type]


def test_text_files_and_presets_give_the_same_run(tmp_path: Path) -> None:
    text = formation.preset("paper-formation").replace("duration = 300.0", "duration = 2.0")
    from_text = formation.run(text)
    path = tmp_path / "mine.toml"
    path.write_text(text)
    from_file = formation.run(path)
    from_preset = formation.run("paper-formation", overrides=SHORT)
    for run in (from_file, from_preset):
        assert run.name == from_text.name == "paper-formation"  # the file names itself
        for name, column in from_text.timeseries.items():
            assert np.array_equal(column, run.timeseries[name]), name
    # Without a name: "scenario" for text, the stem for a file.
    nameless = text.replace('name = "paper-formation"\n', "")
    assert formation.check(nameless)["name"] == "scenario"
    path.write_text(nameless)
    assert formation.check(path)["name"] == "mine"
    assert formation.check(str(path))["name"] == "mine"


def test_a_diverging_run_raises_run_error() -> None:
    with pytest.raises(formation.RunError) as e:
        formation.run(
            "paper-formation", overrides={"duration": 1.0, "reference.v": "1/(t-0.5)"}
        )
    assert str(e.value).startswith("the run diverged: ")
    assert "of the reference robot" in str(e.value)
    with pytest.raises(formation.RunError, match="of follower 2 is"):
        formation.run("paper-formation", overrides={"duration": 1.0, "follower.2.gains": [1e9, 1e9, 1e9]})


def test_check_gives_the_facts() -> None:
    facts = formation.check("paper-formation")
    assert facts["name"] == "paper-formation"
    assert facts["followers"] == 3
    assert facts["steps"] == 300_000
    assert facts["rows"] == 6001
    assert facts["warnings"] == []
    assert facts["mode"] == "distributed"
    assert facts["links"] == 2 and facts["hears_leader"] == [1]
    assert 0.0 < facts["lambda_min"] < facts["lambda_max"]
    assert facts["network_period"] is None and facts["safety"] is False
    assert facts["scenario_toml"] == formation.preset("paper-formation")
    tb3 = formation.check("turtlebot3-formation")
    assert tb3["network_period"] == 0.1
    assert len(tb3["warnings"]) == 1 and "max_turn_rate" in tb3["warnings"][0]
    assert formation.check("formation-swap")["safety"] is True
    assert formation.check("paper-formation", overrides={"duration": 10.0})["steps"] == 10_000


def test_warnings_are_issued_and_kept() -> None:
    with pytest.warns(formation.ScenarioWarning, match="max_turn_rate"):
        run = formation.run("turtlebot3-formation", overrides={"duration": 1.0})
    assert len(run.warnings) == 1


def test_robots_selects_columns() -> None:
    run = formation.run("paper-formation", overrides=SHORT, robots=[2])
    assert "r2_x" in run.timeseries and "r1_x" not in run.timeseries
    assert run.columns[-6:][0] == "E"
    full = formation.run("paper-formation", overrides=SHORT, robots="all")
    assert np.array_equal(full.timeseries["r2_x"], run.timeseries["r2_x"])
    with pytest.raises(ValueError, match="there is no follower 4"):
        formation.run("paper-formation", overrides=SHORT, robots=[4])


def test_continuous_ignores_the_network() -> None:
    sampled = formation.run("paper-formation-10hz", overrides=SHORT)
    continuous = formation.run("paper-formation-10hz", overrides=SHORT, continuous=True)
    assert "network" in sampled.summary and "network" not in continuous.summary


def test_to_pandas() -> None:
    pandas = pytest.importorskip("pandas")
    run = formation.run("paper-formation", overrides=SHORT)
    frame = run.to_pandas()
    assert isinstance(frame, pandas.DataFrame)
    assert list(frame.columns) == run.columns
    assert frame.shape == (41, 39)
    for name in run.columns:
        assert np.array_equal(frame[name].to_numpy(), run.timeseries[name]), name


def test_to_pandas_without_pandas(monkeypatch: pytest.MonkeyPatch) -> None:
    run = formation.run("paper-formation", overrides=SHORT)
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas fails
    with pytest.raises(ImportError, match=r"Run\.to_pandas\(\) needs pandas"):
        run.to_pandas()


def test_docstrings_everywhere() -> None:
    for item in [
        formation,
        formation.run,
        formation.check,
        formation.presets,
        formation.preset,
        formation.Run,
        formation.Run.to_pandas,
        formation.ScenarioError,
        formation.RunError,
        formation.ScenarioWarning,
    ]:
        assert item.__doc__ and item.__doc__.strip(), item


def test_the_package_is_typed() -> None:
    package = Path(formation.__file__).parent
    assert (package / "py.typed").is_file()
    assert (package / "__init__.pyi").is_file()
    assert (package / "_formation.pyi").is_file()


def test_the_stubs_match_the_module(tmp_path: Path) -> None:
    pytest.importorskip("mypy", reason="mypy is not installed (pip install mypy): stubs not checked")
    import os
    import subprocess

    result = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "formation"],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
        env={**os.environ, "MYPY_CACHE_DIR": str(tmp_path / "mypy-cache")},
    )
    assert result.returncode == 0, result.stdout + result.stderr
