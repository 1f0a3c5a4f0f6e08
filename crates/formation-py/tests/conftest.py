"""Shared fixtures of the formation Python tests.

FORMATION_BIN: the path of the CLI binary (`cargo build --release -p
formation-cli` makes target/release/formation); the tests that compare the
Python package with the CLI are skipped without it.
"""

from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path
from typing import List

import pytest


@pytest.fixture(scope="session")
def formation_bin() -> str:
    """The CLI binary of FORMATION_BIN; skips the test when unset."""
    path = os.environ.get("FORMATION_BIN")
    if not path:
        pytest.skip(
            "FORMATION_BIN is not set: set it to the `formation` CLI binary "
            "(cargo build --release -p formation-cli; target/release/formation) "
            "to compare the package with the CLI"
        )
    if not Path(path).is_file():
        pytest.fail(f"FORMATION_BIN={path} is not a file")
    return path


def cli(binary: str, *args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """Runs the CLI with `args`, capturing its output as text."""
    return subprocess.run(
        [binary, *args], cwd=cwd, capture_output=True, text=True, timeout=600
    )


def cli_error(result: subprocess.CompletedProcess) -> str:
    """The message of a failed CLI command: its stderr without `error: `."""
    assert result.returncode != 0, result
    text = result.stderr
    assert text.startswith("error: "), text
    return text[len("error: "):].rstrip("\n")


def shortened(text: str, duration: float) -> str:
    """A scenario text with its top-level `duration` replaced."""
    new, count = re.subn(
        r"^duration = .*$", f"duration = {duration!r}", text, count=1, flags=re.M
    )
    assert count == 1
    return new


def read_csv(path: Path) -> tuple[List[str], List[List[float]]]:
    """A timeseries.csv's header and columns, parsed with Python's float
    (correctly rounded, so exact for the shortest round-trip digits)."""
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    columns: List[List[float]] = [[] for _ in header]
    for line in lines[1:]:
        for column, field in zip(columns, line.split(",")):
            column.append(float(field))
    return header, columns
