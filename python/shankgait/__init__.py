"""shankgait: gait analysis from shank-mounted IMUs, for Python.

Walking speed, stride length, walking inclination, gait events (toe off,
heel strike), stance/swing and left/right stride-length symmetry from one
IMU strapped to each shank, by S. Yang's method (PhD thesis, Queen's
University, 2011; after Li et al., J Biomech 2010): strides are cut at the
mid-stance "shank vertical" event, the shank angle is integrated from the
gyro, accelerations are projected to the world frame and integrated per
stride, and the inverted-pendulum velocity at both ends of each stride
corrects the drift through a sensor-error model (thesis ch. 3–4).

Everything here runs the project's Rust core — the same code and defaults
as the ``shankgait`` command line and the web page — so a file gives the
same numbers in all three. :func:`analyze` returns a :class:`Result` whose
:meth:`Result.to_dict` is exactly the JSON of ``shankgait analyze --format
json`` (conventions §4, §4.1). Nothing is estimated in Python.

Units: seconds, metres, m/s, % grade, deg/s and m/s² (conventions §1–§2);
column names carry their unit as a suffix (``speed_mps``, ``start_s``).
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import pandas as pd

from . import _core, _frames
from ._core import (
    AnalysisError,
    InputError,
    OptionError,
    ParseError,
    ShankgaitError,
)

__version__: str = _core.__version__

# The exceptions are made in the native module; they are shankgait's.
for _error in (ShankgaitError, ParseError, InputError, AnalysisError, OptionError):
    _error.__module__ = "shankgait"
del _error

#: Sensor-to-ankle distance used when none is given, m (a mid-shank adult
#: placement; conventions §3).
DEFAULT_SENSOR_TO_ANKLE_M: float = _core.DEFAULT_SENSOR_TO_ANKLE_M

#: The sensor-error models (thesis ch. 3; conventions §3), default last.
MODELS: Tuple[str, ...] = (
    "zero-velocity",
    "cabgcs",
    "cabscs",
    "cabscs-sm-analytic",
    "cabscs-sm-numeric",
)

__all__ = [
    "AnalysisError",
    "DEFAULT_SENSOR_TO_ANKLE_M",
    "InputError",
    "MODELS",
    "OptionError",
    "ParseError",
    "Result",
    "ShankgaitError",
    "Simulation",
    "analyze",
    "inspect",
    "simulate",
    "simulate_free_living",
]

PathLike = Union[str, "os.PathLike[str]"]
#: A leg's samples in memory: a DataFrame (see :func:`analyze`), or a
#: mapping / tuple of numpy arrays ``(time, acc, gyr)`` with ``time`` of
#: shape (n,) and ``acc``, ``gyr`` of shape (n, 3).
ArrayInput = Union[pd.DataFrame, Mapping[str, Any], Tuple[Any, Any, Any]]
Input = Union[PathLike, ArrayInput]


class Result:
    """The analysis of one recording (conventions §4 and §4.1).

    ``to_dict()`` is the JSON the CLI prints with ``--format json``; the
    properties are DataFrames shaped from it, one row per stride, per leg,
    per bout or per day, with the unit in each column name.
    """

    __slots__ = ("_json", "_dict")

    def __init__(self, json_text: str) -> None:
        self._json = json_text
        self._dict: Dict[str, Any] = json.loads(json_text)

    def to_dict(self) -> Dict[str, Any]:
        """The result as the CLI's JSON (a fresh copy each call)."""
        return json.loads(self._json)

    def to_json(self) -> str:
        """The JSON text exactly as ``shankgait analyze --format json``
        prints it, without the final newline."""
        return self._json

    @property
    def strides(self) -> pd.DataFrame:
        """Every stride of both legs, valid and rejected: times in s on the
        input's time axis, ``speed_mps`` (|mean sensor velocity| over the
        stride, thesis 4.2.4), ``stride_length_m`` (speed × duration),
        ``incline_pct`` (% grade), gait events ``toe_off_s`` /
        ``heel_strike_s`` and stance/swing (thesis 4.2.5), ``valid`` and
        ``reject_reason``. Rejected strides have NaN estimates."""
        return _frames.strides(self._dict)

    @property
    def summary(self) -> pd.DataFrame:
        """One row per analysed leg: means over its valid strides
        (``speed_mps``, ``speed_sd_mps``, ``stride_length_m``,
        ``cadence_steps_per_min``, …), ``rejected_stride_count``,
        ``walk_distance_m`` (standing to standing), the sensor position the
        pendulum used (``sensor_to_ankle_m``, ``sensor_forward_m``) and
        where it came from (``ankle_source``: ``"options"``, ``"data"`` or
        ``"fallback"``), the recording's own fit of it, used or not
        (``ankle_fit_sensor_to_ankle_m``, ``ankle_fit_forward_m``; NaN when
        the recording does not determine it), and ``three_d_strides``."""
        return _frames.summary(self._dict)

    @property
    def bouts(self) -> pd.DataFrame:
        """One row per counted walking bout of each leg (conventions §4.1)."""
        return _frames.bouts(self._dict)

    @property
    def real_world(self) -> pd.DataFrame:
        """One row per leg: real-world outcomes over the whole recording
        (SV95C ``stride_velocity_p95_mps``, medians, walking time, distance;
        conventions §4.1)."""
        return _frames.real_world(self._dict)

    @property
    def per_day(self) -> pd.DataFrame:
        """One row per leg and day: the same outcomes per calendar day (or
        ``day 1``, ``day 2``, … when the clock is relative)."""
        return _frames.per_day(self._dict)

    @property
    def symmetry(self) -> Dict[str, Any]:
        """``slr`` (paretic / non-paretic stride length when ``paretic`` was
        given, else left / right; thesis 4.2.5), ``paretic`` and the
        two-leg cadence."""
        return dict(self._dict["symmetry"])

    @property
    def failed_legs(self) -> List[Dict[str, Any]]:
        """Legs given but not analysed (``leg``, ``source``, ``message``);
        the other leg's result is kept."""
        return [dict(f) for f in self._dict.get("failed_legs", [])]

    @property
    def legs(self) -> Tuple[str, ...]:
        """The legs analysed, left first."""
        return tuple(leg for leg in ("left", "right") if leg in self._dict["legs"])

    def __repr__(self) -> str:
        parts = []
        for leg in self.legs:
            s = self._dict["legs"][leg]["summary"]
            speed = s.get("speed_mps")
            parts.append(
                f"{leg}: {s['stride_count']} valid strides, "
                + (f"{speed:.2f} m/s" if speed is not None else "no speed")
            )
        return f"<shankgait.Result {'; '.join(parts) or 'no leg analysed'}>"


