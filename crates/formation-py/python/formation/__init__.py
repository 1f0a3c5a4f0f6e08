"""The formation simulator from Python: distributed leader-follower formation
control of unicycle robots.

>>> import formation
>>> run = formation.run("paper-formation", overrides={"duration": 5.0})
>>> run.summary["steps"]
5000
>>> run.timeseries["E"][-1] > 0.0
True

A run gives the same numbers as the command-line tool's ``formation run``, bit
for bit: ``run.summary`` is its ``summary.json`` and ``run.timeseries`` its
``timeseries.csv``. See docs/python.md in the repository.
"""

from __future__ import annotations

import json
import os
import warnings
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _formation
from ._formation import RunError, ScenarioError, __version__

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

#: What a scenario argument may be: a preset name, a path, or TOML text.
ScenarioLike = Union[str, "os.PathLike[str]"]


class ScenarioWarning(UserWarning):
    """What validation found worth saying of a valid scenario (such as a
    ``max_turn_rate`` above what the wheels allow); :func:`run` issues one per
    warning, as ``formation run`` prints them on stderr."""


def _scenario_arg(scenario: ScenarioLike) -> Tuple[str, bool]:
    """The scenario argument as a string, and whether it is a path object."""
    if isinstance(scenario, str):
        return scenario, False
    if isinstance(scenario, os.PathLike):
        path = os.fspath(scenario)
        if isinstance(path, bytes):
            path = os.fsdecode(path)
        return path, True
    raise TypeError(
        "scenario must be a preset name, a path or TOML text (str or os.PathLike), "
        f"found {type(scenario).__name__}"
    )


class Run:
    """A finished run of a scenario.

    Attributes:
        name: The scenario's name.
        summary: ``summary.json``'s content, as ``json.loads`` gives it.
        summary_json: ``summary.json``'s text, as the CLI writes it (its
            ``wall_time_s`` is this run's).
        timeseries: ``timeseries.csv``'s columns by name, in the file's
            order, each a one-dimensional ``numpy.ndarray`` of ``float64``
            (one element per output row).
        scenario_toml: The scenario text as run (with the overrides applied).
        warnings: The scenario's validation warnings.
    """

    __slots__ = ("name", "summary", "summary_json", "timeseries", "scenario_toml", "warnings")

    def __init__(
        self,
        name: str,
        summary_json: str,
        timeseries: Dict[str, np.ndarray],
        scenario_toml: str,
        warnings: List[str],
    ) -> None:
        """Builds a run from its parts; :func:`run` makes them."""
        self.name = name
        self.summary_json = summary_json
        self.summary: Dict[str, Any] = json.loads(summary_json)
        self.timeseries = timeseries
        self.scenario_toml = scenario_toml
        self.warnings = warnings

    @property
    def columns(self) -> List[str]:
        """The time series' column names, in ``timeseries.csv``'s order."""
        return list(self.timeseries)

    def __len__(self) -> int:
        """The number of output rows."""
        return len(self.timeseries["t"])

    def to_pandas(self) -> "pandas.DataFrame":  # noqa: F821
        """The time series as a ``pandas.DataFrame``, with the same columns
        (``t`` among them; the index is the row number).

        Raises:
            ImportError: pandas is not installed.
        """
        try:
            import pandas
        except ImportError as e:
            raise ImportError(
                "Run.to_pandas() needs pandas, which is not installed: "
                "pip install pandas (or install formation with the extra: formation[pandas])"
            ) from e
        return pandas.DataFrame(self.timeseries, columns=self.columns)

    def __repr__(self) -> str:
        """``<formation.Run NAME: ROWS rows × COLUMNS columns>``."""
        return (
            f"<formation.Run {self.name}: {len(self)} rows x {len(self.timeseries)} columns>"
        )


def run(
    scenario: ScenarioLike = "paper-formation",
    overrides: Optional[Mapping[str, Any]] = None,
    *,
    robots: Union[None, str, Sequence[int]] = None,
    continuous: bool = False,
) -> Run:
    """Runs a scenario, as ``formation run SCENARIO`` does, in memory.

    Args:
        scenario: A preset name (see :func:`presets`), a path to a ``.toml``
            file (relative files it names are read from its folder; its name
            defaults to the file stem), or TOML text. A ``str`` is a path if it
            names an existing file, else TOML text if it contains a newline or
            a ``=``, else a preset name. An ``os.PathLike`` is always a path.
        overrides: Dotted keys set to values before validation, in order:
            ``{"duration": 20.0, "estimator.alpha": 10.0,
            "follower.2.gains": [1.0, 1.0, 1.0]}`` (followers and array
            elements counted from 1). Values: bool, int, float, str, list,
            tuple, dict (a TOML table), or NumPy scalars and arrays.
        robots: The followers written in full in the time series, as
            ``formation run --robots``: ``None`` (all of them up to 50
            followers, none above), ``"all"``, or follower numbers.
        continuous: Run the continuous-time closed loop even if the scenario
            has a ``[network]`` section (``--continuous``).

    Returns:
        The :class:`Run`: ``summary``, ``timeseries``, ``scenario_toml``.

    Raises:
        ScenarioError: The scenario cannot be used (an unknown preset, a file
            that cannot be read, a TOML or value error, an override that does
            not apply, an unknown key).
        RunError: The run diverged or failed.
        TypeError: An override's value has no TOML form (naming its key).
        ValueError: ``robots`` names no follower of the team.
        KeyboardInterrupt: Ctrl-C during the run (which stops it).

    The simulation runs with the GIL released: other Python threads go on
    meanwhile.
    """
    text, is_path = _scenario_arg(scenario)
    name, summary_json, columns, scenario_toml, found = _formation.run(
        text, is_path, overrides, robots, continuous
    )
    for w in found:
        warnings.warn(w, ScenarioWarning, stacklevel=2)
    return Run(name, summary_json, dict(columns), scenario_toml, list(found))


