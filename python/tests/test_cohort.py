"""Cohort runs on a Dask LocalCluster: every stride of the good files in the
Parquet dataset, an error row for each broken one, the CLI's batch agreeing."""

from __future__ import annotations

import csv
import io
import shutil
from pathlib import Path

import pandas as pd
import pytest

import shankgait
from shankgait import cohort

from conftest import run_cli

distributed = pytest.importorskip("dask.distributed")
pytest.importorskip("pyarrow")


@pytest.fixture(scope="module")
def folder(tmp_path_factory, data) -> Path:
    """22 recordings: 16 simulated walks, a left and a right one-leg file,
    2 real treadmill trials (.csv.gz), and 2 broken files."""
    folder = tmp_path_factory.mktemp("cohort")
    for i in range(16):
        shankgait.simulate(folder / f"walk{i:02d}.csv", seed=100 + i, speed_mps=0.6 + 0.05 * i, strides=8)
    pair = pd.read_csv(folder / "walk00.csv")
    for leg in ("left", "right"):
        one = pair[["time_s"] + [c for c in pair.columns if c.startswith(leg + "_")]].dropna()
        one.columns = ["time_s"] + [c[len(leg) + 1:] for c in one.columns[1:]]
        one.to_csv(folder / f"solo_{leg}.csv", index=False, float_format="%.17g")
    for path in sorted((data / "movingreality").glob("*FB*.csv.gz"))[:2]:
        shutil.copy(path, folder / path.name)
    lines = (folder / "walk01.csv").read_text().splitlines()
    lines[20] = lines[20].replace(",", ",x", 1)
    (folder / "broken_number.csv").write_text("\n".join(lines) + "\n")
    (folder / "broken_empty.csv").write_text(lines[0] + "\n")
    return folder


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    )
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


@pytest.fixture(scope="module")
def run(folder, client, tmp_path_factory):
    output = tmp_path_factory.mktemp("out")
    summary = cohort.analyze_files(folder, client=client, output=output)
    return summary, output


def direct(path: Path) -> shankgait.Result:
    """What analyze gives the file alone, its leg chosen as batch chooses it."""
    name = path.name
    if name.startswith("solo_"):
        return shankgait.analyze(**{name[5:-4]: path})
    return shankgait.analyze(path)


def test_folder_has_twenty_recordings(folder):
    assert len(cohort.recordings_in(folder)) == 22


def test_every_stride_of_the_good_files(run, folder):
    summary, output = run
    strides = cohort.read_table(output, "strides")
    good = [p for p in cohort.recordings_in(folder) if "broken" not in p]
    assert len(good) == 20
    expected = []
    for path in good:
        s = direct(Path(path)).strides
        s.insert(0, "file", pd.Series([path] * len(s), dtype=pd.StringDtype()))
        expected.append(s)
    expected = pd.concat(expected, ignore_index=True)
    assert len(strides) == len(expected) > 20 * 8
    pd.testing.assert_frame_equal(strides, expected)


def test_an_error_row_for_each_broken_file(run, folder):
    summary, output = run
    errors = cohort.read_table(output, "errors")
    assert list(errors["file"]) == [str(folder / "broken_empty.csv"), str(folder / "broken_number.csv")]
    for row in errors.to_dict("records"):
        with pytest.raises(shankgait.ShankgaitError) as caught:
            shankgait.analyze(row["file"])
        assert row["kind"] == type(caught.value).__name__
        assert row["message"] == str(caught.value)
        assert row["leg"] is pd.NA or row["leg"] is None
    failed = summary[summary["error"].notna()]
    assert list(failed["file"]) == list(errors["file"])
    assert list(failed["error"]) == list(errors["message"])


def test_summary_table_and_returned_frame(run, folder):
    summary, output = run
    table = cohort.read_table(output, "summary")
    assert [c for c, _ in cohort.SUMMARY_COLUMNS] == list(table.columns)
    assert list(summary.columns) == [c for c, _ in cohort.RESULT_COLUMNS]
    ok = summary[summary["error"].isna()].drop(columns=["error"]).reset_index(drop=True)
    pd.testing.assert_frame_equal(ok, table.astype(ok.dtypes.to_dict()))
    # Two legs for every two-leg file, one for each one-leg file.
    assert len(table) == 2 * 18 + 2
    for path, rows in table.groupby("file", sort=False):
        want = direct(Path(path))
        assert list(rows["stride_count"]) == list(want.summary["stride_count"])
        assert list(rows["speed_mps"]) == list(want.summary["speed_mps"])


