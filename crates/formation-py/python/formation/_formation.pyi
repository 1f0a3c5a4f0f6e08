"""Type stubs of the Rust extension formation._formation (use the formation package)."""

from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np
import numpy.typing as npt

__version__: str
__all__ = [
    "__version__",
    "ScenarioError",
    "RunError",
    "run",
    "check",
    "presets",
    "preset",
    "sweep_csv",
]

class ScenarioError(ValueError): ...
class RunError(RuntimeError): ...

def run(
    scenario: str,
    is_path: bool = False,
    overrides: Optional[Mapping[str, Any]] = None,
    robots: Any = None,
    continuous: bool = False,
) -> Tuple[str, str, List[Tuple[str, npt.NDArray[np.float64]]], str, List[str]]: ...
def check(
    scenario: str, is_path: bool = False, overrides: Optional[Mapping[str, Any]] = None
) -> Dict[str, Any]: ...
def presets() -> List[Tuple[str, str]]: ...
def preset(name: str) -> str: ...

def sweep_csv(path: str, shard: Optional[Tuple[int, int]] = ..., jobs: Optional[int] = ...) -> str: ...
