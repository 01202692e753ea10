"""shankgait.analyze equals `shankgait analyze --format json` to the last digit.

Both run the same Rust core and the module hands back the JSON text the CLI
prints, so the comparison is on the text itself (which pins every digit)
and on the parsed dicts.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import shankgait

from conftest import MARPINO_MAPPING, TENMETER_MAPPING, run_cli


def same_as_cli(cli: Path, result: shankgait.Result, *cli_args: str) -> None:
    printed = run_cli(cli, "analyze", "--format", "json", *cli_args).stdout
    assert result.to_json() + "\n" == printed
    assert result.to_dict() == json.loads(printed)


def test_simulate_writes_the_clis_file(tmp_path, cli):
    ours = tmp_path / "ours.csv"
    theirs = tmp_path / "theirs.csv"
    sim = shankgait.simulate(ours, seed=11, speed_mps=0.9, incline_pct=-3, strides=12, truth=tmp_path / "t.json")
    run_cli(cli, "simulate", "--out", theirs, "--seed", "11", "--speed", "0.9", "--incline", "-3",
            "--strides", "12", "--truth", tmp_path / "t_cli.json")
    assert ours.read_bytes() == theirs.read_bytes()
    assert (tmp_path / "t.json").read_bytes() == (tmp_path / "t_cli.json").read_bytes()
    assert sim.truth == json.loads((tmp_path / "t_cli.json").read_text())


@pytest.mark.parametrize(
    "kwargs, args",
    [
        ({}, []),
        ({"model": "zero-velocity"}, ["--model", "zero-velocity"]),
        ({"model": "cabgcs", "paretic": "left"}, ["--model", "cabgcs", "--paretic", "left"]),
        ({"sensor_to_ankle_m": 0.3, "sensor_to_ankle_right_m": 0.2},
         ["--sensor-to-ankle", "0.3", "--sensor-to-ankle-right", "0.2"]),
        ({"model": "cabscs-sm-analytic", "paretic": "right"},
         ["--model", "cabscs-sm-analytic", "--paretic", "right"]),
        ({"ankle_from_data": True, "sensor_to_ankle_right_m": 0.2},
         ["--ankle-from-data", "--sensor-to-ankle-right", "0.2"]),
        ({"pendulum_reference": "instant"}, ["--pendulum-reference", "instant"]),
        ({"strides_3d": True}, ["--strides-3d"]),
    ],
    ids=["defaults", "zero-velocity", "cabgcs-paretic", "sensor-to-ankle", "analytic",
         "ankle-from-data", "instant", "strides-3d"],
)
def test_simulated_walk(walk, cli, kwargs, args):
    same_as_cli(cli, shankgait.analyze(walk, **kwargs), str(walk), *args)


def test_two_leg_file_given_as_left(walk, cli):
    # The CLI takes a two-leg file's left sensor for --left; so does analyze.
    result = shankgait.analyze(left=walk)
    same_as_cli(cli, result, "--left", str(walk))
    assert result.legs == ("left",)


def test_free_living_hours(tmp_path, cli):
    path = tmp_path / "day.csv.gz"
    sim = shankgait.simulate_free_living(path, hours=2, start="2026-03-02T08:00", absolute_time=True, seed=3)
    theirs = tmp_path / "day_cli.csv.gz"
    run_cli(cli, "simulate", "--free-living", "--hours", "2", "--start", "2026-03-02T08:00",
            "--absolute-time", "--seed", "3", "--out", theirs, "--truth", tmp_path / "truth.json")
    assert sim.truth == json.loads((tmp_path / "truth.json").read_text())
    result = shankgait.analyze(path)
    same_as_cli(cli, result, str(path))
    d = result.to_dict()
    # The real-world outcomes of a long recording (conventions §4.1) as frames.
    rw = result.real_world
    assert list(rw["leg"]) == ["left", "right"]
    for _, row in rw.iterrows():
        expected = d["legs"][row["leg"]]["real_world"]
        assert row["stride_count"] == expected["stride_count"]
        assert row["bout_count"] == expected["bout_count"] > 1
        assert row["distance_m"] == expected["distance_m"]
    per_day = result.per_day
    assert len(per_day) == sum(len(d["legs"][leg]["real_world"]["per_day"]) for leg in ("left", "right"))
    assert set(per_day["day"]) == {"2026-03-02"}
    assert len(result.bouts) == sum(len(d["legs"][leg]["bouts"]) for leg in ("left", "right"))


def movingreality(data: Path):
    return sorted((data / "movingreality").glob("*.csv.gz"))


def test_movingreality(data, cli):
    files = movingreality(data)
    assert len(files) == 18
    for path in files:
        same_as_cli(cli, shankgait.analyze(path, sensor_to_ankle_m=0.25), str(path), "--sensor-to-ankle", "0.25")


def test_marpino_with_a_mapping(data, cli, tmp_path):
    mapping = tmp_path / "marpino.json"
    mapping.write_text(json.dumps(MARPINO_MAPPING))
    files = sorted((data / "marpino").glob("*.csv.gz"))[::6]
    assert len(files) >= 10
    for path in files:
        args = (str(path), "--mapping", str(mapping))
        try:
            result = shankgait.analyze(path, mapping=MARPINO_MAPPING)
        except shankgait.ShankgaitError as error:
            done = run_cli(cli, "analyze", *args, check=False)
            assert done.stderr.strip() == f"shankgait: {error}"
            continue
        same_as_cli(cli, result, *args)
        # The mapping as a JSON file path gives the same.
        assert shankgait.analyze(path, mapping=mapping).to_json() == result.to_json()


def test_tenmeter_left_and_right_files(data, cli, tmp_path):
    mapping = tmp_path / "tenmeter.json"
    mapping.write_text(json.dumps(TENMETER_MAPPING))
    folder = data / "tenmeter"
    pairs = [("NO10_Shank-left_IMU_10.csv.gz", "NO10_Shank-right_IMU_3.csv.gz"),
             ("NO1_Shank-left_IMU_10.csv.gz", None)]
    for left, right in pairs:
        kwargs = {"left": folder / left, "mapping": mapping}
        args = ["--left", str(folder / left), "--mapping", str(mapping)]
        if right:
            kwargs["right"] = folder / right
            args += ["--right", str(folder / right)]
        same_as_cli(cli, shankgait.analyze(**kwargs), *args)


def test_inspect_equals_cli(walk, data, cli):
    for path in (walk, movingreality(data)[0], data / "tenmeter" / "NO1_Shank-left_IMU_10.csv.gz"):
        try:
            found = shankgait.inspect(path)
        except shankgait.ShankgaitError as error:
            # tenmeter's `sample` counter needs a rate: both refuse it alike.
            done = run_cli(cli, "inspect", path, check=False)
            assert done.returncode != 0 and done.stderr.strip() == f"shankgait: {error}"
            continue
        assert found == json.loads(run_cli(cli, "inspect", path).stdout)
