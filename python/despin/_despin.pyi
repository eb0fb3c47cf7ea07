# Type stubs of the native module (despin's own use; the API is despin/__init__.py).
from typing import Any, Callable, Dict, List, Optional, Tuple

import pyarrow

__version__: str

class Scenario:
    @staticmethod
    def embedded(name: str) -> Scenario: ...
    @staticmethod
    def from_file(path: str) -> Scenario: ...
    @staticmethod
    def from_text(text: str, source: str = ...) -> Scenario: ...
    name: str
    description: str
    runs: int
    seed: int
    text: str
    source: str
    def expand(self) -> pyarrow.Table: ...

def scenarios() -> List[Dict[str, Any]]: ...
def simulate(scenario: Scenario, run: int) -> Tuple[pyarrow.Table, pyarrow.Table, Optional[str]]: ...
def run_campaign(
    scenario: Scenario,
    out_dir: str,
    threads: Optional[int] = ...,
    resume: bool = ...,
    shard: Optional[str] = ...,
    format: Optional[str] = ...,
    progress: str = ...,
    on_progress: Optional[Callable[[int, int, int, str], None]] = ...,
    sensitivity: bool = ...,
) -> Optional[str]: ...
def extend_campaign(
    out_dir: str,
    runs: Optional[int] = ...,
    draws_per_object: Optional[int] = ...,
    threads: Optional[int] = ...,
    format: Optional[str] = ...,
    progress: str = ...,
    on_progress: Optional[Callable[[int, int, int, str], None]] = ...,
) -> None: ...
def analyze(dir: str, format: Optional[str] = ...) -> None: ...
def read_table(path: str) -> pyarrow.Table: ...
def check_campaign(dir: str) -> str: ...
def zero_copy_probe(n: int) -> Tuple[pyarrow.Table, int]: ...
def plot(input: str, orbits: Optional[str] = ..., out_dir: Optional[str] = ..., format: str = ...) -> List[str]: ...
def field(
    epoch: str, lat_deg: float, lon_deg: float, alt_km: float, model: str = ..., degree: int = ...
) -> Dict[str, Any]: ...