def _option_error(reason: str) -> OptionError:
    """An OptionError worded as the core's (``invalid option: …``)."""
    error = OptionError(f"invalid option: {reason}")
    error.reason = reason
    return error


def _mapping(mapping: Any) -> Tuple[Optional[str], str]:
    """The mapping as JSON text, and its name for messages."""
    if mapping is None:
        return None, "mapping"
    if isinstance(mapping, Mapping):
        return json.dumps(mapping), "mapping"
    text = os.fspath(mapping)
    if text.lstrip().startswith("{"):
        return text, "mapping"
    try:
        with open(text, encoding="utf-8") as f:
            return f.read(), text
    except OSError as e:
        raise InputError(f"{text}: {e.strerror or e}") from None


def _is_path(value: Any) -> bool:
    return isinstance(value, (str, os.PathLike))


# Column names a DataFrame's units are read from (conventions §2 suffixes).
_TIME_UNITS = {"time_s": "s", "time_ms": "ms", "time_us": "us"}
_ACC_SUFFIX = {"mps2": "mps2", "g": "g"}
_GYR_SUFFIX = {"dps": "dps", "rps": "rps"}


def _frame_leg(
    df: pd.DataFrame, prefix: str, time_column: Optional[str], time_unit: Optional[str],
    acc_unit: Optional[str], gyr_unit: Optional[str],
) -> Tuple[np.ndarray, np.ndarray, np.ndarray, str, str, str]:
    """The arrays and units of one sensor's columns in ``df``."""
    columns = list(df.columns)
    if time_column is None:
        found = [c for c in columns if c in _TIME_UNITS]
        if not found:
            raise _option_error(
                "no time column: name it time_s, time_ms or time_us, "
                "or give time_column= and time_unit="
            )
        time_column = found[0]
    if time_column not in df.columns:
        raise _option_error(f"no column '{time_column}' in the DataFrame")
    tu = time_unit or _TIME_UNITS.get(time_column)
    if tu is None:
        raise _option_error(f"state the unit of '{time_column}' with time_unit=")

    def channel(kind: str, suffixes: Mapping[str, str], stated: Optional[str]):
        names = []
        units = set()
        for axis in "xyz":
            base = f"{prefix}{kind}_{axis}"
            hits = [c for c in columns if c == base or (
                isinstance(c, str) and c.startswith(base + "_") and c[len(base) + 1:] in suffixes
            )]
            if len(hits) != 1:
                raise _option_error(
                    f"expected one column '{base}' or '{base}_<unit>' "
                    f"({', '.join(suffixes)}), found {len(hits)}"
                )
            names.append(hits[0])
            units.add(suffixes.get(hits[0][len(base) + 1:]) if hits[0] != base else None)
        if len(units) != 1:
            raise _option_error(f"the {prefix}{kind} columns differ in unit")
        unit = units.pop() or stated
        if unit is None:
            raise _option_error(
                f"state the unit of the {prefix}{kind}_* columns "
                f"({kind}_unit=, or a suffix: {', '.join(suffixes)})"
            )
        if stated is not None and stated != unit:
            raise _option_error(
                f"{kind}_unit='{stated}' but the columns say '{unit}'"
            )
        return df[names].to_numpy(dtype="<f8"), unit

    acc, au = channel("acc", _ACC_SUFFIX, acc_unit)
    gyr, gu = channel("gyr", _GYR_SUFFIX, gyr_unit)
    time = df[time_column].to_numpy(dtype="<f8")
    # A row whose six channels of this sensor are all empty is a sample it
    # did not deliver (a two-leg file's dropped sample, as the file reader
    # reads an all-empty leg): left out, as the reader leaves it out.
    time, acc, gyr = _delivered(time, acc, gyr)
    return time, acc, gyr, tu, au, gu


