"""DataFrames shaped from the result dict (conventions §4, §4.1).

Shaping only: every number is copied from the core's JSON, nothing is
estimated here. Each table has a pinned schema (column names with their
units, and dtypes) so that frames of different files concatenate and the
Parquet parts of a cohort share one schema. Keys the core adds later stay in
``Result.to_dict()`` and appear here once they are listed below.

Missing numbers (``null`` in JSON: a rejected stride's speed, a summary of
a leg without valid strides) are NaN; missing text is ``pd.NA``.
"""

from __future__ import annotations

from typing import Any, Dict, Iterable, List, Mapping, Sequence, Tuple

import pandas as pd

# dtype names: "float64", "int64", "bool", "string" (pandas' StringDtype).
Schema = Sequence[Tuple[str, str]]

#: One row per stride (conventions §4): the JSON stride keys, led by the leg
#: and the stride's index in the leg's list.
STRIDE_COLUMNS: Schema = (
    ("leg", "string"),
    ("stride", "int64"),
    ("start_s", "float64"),
    ("end_s", "float64"),
    ("duration_s", "float64"),
    ("speed_mps", "float64"),
    ("stride_length_m", "float64"),
    ("incline_pct", "float64"),
    ("toe_off_s", "float64"),
    ("heel_strike_s", "float64"),
    ("stance_s", "float64"),
    ("swing_s", "float64"),
    ("stance_pct", "float64"),
    ("swing_pct", "float64"),
    ("ssr", "float64"),
    ("valid", "bool"),
    ("reject_reason", "string"),
    ("turning", "bool"),
    ("heading_change_deg", "float64"),
    ("stairs", "string"),
)

#: The JSON keys of a leg's ``summary`` (valid strides only).
SUMMARY_KEYS: Schema = (
    ("stride_count", "int64"),
    ("speed_mps", "float64"),
    ("speed_sd_mps", "float64"),
    ("stride_length_m", "float64"),
    ("stride_time_s", "float64"),
    ("cadence_steps_per_min", "float64"),
    ("incline_pct", "float64"),
    ("stance_pct", "float64"),
    ("swing_pct", "float64"),
    ("ssr", "float64"),
    ("ambulation", "string"),
)

#: One row per analysed leg: what the leg was read from and analysed with
#: (the sensor position the pendulum used, where it came from and the
#: recording's own fit of it, used or not: ``ankle``), its summary, the
#: strides rejected, and the distance walked standing to standing
#: (``walk.distance_m``).
SUMMARY_COLUMNS: Schema = (
    ("leg", "string"),
    ("source", "string"),
    ("sample_rate_hz", "float64"),
    ("sensor_to_ankle_m", "float64"),
    ("sensor_forward_m", "float64"),
    ("ankle_source", "string"),
    ("ankle_fit_sensor_to_ankle_m", "float64"),
    ("ankle_fit_forward_m", "float64"),
    ("three_d_strides", "bool"),
    ("model", "string"),
    *SUMMARY_KEYS,
    ("rejected_stride_count", "int64"),
    ("walk_distance_m", "float64"),
)

#: Real-world outcome keys (conventions §4.1), over a recording or a day.
OUTCOME_KEYS: Schema = (
    ("stride_count", "int64"),
    ("bout_count", "int64"),
    ("walking_time_s", "float64"),
    ("distance_m", "float64"),
    ("stride_velocity_p95_mps", "float64"),
    ("stride_velocity_median_mps", "float64"),
    ("stride_length_p95_m", "float64"),
    ("stride_length_median_m", "float64"),
    ("cadence_steps_per_min", "float64"),
    ("turning_stride_count", "int64"),
    ("stair_stride_count", "int64"),
    ("wear_time_s", "float64"),
)

#: One row per leg: ``real_world`` over the whole recording.
REAL_WORLD_COLUMNS: Schema = (
    ("leg", "string"),
    *OUTCOME_KEYS,
    ("min_bout_strides", "int64"),
)

