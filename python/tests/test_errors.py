"""Bad input raises the documented exceptions with the CLI's message."""

from __future__ import annotations

import pytest

import shankgait

from conftest import run_cli


def cli_message(cli, *args) -> str:
    done = run_cli(cli, "analyze", *args, check=False)
    assert done.returncode != 0
    return done.stderr.strip().removeprefix("shankgait: ")


def test_parse_error_names_file_line_and_column(walk, tmp_path, cli):
    lines = walk.read_text().splitlines()
    fields = lines[10].split(",")
    fields[1] = "abc"
    lines[10] = ",".join(fields)
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(shankgait.ParseError) as caught:
        shankgait.analyze(bad)
    e = caught.value
    assert (e.file, e.line, e.column) == (str(bad), 11, "left_acc_x_mps2")
    assert e.reason == "'abc' is not a number"
    assert str(e) == f"{bad}: line 11, column left_acc_x_mps2: 'abc' is not a number"
    assert str(e) == cli_message(cli, bad)
    assert isinstance(e, shankgait.ShankgaitError) and isinstance(e, ValueError)


def test_missing_file_is_an_input_error(tmp_path, cli):
    missing = tmp_path / "missing.csv"
    with pytest.raises(shankgait.InputError) as caught:
        shankgait.analyze(missing)
    assert caught.value.file == str(missing)
    assert str(caught.value) == cli_message(cli, missing)


def test_no_walking_is_an_analysis_error(walk, tmp_path, cli):
    standing = tmp_path / "standing.csv"
    standing.write_text("\n".join(walk.read_text().splitlines()[:200]) + "\n")
    with pytest.raises(shankgait.AnalysisError) as caught:
        shankgait.analyze(standing)
    assert "no walking found" in caught.value.reason
    assert str(caught.value) == cli_message(cli, standing)


@pytest.mark.parametrize(
    "kwargs, cli_args",
    [
        ({"sensor_to_ankle_m": -1}, ["--sensor-to-ankle", "-1"]),
        ({"sensor_to_ankle_left_m": 1.5}, ["--sensor-to-ankle-left", "1.5"]),
        ({"model": "nope"}, None),
        ({"paretic": "middle"}, None),
        ({"mapping": {"separator": ","}}, None),
    ],
    ids=["negative-distance", "long-distance", "model", "paretic", "mapping"],
)
def test_bad_options_are_option_errors(walk, cli, kwargs, cli_args):
    with pytest.raises(shankgait.OptionError) as caught:
        shankgait.analyze(walk, **kwargs)
    assert str(caught.value).startswith("invalid option: ")
    assert caught.value.reason
    if cli_args:
        assert str(caught.value) == cli_message(cli, walk, *cli_args)


def test_no_input(cli):
    with pytest.raises(shankgait.OptionError) as caught:
        shankgait.analyze()
    assert str(caught.value) == cli_message(cli)


def test_bad_arrays():
    with pytest.raises(shankgait.OptionError, match="state the units"):
        shankgait.analyze(left=([0.0, 0.01], [[0, 0, 9.81]] * 2, [[0, 0, 0]] * 2))
    with pytest.raises(shankgait.OptionError, match="shape"):
        shankgait.analyze(left=([0.0, 0.01], [[0, 0]] * 2, [[0, 0, 0]] * 2),
                          time_unit="s", acc_unit="mps2", gyr_unit="dps")
    with pytest.raises(shankgait.OptionError, match="unknown time unit"):
        shankgait.analyze(left=([0.0, 0.01], [[0, 0, 9.81]] * 2, [[0, 0, 0]] * 2),
                          time_unit="h", acc_unit="mps2", gyr_unit="dps")


def test_exceptions_are_shankgaits():
    for cls in (shankgait.ParseError, shankgait.InputError, shankgait.AnalysisError, shankgait.OptionError):
        assert issubclass(cls, shankgait.ShankgaitError)
        assert cls.__module__ == "shankgait"
