"""Type stubs of the native module ``shankgait._core`` (python/src/lib.rs).

Use the package's functions (``shankgait.analyze`` …); these are their
thin native halves, returning the CLI's JSON text.
"""

from typing import List, Optional, Tuple, TypedDict

__version__: str
DEFAULT_SENSOR_TO_ANKLE_M: float

class ShankgaitError(ValueError):
    """Any failure of shankgait on bad input or options; the message is the core's."""

class ParseError(ShankgaitError):
    """The input text could not be read as samples."""
    file: str
    line: int
    column: str
    reason: str

class InputError(ShankgaitError):
    """The input as a whole is unusable (missing, no rows, missing channels, ...)."""
    file: str
    reason: str

class AnalysisError(ShankgaitError):
    """The data were read but cannot be analysed (no walking, too short, ...)."""
    leg: str
    reason: str

class OptionError(ShankgaitError):
    """An option given by the caller is out of range or unknown."""
    reason: str

class Choices(TypedDict):
    """The options every input takes, every key present (``None`` when not given)."""
    sensor_to_ankle_m: Optional[float]
    sensor_to_ankle_left_m: Optional[float]
    sensor_to_ankle_right_m: Optional[float]
    ankle_from_data: bool
    pendulum_reference: Optional[str]
    model: Optional[str]
    bias: Optional[str]
    paretic: Optional[str]
    mounting_left: Optional[str]
    mounting_right: Optional[str]
    strides_3d: bool

def analyze_files(
    file: Optional[str],
    left: Optional[str],
    right: Optional[str],
    choices: Choices,
    *,
    mapping_json: Optional[str] = None,
    mapping_name: str = "mapping",
) -> str: ...
def analyze_arrays(
    legs: List[Tuple[str, str, bytes, bytes, bytes]],
    choices: Choices,
    *,
    time_unit: str = "s",
    acc_unit: str = "mps2",
    gyr_unit: str = "dps",
) -> str: ...
def simulate_walk(
    out: str,
    *,
    speed_mps: Optional[float] = None,
    incline_pct: Optional[float] = None,
    strides: Optional[int] = None,
    rate_hz: Optional[float] = None,
    seed: Optional[int] = None,
    ideal: bool = False,
) -> str: ...
def simulate_free_living(
    out: str,
    *,
    hours: Optional[float] = None,
    days: Optional[float] = None,
    start: Optional[str] = None,
    absolute_time: bool = False,
    non_wear_nights: bool = False,
    config_json: Optional[str] = None,
    speed_mps: Optional[float] = None,
    rate_hz: Optional[float] = None,
    seed: Optional[int] = None,
    ideal: bool = False,
) -> str: ...
def inspect(path: str) -> str: ...
def is_one_leg_file(
    path: str, *, mapping_json: Optional[str] = None, mapping_name: str = "mapping"
) -> bool: ...