#: One row per leg and day: ``real_world.per_day``.
PER_DAY_COLUMNS: Schema = (
    ("leg", "string"),
    ("day", "string"),
    ("start_s", "float64"),
    ("end_s", "float64"),
    *OUTCOME_KEYS,
)

#: One row per counted walking bout: ``bouts``.
BOUT_COLUMNS: Schema = (
    ("leg", "string"),
    ("bout", "int64"),
    ("start_s", "float64"),
    ("end_s", "float64"),
    ("stride_count", "int64"),
    ("speed_mps", "float64"),
    ("distance_m", "float64"),
    ("walking_time_s", "float64"),
    ("cadence_steps_per_min", "float64"),
    ("incline_pct", "float64"),
    ("turning", "bool"),
    ("turning_strides", "int64"),
    ("stair_strides", "int64"),
)


def _dtype(name: str) -> Any:
    return pd.StringDtype() if name == "string" else name


def frame(rows: Iterable[Mapping[str, Any]], schema: Schema) -> pd.DataFrame:
    """A DataFrame of ``rows`` with exactly the columns and dtypes of ``schema``."""
    rows = list(rows)
    data: Dict[str, Any] = {}
    for column, dtype in schema:
        values: List[Any] = [row.get(column) for row in rows]
        if dtype == "float64":
            values = [float("nan") if v is None else v for v in values]
        elif dtype == "string":
            values = [pd.NA if v is None else str(v) for v in values]
        data[column] = pd.Series(values, dtype=_dtype(dtype))
    return pd.DataFrame(data, index=pd.RangeIndex(len(rows)))


def _legs(result: Mapping[str, Any]) -> Iterable[Tuple[str, Mapping[str, Any]]]:
    legs = result.get("legs", {})
    for leg in ("left", "right"):
        if leg in legs:
            yield leg, legs[leg]


def strides(result: Mapping[str, Any]) -> pd.DataFrame:
    rows = [
        {"leg": leg, "stride": i, **stride}
        for leg, r in _legs(result)
        for i, stride in enumerate(r.get("strides", []))
    ]
    return frame(rows, STRIDE_COLUMNS)


def summary(result: Mapping[str, Any]) -> pd.DataFrame:
    rows = []
    for leg, r in _legs(result):
        s = r.get("summary", {})
        ankle = r.get("ankle") or {}
        fit = ankle.get("fit") or {}
        rows.append(
            {
                "leg": leg,
                "source": r.get("source"),
                "sample_rate_hz": r.get("sample_rate_hz"),
                "sensor_to_ankle_m": r.get("sensor_to_ankle_m"),
                "sensor_forward_m": ankle.get("sensor_forward_m"),
                "ankle_source": ankle.get("source"),
                "ankle_fit_sensor_to_ankle_m": fit.get("sensor_to_ankle_m"),
                "ankle_fit_forward_m": fit.get("sensor_forward_m"),
                "three_d_strides": r.get("three_d_strides"),
                "model": r.get("model"),
                **{k: s.get(k) for k, _ in SUMMARY_KEYS},
                "rejected_stride_count": len(r.get("strides", [])) - s.get("stride_count", 0),
                "walk_distance_m": r.get("walk", {}).get("distance_m"),
            }
        )
    return frame(rows, SUMMARY_COLUMNS)


def real_world(result: Mapping[str, Any]) -> pd.DataFrame:
    rows = [{"leg": leg, **r.get("real_world", {})} for leg, r in _legs(result)]
    return frame(rows, REAL_WORLD_COLUMNS)


def per_day(result: Mapping[str, Any]) -> pd.DataFrame:
    rows = [
        {"leg": leg, **day}
        for leg, r in _legs(result)
        for day in r.get("real_world", {}).get("per_day", [])
    ]
    return frame(rows, PER_DAY_COLUMNS)


def bouts(result: Mapping[str, Any]) -> pd.DataFrame:
    rows = [
        {"leg": leg, "bout": i, **bout}
        for leg, r in _legs(result)
        for i, bout in enumerate(r.get("bouts", []))
    ]
    return frame(rows, BOUT_COLUMNS)