def check(
    scenario: ScenarioLike, overrides: Optional[Mapping[str, Any]] = None
) -> Dict[str, Any]:
    """Validates a scenario, as ``formation check`` does, and returns its facts.

    Args:
        scenario: As for :func:`run`.
        overrides: As for :func:`run`.

    Returns:
        A dict: ``name``, ``description`` (or None), ``duration``, ``dt``,
        ``sample`` (s), ``steps`` (integration steps), ``rows`` (output rows),
        ``integrator`` (``"rk4"``/``"euler"``), ``followers`` (their number),
        ``mode`` (``"distributed"``/``"global"``), ``links``, ``hears_leader``
        (follower numbers), ``lambda_min``, ``lambda_max`` (of ``H = L +
        diag(a_i0)``; None without a graph or above the size where they are
        computed), ``network_period`` (s, or None without ``[network]``),
        ``safety`` (bool), ``inputs`` (the CSV files it reads),
        ``warnings`` (list of str) and ``scenario_toml``.

    Raises:
        ScenarioError: As for :func:`run`, with the CLI's message.
    """
    text, is_path = _scenario_arg(scenario)
    return _formation.check(text, is_path, overrides)


def presets() -> List[Tuple[str, str]]:
    """The built-in presets, as ``formation presets`` lists them:
    ``[(name, description), ...]``."""
    return _formation.presets()


def preset(name: str) -> str:
    """A preset's scenario file (TOML text), as ``formation preset NAME``
    prints it: a starting point for your own.

    Raises:
        ScenarioError: No preset has that name.
    """
    return _formation.preset(name)


#: A shard of a sweep: ``(i, n)``, the i-th of n slices, 1 <= i <= n.
Shard = Tuple[int, int]


def sweep_csv(
    path: "Union[str, os.PathLike[str]]",
    shard: Optional[Shard] = None,
    jobs: Optional[int] = None,
) -> str:
    """Runs a sweep file (docs/sweeps.md), or its shard ``(i, n)``, on ``jobs``
    threads (default: every core), with the GIL released; returns its
    ``results.csv`` text, byte for byte what ``formation sweep`` writes.

    Raises:
        ScenarioError: the sweep file is invalid (the CLI's message).
        ValueError: the shard is not ``1 <= i <= n``.
    """
    if jobs is not None and jobs < 1:
        raise ValueError(f"jobs must be at least 1, found {jobs}")
    return _formation.sweep_csv(os.fspath(path), shard, jobs)


def merge_csv(parts: Sequence[str]) -> str:
    """Joins the ``results.csv`` texts of a sweep's shards (:func:`sweep_csv`
    of each ``(i, n)``) into the whole sweep's text: one header, the rows by
    run index. Raises ``ValueError`` if the headers differ or a run appears
    twice (as ``formation sweep merge`` refuses them)."""
    header: Optional[str] = None
    rows: Dict[int, str] = {}
    for k, part in enumerate(parts):
        lines = part.splitlines(keepends=True)
        if not lines:
            raise ValueError(f"part {k + 1} is empty: no header")
        if header is None:
            header = lines[0]
        elif lines[0] != header:
            raise ValueError(f"part {k + 1} has another header: not a shard of the same sweep")
        for line in lines[1:]:
            index = int(line.split(",", 1)[0])
            if index in rows:
                raise ValueError(f"run {index} is in two parts")
            rows[index] = line
    if header is None:
        raise ValueError("no parts to merge")
    return header + "".join(rows[i] for i in sorted(rows))


def _table(text: str) -> Dict[str, List[Any]]:
    """``results.csv`` text as columns: integers for ``index``, ``replicate``
    and ``seed``, floats for numbers, ``None`` for empty cells, text otherwise."""
    import csv
    import io

    reader = csv.reader(io.StringIO(text))
    header = next(reader)
    columns: Dict[str, List[Any]] = {name: [] for name in header}
    for row in reader:
        for name, cell in zip(header, row):
            value: Any
            if cell == "":
                value = None
            elif name in ("index", "replicate", "seed"):
                value = int(cell)
            else:
                try:
                    value = float(cell)
                except ValueError:
                    value = cell
            columns[name].append(value)
    return columns


def sweep(
    path: "Union[str, os.PathLike[str]]",
    shard: Optional[Shard] = None,
    jobs: Optional[int] = None,
) -> Any:
    """Runs a sweep file like :func:`sweep_csv` and returns its table: a
    ``pandas.DataFrame`` when pandas is installed, else a dict of columns
    (``results.csv``'s names; ``None`` for an empty cell). The values are those
    of the CLI's ``results.csv``, bit for bit."""
    columns = _table(sweep_csv(path, shard=shard, jobs=jobs))
    try:
        import pandas
    except ImportError:
        return columns
    return pandas.DataFrame(columns)
