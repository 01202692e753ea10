"""Shared fixtures: the CLI to compare with, the real recordings, mappings.

The CLI is ``$SHANKGAIT_CLI``, else ``$CARGO_TARGET_DIR/release/shankgait``,
else ``<repo>/target/release/shankgait`` (build it with ``cargo build
--release --bin shankgait``; scripts/test-python.sh does). The recordings
are ``$SHANKGAIT_DATA``, else ``<repo>/../shared/data``.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _cli() -> Path:
    if os.environ.get("SHANKGAIT_CLI"):
        return Path(os.environ["SHANKGAIT_CLI"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "shankgait"


CLI = _cli()
DATA = Path(os.environ.get("SHANKGAIT_DATA", REPO.parent / "shared" / "data"))

# The mappings of the real data sets, as the Rust tests use them
# (ColumnMapping::marpino_shanks, tests/real_tenmeter.rs with docs/tenmeter.md's
# gyro scale 2).
MARPINO_MAPPING = {
    "separator": ",",
    "left": {
        "time": {"kind": "column", "column": "lshank_time", "unit": "ms"},
        "acc": {"columns": ["lshank_acc_x", "lshank_acc_y", "lshank_acc_z"], "unit": "g", "scale": 1e-4},
        "gyr": {"columns": ["lshank_gyro_x", "lshank_gyro_y", "lshank_gyro_z"], "unit": "dps", "scale": 0.01},
    },
    "right": {
        "time": {"kind": "column", "column": "rshank_time", "unit": "ms"},
        "acc": {"columns": ["rshank_acc_x", "rshank_acc_y", "rshank_acc_z"], "unit": "g", "scale": 1e-4},
        "gyr": {"columns": ["rshank_gyro_x", "rshank_gyro_y", "rshank_gyro_z"], "unit": "dps", "scale": 0.01},
    },
}
TENMETER_MAPPING = {
    "single": {
        "time": {"kind": "row_index", "rate_hz": 100},
        "acc": {"columns": ["acc_x_g", "acc_y_g", "acc_z_g"], "unit": "g"},
        "gyr": {"columns": ["gyr_x_dps", "gyr_y_dps", "gyr_z_dps"], "unit": "dps", "scale": 2},
    }
}


@pytest.fixture(scope="session")
def cli() -> Path:
    if not CLI.is_file():
        pytest.fail(f"the CLI to compare with is not built: {CLI} (see tests/conftest.py)")
    return CLI


def run_cli(cli: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    done = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"shankgait {' '.join(map(str, args))} failed: {done.stderr}")
    return done


def cli_json(cli: Path, *args: str) -> dict:
    return json.loads(run_cli(cli, "analyze", "--format", "json", *args).stdout)


@pytest.fixture(scope="session")
def data() -> Path:
    if not DATA.is_dir():
        pytest.fail(f"the real recordings are not at {DATA} (set SHANKGAIT_DATA)")
    return DATA


@pytest.fixture(scope="session")
def walk(tmp_path_factory, cli) -> Path:
    """The CLI's demo walk (seed 7), written by the CLI."""
    path = tmp_path_factory.mktemp("walk") / "walk.csv"
    run_cli(cli, "simulate", "--out", path, "--seed", "7")
    return path
