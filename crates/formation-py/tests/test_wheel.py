"""The package is one abi3 wheel (cp39-abi3) for every CPython from 3.9 on."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from importlib import metadata
from pathlib import Path

import pytest

import formation

CRATE = Path(__file__).resolve().parents[1]


def test_the_extension_uses_the_stable_abi() -> None:
    extension = Path(formation._formation.__file__)
    assert extension.name.endswith(".abi3.so") or extension.suffix == ".pyd", extension.name


def test_the_installed_wheel_is_tagged_cp39_abi3() -> None:
    dist = metadata.distribution("formation")
    wheel = dist.read_text("WHEEL")
    if wheel is None:
        pytest.skip("formation is not installed from a wheel (no WHEEL metadata)")
    tags = [line.split(":", 1)[1].strip() for line in wheel.splitlines() if line.startswith("Tag:")]
    assert tags and all(t.startswith("cp39-abi3-") for t in tags), tags
    assert dist.version == formation.__version__


@pytest.mark.skipif(
    os.environ.get("FORMATION_TEST_MATURIN") != "1",
    reason="builds the wheel from source (minutes): set FORMATION_TEST_MATURIN=1 to run it",
)
def test_maturin_builds_a_cp39_abi3_wheel(tmp_path: Path) -> None:
    maturin = shutil.which("maturin") or str(Path(sys.executable).with_name("maturin"))
    if not Path(maturin).exists():
        pytest.skip("maturin is not installed (pip install 'maturin>=1.16,<2')")
    result = subprocess.run(
        [maturin, "build", "--release", "--out", str(tmp_path), "-m", str(CRATE / "Cargo.toml")],
        capture_output=True,
        text=True,
        timeout=3600,
    )
    assert result.returncode == 0, result.stderr
    wheels = list(tmp_path.glob("*.whl"))
    assert len(wheels) == 1, wheels
    assert "-cp39-abi3-" in wheels[0].name, wheels[0].name
    with zipfile.ZipFile(wheels[0]) as z:
        names = z.namelist()
    for part in ["formation/__init__.py", "formation/__init__.pyi", "formation/py.typed"]:
        assert part in names, names
    assert any(n.startswith("formation/_formation") and n.endswith(".abi3.so") for n in names), names
