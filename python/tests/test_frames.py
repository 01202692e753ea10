"""The DataFrames: columns and dtypes pinned, values copied from the dict."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

import shankgait
from shankgait import _frames

STRIDES = [
    ("leg", "string"), ("stride", "int64"), ("start_s", "float64"), ("end_s", "float64"),
    ("duration_s", "float64"), ("speed_mps", "float64"), ("stride_length_m", "float64"),
    ("incline_pct", "float64"), ("toe_off_s", "float64"), ("heel_strike_s", "float64"),
    ("stance_s", "float64"), ("swing_s", "float64"), ("stance_pct", "float64"),
    ("swing_pct", "float64"), ("ssr", "float64"), ("valid", "bool"),
    ("reject_reason", "string"), ("turning", "bool"), ("heading_change_deg", "float64"),
    ("stairs", "string"),
]
SUMMARY = [
    ("leg", "string"), ("source", "string"), ("sample_rate_hz", "float64"),
    ("sensor_to_ankle_m", "float64"), ("sensor_forward_m", "float64"),
    ("ankle_source", "string"), ("ankle_fit_sensor_to_ankle_m", "float64"),
    ("ankle_fit_forward_m", "float64"), ("three_d_strides", "bool"),
    ("model", "string"), ("stride_count", "int64"),
    ("speed_mps", "float64"), ("speed_sd_mps", "float64"), ("stride_length_m", "float64"),
    ("stride_time_s", "float64"), ("cadence_steps_per_min", "float64"),
    ("incline_pct", "float64"), ("stance_pct", "float64"), ("swing_pct", "float64"),
    ("ssr", "float64"), ("ambulation", "string"), ("rejected_stride_count", "int64"),
    ("walk_distance_m", "float64"),
]


def read_csv_exact(path) -> pd.DataFrame:
    """The CSV as the core reads it: every decimal to its nearest double.
    pandas < 3 parses with its fast C parser by default, which can be a
    unit in the last place off; 3.0 parses round-trip exact by default (and
    deprecates the argument)."""
    if int(pd.__version__.split(".")[0]) < 3:
        return pd.read_csv(path, float_precision="round_trip")
    return pd.read_csv(path)


def dtypes(df: pd.DataFrame):
    return [(c, "string" if isinstance(t, pd.StringDtype) else str(t)) for c, t in df.dtypes.items()]


def same(value, expected):
    if expected is None:
        return value is None or value is pd.NA or (isinstance(value, float) and math.isnan(value))
    return value == expected


@pytest.fixture(scope="module")
def result(walk):
    return shankgait.analyze(walk)


def test_strides_columns_and_dtypes(result):
    assert dtypes(result.strides) == STRIDES


def test_summary_columns_and_dtypes(result):
    assert dtypes(result.summary) == SUMMARY


def test_other_frames_pinned(result):
    assert dtypes(result.bouts) == [(c, t) for c, t in _frames.BOUT_COLUMNS]
    assert dtypes(result.real_world) == [(c, t) for c, t in _frames.REAL_WORLD_COLUMNS]
    assert dtypes(result.per_day) == [(c, t) for c, t in _frames.PER_DAY_COLUMNS]


def test_every_json_key_has_a_column(result):
    # A key the core adds to a stride, summary or outcome shows up here, so
    # the frames are extended on purpose rather than silently missing it.
    d = result.to_dict()
    leg = d["legs"]["left"]
    assert set(leg["strides"][0]) == {c for c, _ in STRIDES} - {"leg", "stride"}
    assert set(leg["summary"]) == {c for c, _ in _frames.SUMMARY_KEYS}
    outcomes = set(leg["real_world"]) - {"per_day", "min_bout_strides", "bout_lengths"}
    assert outcomes == {c for c, _ in _frames.OUTCOME_KEYS}
    assert set(leg["bouts"][0]) == {c for c, _ in _frames.BOUT_COLUMNS} - {"leg", "bout"}


def test_strides_hold_the_dicts_values(result):
    d = result.to_dict()
    frame = result.strides
    expected = [(leg, i, s) for leg in ("left", "right") for i, s in enumerate(d["legs"][leg]["strides"])]
    assert len(frame) == len(expected)
    for row, (leg, i, stride) in zip(frame.to_dict("records"), expected):
        assert row["leg"] == leg and row["stride"] == i
        for key, value in stride.items():
            assert same(row[key], value), (leg, i, key)


def test_summary_holds_the_dicts_values(result):
    d = result.to_dict()
    for row in result.summary.to_dict("records"):
        leg = d["legs"][row["leg"]]
        for key, value in leg["summary"].items():
            assert same(row[key], value), key
        assert row["rejected_stride_count"] == len(leg["strides"]) - leg["summary"]["stride_count"]
        assert same(row["walk_distance_m"], leg["walk"]["distance_m"])
        assert row["source"] == leg["source"]
        assert row["ankle_source"] == leg["ankle"]["source"]
        assert same(row["sensor_forward_m"], leg["ankle"]["sensor_forward_m"])
        assert same(row["ankle_fit_sensor_to_ankle_m"], leg["ankle"]["fit"]["sensor_to_ankle_m"])
        assert same(row["ankle_fit_forward_m"], leg["ankle"]["fit"]["sensor_forward_m"])
        assert row["three_d_strides"] == leg["three_d_strides"]


def test_frames_of_one_leg_and_empty(walk):
    result = shankgait.analyze(left=walk)
    assert list(result.summary["leg"]) == ["left"]
    assert set(result.strides["leg"]) == {"left"}
    empty = _frames.strides({"legs": {}})
    assert len(empty) == 0 and dtypes(empty) == STRIDES


def test_dataframe_input_equals_the_file(walk):
    # The CLI's CSV read by pandas gives the file's analysis exactly:
    # read round-trip exact, the decimals are the file's doubles, and a
    # row with one leg's six channels empty is that leg's dropped sample.
    from_file = shankgait.analyze(walk).to_dict()
    from_frame = shankgait.analyze(read_csv_exact(walk)).to_dict()
    for leg in ("left", "right"):
        assert from_frame["legs"][leg].pop("source") == f"DataFrame ({leg} leg)"
        from_file["legs"][leg].pop("source")
    assert from_frame == from_file


def test_arrays_in_other_units(walk):
    df = pd.read_csv(walk)
    want = shankgait.analyze(walk, sensor_to_ankle_m=0.25).summary
    for leg in ("left", "right"):
        def cols(kind, unit, leg=leg):
            return [f"{leg}_{kind}_{a}_{unit}" for a in "xyz"]

        arrays = {
            "time": df["time_s"].to_numpy() * 1000.0,
            "acc": df[cols("acc", "mps2")].to_numpy() / 9.81,
            "gyr": np.deg2rad(df[cols("gyr", "dps")].to_numpy()),
        }
        got = shankgait.analyze(**{leg: arrays}, time_unit="ms", acc_unit="g", gyr_unit="rps").summary
        row = want[want["leg"] == leg].iloc[0]
        # Converted twice (here and back in the core), equal to rounding.
        assert got["stride_count"].iloc[0] == row["stride_count"]
        assert got["speed_mps"].iloc[0] == pytest.approx(row["speed_mps"], rel=1e-9)
        assert got["stride_length_m"].iloc[0] == pytest.approx(row["stride_length_m"], rel=1e-9)


def test_dataframe_units_from_suffix_or_stated(walk):
    df = read_csv_exact(walk)
    left = df[["time_s"] + [c for c in df.columns if c.startswith("left_")]]
    left.columns = ["t"] + [c[len("left_"):].rsplit("_", 1)[0] for c in left.columns[1:]]
    with pytest.raises(shankgait.OptionError, match="state the unit"):
        shankgait.analyze(left=left, time_column="t", time_unit="s")
    got = shankgait.analyze(left=left, time_column="t", time_unit="s", acc_unit="mps2", gyr_unit="dps")
    want = shankgait.analyze(left=walk)
    assert got.strides.drop(columns=[]).equals(want.strides)
