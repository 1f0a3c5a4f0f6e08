"""Type stubs of the formation package (see __init__.py for the docs)."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
__all__ = [
    "Run",
    "RunError",
    "ScenarioError",
    "ScenarioWarning",
    "check",
    "merge_csv",
    "preset",
    "presets",
    "run",
    "sweep",
    "sweep_csv",
    "__version__",
]

ScenarioLike = Union[str, os.PathLike[str]]
_OverrideValue = Union[
    bool, int, float, str, Sequence[Any], Mapping[str, Any], np.generic, npt.NDArray[Any]
]

class ScenarioError(ValueError):
    """A scenario that cannot be used; the message is the CLI's."""

class RunError(RuntimeError):
    """A run that diverged or failed; the message is the library's."""

class ScenarioWarning(UserWarning):
    """A validation warning of a valid scenario."""

class Run:
    """A finished run: summary.json's content and timeseries.csv's columns."""

    name: str
    summary: Dict[str, Any]
    summary_json: str
    timeseries: Dict[str, npt.NDArray[np.float64]]
    scenario_toml: str
    warnings: List[str]
    def __init__(
        self,
        name: str,
        summary_json: str,
        timeseries: Dict[str, npt.NDArray[np.float64]],
        scenario_toml: str,
        warnings: List[str],
    ) -> None: ...
    @property
    def columns(self) -> List[str]:
        """The time series' column names, in timeseries.csv's order."""
    def __len__(self) -> int: ...
    def to_pandas(self) -> Any:
        """The time series as a pandas.DataFrame (ImportError without pandas)."""

def run(
    scenario: ScenarioLike = "paper-formation",
    overrides: Optional[Mapping[str, _OverrideValue]] = None,
    *,
    robots: Union[None, str, Sequence[int]] = None,
    continuous: bool = False,
) -> Run:
    """Runs a scenario as `formation run` does, in memory, without the GIL."""

def check(
    scenario: ScenarioLike, overrides: Optional[Mapping[str, _OverrideValue]] = None
) -> Dict[str, Any]:
    """Validates a scenario as `formation check` does; returns its facts."""

def presets() -> List[Tuple[str, str]]:
    """The built-in presets: [(name, description)]."""

def preset(name: str) -> str:
    """A preset's scenario file (TOML text)."""

Shard = Tuple[int, int]

def sweep_csv(
    path: Union[str, os.PathLike[str]],
    shard: Optional[Shard] = ...,
    jobs: Optional[int] = ...,
) -> str:
    """Runs a sweep file (or its shard ``(i, n)``); its ``results.csv`` text."""

def merge_csv(parts: Sequence[str]) -> str:
    """Joins shards' ``results.csv`` texts into the whole sweep's."""

def sweep(
    path: Union[str, os.PathLike[str]],
    shard: Optional[Shard] = ...,
    jobs: Optional[int] = ...,
) -> Any:
    """Runs a sweep file; a pandas DataFrame, or a dict of columns without pandas."""