def test_the_clis_batch_agrees(run, folder, cli):
    summary, _ = run
    printed = run_cli(cli, "batch", folder).stdout
    rows = list(csv.DictReader(io.StringIO(printed)))
    assert len(rows) == len(summary)
    fmt = lambda v: "" if pd.isna(v) else f"{v:.4f}"
    for row, ours in zip(rows, summary.to_dict("records")):
        assert row["file"] == ours["file"]
        if row["error"]:
            assert row["error"] == ours["error"]
            continue
        assert row["leg"] == ours["leg"]
        assert int(row["valid_strides"]) == ours["stride_count"]
        assert int(row["rejected_strides"]) == ours["rejected_stride_count"]
        for cli_key, key in [("speed_mps", "speed_mps"), ("stride_length_m", "stride_length_m"),
                             ("cadence_steps_per_min", "cadence_steps_per_min"), ("ssr", "ssr"),
                             ("distance_m", "walk_distance_m"), ("slr", "slr")]:
            assert row[cli_key] == fmt(ours[key]), (ours["file"], cli_key)


def test_own_local_cluster_and_a_list(folder, tmp_path):
    paths = [folder / "walk03.csv", folder / "broken_number.csv",
             {"left": folder / "solo_left.csv", "right": folder / "solo_right.csv"}]
    summary = cohort.analyze_files(paths, output=tmp_path / "out", sensor_to_ankle_m=0.3)
    assert list(summary["file"]) == [
        str(folder / "walk03.csv"), str(folder / "walk03.csv"), str(folder / "broken_number.csv"),
        f"{folder / 'solo_left.csv'} + {folder / 'solo_right.csv'}",
        f"{folder / 'solo_left.csv'} + {folder / 'solo_right.csv'}",
    ]
    assert set(summary["sensor_to_ankle_m"].dropna()) == {0.3}
    assert summary["error"].notna().sum() == 1
    assert len(cohort.read_table(tmp_path / "out", "errors")) == 1


def test_analyze_one_turns_every_failure_into_a_row(folder, tmp_path):
    missing = tmp_path / "missing.csv"
    tables = cohort.analyze_one(missing, {})
    assert len(tables["strides"]) == 0 and len(tables["summary"]) == 0
    row = tables["errors"].iloc[0]
    assert row["kind"] == "InputError" and row["message"].startswith(f"{missing}: ")
    nameless = tmp_path / "solo.csv"
    shutil.copy(folder / "solo_left.csv", nameless)
    row = cohort.analyze_one(nameless, {})["errors"].iloc[0]
    assert row["message"] == f"{nameless}: a one-leg file whose name says neither left nor right"
    row = cohort.analyze_one(folder / "walk00.csv", {"model": "nope"})["errors"].iloc[0]
    assert row["kind"] == "OptionError"


def test_a_leg_not_analysed_is_an_error_row_with_its_leg(walk, tmp_path, cli):
    df = pd.read_csv(walk, dtype=str, keep_default_na=False)
    still = df["right_acc_x_mps2"] != ""
    for axis, value in zip("xyz", ("9.81", "0", "0")):
        df.loc[still, f"right_acc_{axis}_mps2"] = value
        df.loc[still, f"right_gyr_{axis}_dps"] = "0"
    folder = tmp_path / "one"
    folder.mkdir()
    path = folder / "still_leg.csv"
    df.to_csv(path, index=False)
    tables = cohort.analyze_one(path, {})
    assert list(tables["summary"]["leg"]) == ["left"]
    errors = tables["errors"]
    assert list(errors["leg"]) == ["right"] and list(errors["kind"]) == ["LegNotAnalysed"]
    assert errors["message"].iloc[0] == shankgait.analyze(path).failed_legs[0]["message"]
    rows = cohort._summary_rows(tables)
    printed = list(csv.DictReader(io.StringIO(run_cli(cli, "batch", folder).stdout)))
    assert [(r["leg"], r["error"]) for r in printed] == [
        (leg, "" if pd.isna(e) else e) for leg, e in zip(rows["leg"], rows["error"])
    ]


def test_the_clis_parquet_equals_the_cohorts(run, folder, cli, tmp_path):
    # `shankgait batch --parquet` (a CLI built with --features parquet, as
    # scripts/test-python.sh builds it) writes the same dataset: the same
    # tables, columns, types, parts and values.
    _, output = run
    theirs = tmp_path / "cli"
    done = run_cli(cli, "batch", folder, "--parquet", theirs, check=False)
    if "without Parquet support" in done.stderr:
        pytest.skip("the CLI was built without --features parquet")
    assert done.returncode == 0, done.stderr
    for table in cohort.TABLES:
        ours = sorted(p.name for p in (output / table).glob("*.parquet"))
        assert sorted(p.name for p in (theirs / table).glob("*.parquet")) == ours
        pd.testing.assert_frame_equal(cohort.read_table(theirs, table), cohort.read_table(output, table))
    import pyarrow.parquet as pq

    for table in cohort.TABLES:
        part = sorted((theirs / table).glob("*.parquet"))[0]
        assert pq.read_schema(part).remove_metadata() == cohort._arrow_schema(cohort._COLUMNS[table])