def _delivered(time: np.ndarray, acc: np.ndarray, gyr: np.ndarray):
    """The samples without those whose six channels are all NaN."""
    present = ~(np.isnan(acc).all(axis=1) & np.isnan(gyr).all(axis=1))
    if present.all():
        return time, acc, gyr
    return time[present], acc[present], gyr[present]


def _array_leg(value: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    if isinstance(value, Mapping):
        try:
            parts = (value["time"], value["acc"], value["gyr"])
        except KeyError as e:
            raise _option_error(
                f"arrays given as a mapping need keys time, acc, gyr (missing {e})"
            ) from None
    else:
        parts = tuple(value)
        if len(parts) != 3:
            raise _option_error("arrays are given as (time, acc, gyr)")
    time = np.ascontiguousarray(parts[0], dtype="<f8")
    acc = np.ascontiguousarray(parts[1], dtype="<f8")
    gyr = np.ascontiguousarray(parts[2], dtype="<f8")
    n = time.shape[0] if time.ndim == 1 else -1
    if time.ndim != 1 or acc.shape != (n, 3) or gyr.shape != (n, 3):
        raise _option_error(
            "time must have shape (n,) and acc, gyr shape (n, 3); "
            f"got {time.shape}, {acc.shape}, {gyr.shape}"
        )
    return _delivered(time, acc, gyr)


def analyze(
    file: Optional[Input] = None,
    *,
    left: Optional[Input] = None,
    right: Optional[Input] = None,
    sensor_to_ankle_m: Optional[float] = None,
    sensor_to_ankle_left_m: Optional[float] = None,
    sensor_to_ankle_right_m: Optional[float] = None,
    ankle_from_data: bool = False,
    pendulum_reference: Optional[str] = None,
    model: Optional[str] = None,
    bias: Optional[str] = None,
    paretic: Optional[str] = None,
    mapping: Union[None, PathLike, Mapping[str, Any]] = None,
    mounting_left: Optional[str] = None,
    mounting_right: Optional[str] = None,
    strides_3d: bool = False,
    time_column: Optional[str] = None,
    time_unit: Optional[str] = None,
    acc_unit: Optional[str] = None,
    gyr_unit: Optional[str] = None,
) -> Result:
    """Analyse a recording: one two-leg ``file``, or ``left`` and/or ``right``.

    Inputs are file paths — canonical CSV, ``.csv.gz``, device exports and
    ``.cwa``: whatever ``shankgait analyze`` reads, read in chunks so a
    recording of days fits in bounded memory — or samples in memory:

    * a pandas DataFrame with a time column (``time_s``, ``time_ms`` or
      ``time_us``, or ``time_column=`` with ``time_unit=``) and columns
      ``acc_x``…``gyr_z`` (prefixed ``left_`` / ``right_`` in a two-leg
      frame), their unit given by a suffix as in conventions §2
      (``acc_x_mps2``, ``acc_x_g``, ``gyr_x_dps``, ``gyr_x_rps``) or by
      ``acc_unit=`` / ``gyr_unit=``;
    * numpy arrays ``(time, acc, gyr)`` (or a mapping with those keys),
      shapes (n,), (n, 3), (n, 3), with all three units stated
      (``time_unit`` s, ms or us; ``acc_unit`` mps2 or g; ``gyr_unit`` dps
      or rps).

    A row where all six channels of a sensor are NaN is a sample that
    sensor did not deliver (as an all-empty leg in a two-leg file) and is
    left out; any other NaN makes the core reject the leg. A canonical CSV
    read with pandas gives exactly the file's result (pandas < 3 needs
    ``read_csv(..., float_precision="round_trip")`` for that: its default
    parser can be one unit in the last place off). Sensor axes are
    the sensor's own (any mounting; alignment is the
    core's job). Times need not be evenly spaced.

    Options (conventions §3; the CLI's defaults):

    * ``sensor_to_ankle_m`` — distance from the sensor to the ankle joint
      along the shank, m (both legs; default 0.25 m, mid-shank on an
      adult), or per leg with ``sensor_to_ankle_left_m`` / ``_right_m``.
      It sets the inverted-pendulum velocity (thesis 4.2.3).
    * ``ankle_from_data`` — for the legs given no distance, use the
      sensor's position relative to the ankle fitted to the recording
      (reported per leg under ``ankle`` in :meth:`Result.to_dict`; off by
      default: on real walks it made speeds worse, docs/accuracy.md §6).
    * ``pendulum_reference`` — where the pendulum boundary conditions are
      taken: ``"centred"`` (default: averaged over the foot flat centred on
      each shank-vertical instant, at most 0.1 s), ``"after-before"``,
      ``"instant"`` (the thesis, Eq. 5.5; docs/accuracy.md §7) or
      ``"before-corrected"`` (the foot flat before both instants, carried
      with the stride's own correction; §8).
    * ``model`` — sensor-error model, one of :data:`MODELS` (default
      ``cabscs-sm-numeric``; thesis ch. 3). ``bias`` — the bias direction
      the ``cabscs-sm-*`` models assume.
    * ``paretic`` — ``"left"`` or ``"right"``: SLR becomes paretic /
      non-paretic stride length.
    * ``mapping`` — the explicit column/unit mapping of a file (a dict, JSON
      text, or a JSON file, as ``shankgait inspect`` prints under
      ``mapping``). ``mounting_left`` / ``mounting_right`` — a manual
      mounting such as ``"sagittal=-z,up=+x"``.
    * ``strides_3d`` — integrate each stride in 3-D (the gyroscope's full
      orientation, 3-D pendulum references) instead of in the sagittal
      plane, as the CLI's ``--strides-3d``; each leg's result says which
      (``three_d_strides``). Off by default: on simulated free living it
      brings turning strides from 2.5–6.7 % to 0.9–1.7 % speed error, but
      its references are at the instants (not ``pendulum_reference``), so
      real treadmill strides read as with ``"instant"`` (bias +0.06 m/s
      against +0.03), and 4 of 10 trials' SLR leave 1 ± 0.03
      (docs/accuracy.md §2).
      Needs ``model`` ``cabgcs``, ``cabscs`` or ``cabscs-sm-numeric`` with
      ``bias="shank-axis"``.

    Raises :class:`ParseError` (with ``file``, ``line``, ``column``),
    :class:`InputError`, :class:`AnalysisError` or :class:`OptionError`,
    all :class:`ShankgaitError`, with the message the CLI prints. The GIL is
    released while the core works, so threads analyse files in parallel.
    """
    given = [(None, file), ("left", left), ("right", right)]
    given = [(leg, value) for leg, value in given if value is not None]
    # Every option every input takes, all keys present (the core's Choices).
    common: _core.Choices = {
        "sensor_to_ankle_m": None if sensor_to_ankle_m is None else float(sensor_to_ankle_m),
        "sensor_to_ankle_left_m": sensor_to_ankle_left_m,
        "sensor_to_ankle_right_m": sensor_to_ankle_right_m,
        "ankle_from_data": bool(ankle_from_data),
        "pendulum_reference": pendulum_reference,
        "model": model,
        "bias": bias,
        "paretic": paretic,
        "mounting_left": mounting_left,
        "mounting_right": mounting_right,
        "strides_3d": bool(strides_3d),
    }
    if all(_is_path(value) for _, value in given):
        mapping_json, mapping_name = _mapping(mapping)
        paths = {("file" if leg is None else leg): os.fspath(v) for leg, v in given}  # type: ignore[arg-type]
        return Result(
            _core.analyze_files(
                paths.get("file"), paths.get("left"), paths.get("right"), common,
                mapping_json=mapping_json, mapping_name=mapping_name,
            )
        )
    if any(_is_path(value) for _, value in given):
        raise _option_error("give every input as a path, or every input in memory")
    if mapping is not None:
        raise _option_error("a mapping is for files; in memory, name the columns")
    legs = []
    units = None
    for leg, value in given:
        if isinstance(value, pd.DataFrame):
            prefixes = ["left_", "right_"] if leg is None else [""]
            for prefix in prefixes:
                side = leg or prefix.rstrip("_")
                t, a, g, *u = _frame_leg(value, prefix, time_column, time_unit, acc_unit, gyr_unit)
                legs.append((side, f"DataFrame ({side} leg)", t, a, g))
                units = _same_units(units, tuple(u))
        else:
            if leg is None:
                raise _option_error(
                    "arrays are one sensor's: give them as left= or right="
                )
            if time_unit is None or acc_unit is None or gyr_unit is None:
                raise _option_error(
                    "state the units of arrays: time_unit= (s, ms, us), "
                    "acc_unit= (mps2, g), gyr_unit= (dps, rps)"
                )
            t, a, g = _array_leg(value)
            legs.append((leg, f"arrays ({leg} leg)", t, a, g))
            units = _same_units(units, (time_unit, acc_unit, gyr_unit))
    # No input at all took the path branch (the core words it as the CLI).
    tu, au, gu = units  # type: ignore[misc]
    return Result(
        _core.analyze_arrays(
            # tobytes() is row-major whatever the memory order.
            [(leg, name, t.tobytes(), a.tobytes(), g.tobytes()) for leg, name, t, a, g in legs],
            common, time_unit=tu, acc_unit=au, gyr_unit=gu,
        )
    )


def _same_units(known: Optional[tuple], units: tuple) -> tuple:
    if known is not None and known != units:
        raise _option_error(
            f"the legs' units differ ({known} and {units}): convert one"
        )
    return units


class Simulation:
    """A simulated recording written to ``path``, with its ground truth
    (the simulator's ``truth`` JSON as a dict: per-stride true speed,
    stride length, events; conventions and thesis ch. 5)."""

    __slots__ = ("path", "truth")

    def __init__(self, path: str, truth_json: str) -> None:
        self.path = path
        self.truth: Dict[str, Any] = json.loads(truth_json)

    def __repr__(self) -> str:
        return f"<shankgait.Simulation {self.path!r}>"


def simulate(
    out: PathLike,
    *,
    truth: Optional[PathLike] = None,
    speed_mps: Optional[float] = None,
    incline_pct: Optional[float] = None,
    strides: Optional[int] = None,
    rate_hz: Optional[float] = None,
    seed: Optional[int] = None,
    ideal: bool = False,
) -> Simulation:
    """Write a simulated walk to ``out`` (canonical two-leg CSV), like
    ``shankgait simulate --out OUT``: by default the bundled demo, 1.1 m/s
    on the level, 20 steady strides, 3 s of standing at both ends, lateral
    mounts 0.25 m above the ankle, realistic sensor errors, 100 Hz.

    ``speed_mps`` (0.3–1.8 m/s), ``incline_pct`` (−10…+10 % grade),
    ``strides`` (steady strides per leg), ``rate_hz`` (50–500 Hz),
    ``seed``; ``ideal`` turns every sensor error off. ``truth`` also writes
    the ground truth as the CLI's ``--truth`` JSON. The same options give
    the same file as the CLI, byte for byte.
    """
    out = os.fspath(out)
    truth_json = _core.simulate_walk(
        out, speed_mps=speed_mps, incline_pct=incline_pct, strides=strides,
        rate_hz=rate_hz, seed=seed, ideal=ideal,
    )
    if truth is not None:
        with open(os.fspath(truth), "w", encoding="utf-8") as f:
            f.write(truth_json + "\n")
    return Simulation(out, truth_json)


def simulate_free_living(
    out: PathLike,
    *,
    hours: Optional[float] = None,
    days: Optional[float] = None,
    truth: Optional[PathLike] = None,
    start: Optional[str] = None,
    absolute_time: bool = False,
    non_wear_nights: bool = False,
    config: Optional[Mapping[str, Any]] = None,
    speed_mps: Optional[float] = None,
    rate_hz: Optional[float] = None,
    seed: Optional[int] = None,
    ideal: bool = False,
) -> Simulation:
    """Write hours to days of simulated free living to ``out`` (gzip when
    it ends in ``.gz``), streamed, like ``shankgait simulate --free-living``:
    mostly rest with walking bouts, stairs, turns and cycling, with the
    truth's real-world outcomes (conventions §4.1).

    ``hours`` or ``days`` (up to 7); ``start`` the clock at the first
    sample (e.g. ``"2026-03-02T08:00"``); ``absolute_time`` writes
    ``time_unix_s``; ``non_wear_nights`` takes the sensors off at night;
    ``config`` a ``FreeLivingConfig`` dict to start from; ``speed_mps`` the
    usual walking speed.
    """
    out = os.fspath(out)
    truth_json = _core.simulate_free_living(
        out, hours=hours, days=days, start=start, absolute_time=absolute_time,
        non_wear_nights=non_wear_nights,
        config_json=None if config is None else json.dumps(config),
        speed_mps=speed_mps, rate_hz=rate_hz, seed=seed, ideal=ideal,
    )
    if truth is not None:
        with open(os.fspath(truth), "w", encoding="utf-8") as f:
            f.write(truth_json + "\n")
    return Simulation(out, truth_json)


def inspect(path: PathLike) -> Dict[str, Any]:
    """What ``shankgait inspect FILE`` prints, as a dict: a text file's
    detected layout, units, sampling rate and exact row count (with the
    ``mapping`` that :func:`analyze` accepts), or a device file's header
    under ``device``."""
    return json.loads(_core.inspect(os.fspath(path)))
