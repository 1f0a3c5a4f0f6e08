"""Sweeps from Python: the same results.csv as `formation sweep`, bit for
bit, whole or sharded, and the Ray example (examples/ray_sweep.py) on a local
Ray instance."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

import formation
from conftest import cli

REPO = Path(__file__).resolve().parents[3]

#: 3 × 2 grid points, 2 replicates each (seeded), one axis a string, a lossy
#: network: 12 short runs.
SWEEP = """
base = "paper-formation"
seed = 3
replicates = 2
seed_key = "network.seed"
[set]
duration = 2.0
network.period = 0.01
network.loss = 0.2
[[axis]]
key = "estimator.alpha"
values = [5.0, 10.0, 20.0]
[[axis]]
key = "follower.1.controller"
values = ["bioinspired", "backstepping"]
"""


@pytest.fixture
def sweep_file(tmp_path: Path) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(SWEEP)
    return path


def cli_results(formation_bin: str, sweep_file: Path, out: Path, *extra: str) -> str:
    result = cli(formation_bin, "sweep", str(sweep_file), "--out", str(out), "--no-figures", *extra)
    assert result.returncode == 0, result.stderr
    return (out / "results.csv").read_text()


def test_the_table_is_the_clis_results_csv_bit_for_bit(formation_bin, sweep_file, tmp_path):
    expected = cli_results(formation_bin, sweep_file, tmp_path / "cli")
    assert formation.sweep_csv(sweep_file, jobs=1) == expected
    assert formation.sweep_csv(str(sweep_file), jobs=2) == expected
    # A shard is the CLI's shard.
    assert formation.sweep_csv(sweep_file, shard=(2, 3)) == cli_results(
        formation_bin, sweep_file, tmp_path / "shard", "--shard", "2/3"
    )


def test_shards_merge_into_the_whole_sweep(sweep_file):
    whole = formation.sweep_csv(sweep_file)
    parts = [formation.sweep_csv(sweep_file, shard=(i, 4)) for i in (1, 2, 3, 4)]
    assert formation.merge_csv(parts[::-1]) == whole
    assert sum(len(p.splitlines()) - 1 for p in parts) == 12
    with pytest.raises(ValueError, match="run 0 is in two parts"):
        formation.merge_csv([parts[0], parts[0]])
    other = parts[1].replace("estimator.alpha", "estimator.beta", 1)
    with pytest.raises(ValueError, match="another header"):
        formation.merge_csv([parts[0], other])


def test_the_table_as_columns_and_as_a_dataframe(sweep_file):
    text = formation.sweep_csv(sweep_file)
    rows = [line.split(",") for line in text.splitlines()]
    header, first = rows[0], rows[1]
    table = formation.sweep(sweep_file)
    columns = table if isinstance(table, dict) else {c: list(table[c]) for c in table.columns}
    assert list(columns) == header
    assert columns["index"] == list(range(12))
    # Runs 2k and 2k + 1 are the replicates of grid point k.
    assert columns["follower.1.controller"][:4:2] == ["bioinspired", "backstepping"]
    assert columns["replicate"][:2] == [0, 1]
    k = header.index("final_E")
    assert columns["final_E"][0] == float(first[k])
    assert all(s == "ok" for s in columns["status"])
    assert all(math.isfinite(x) for x in columns["max_E"])


def test_bad_sweeps_raise(tmp_path, sweep_file):
    bad = tmp_path / "bad.toml"
    bad.write_text('base = "paper-formation"\n[[axis]]\nkey = "estimator.alpah"\nvalues = [1.0]\n')
    with pytest.raises(formation.ScenarioError, match="alpah"):
        formation.sweep_csv(bad)
    with pytest.raises(ValueError, match="shard"):
        formation.sweep_csv(sweep_file, shard=(3, 2))
    with pytest.raises(ValueError, match="jobs"):
        formation.sweep_csv(sweep_file, jobs=0)


def _has_ray() -> bool:
    """Whether Ray is installed (a folder named ray on the path is not it)."""
    try:
        import ray
    except ImportError:
        return False
    return hasattr(ray, "init")


@pytest.mark.skipif(not _has_ray(), reason="ray is not installed")
def test_the_ray_example_gives_the_clis_rows(formation_bin, sweep_file, tmp_path):
    expected = cli_results(formation_bin, sweep_file, tmp_path / "cli")
    out = tmp_path / "ray.csv"
    result = subprocess.run(
        [sys.executable, str(REPO / "examples" / "ray_sweep.py"), str(sweep_file),
         "--shards", "3", "--out", str(out)],
        capture_output=True, text=True, timeout=600,
    )
    assert result.returncode == 0, result.stderr
    assert out.read_text() == expected
