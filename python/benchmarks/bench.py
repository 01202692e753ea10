"""Benchmarks of the Python package (issue #11), recorded in docs/benchmarks.md.

Not a test: it prints what it measured. Run from the repository root after
scripts/test-python.sh (which builds the CLI and installs the wheel in
$CARGO_TARGET_DIR/python-venv):

    target/python-venv/bin/python -P python/benchmarks/bench.py [--hour FILE] [--files N]

1. Call overhead: ``shankgait.analyze(path)`` (in process, JSON text back
   and parsed by ``to_dict()``; then the strides DataFrame) against the CLI
   (``shankgait analyze FILE --format json``: a process, its start-up and
   its output) on a short trial and on a one-hour walk.
2. Cohort throughput: ``cohort.analyze_files`` over a folder of simulated
   walks on a LocalCluster of 1 and of 2 single-threaded worker processes,
   and the CLI's ``batch`` (all cores) over the same folder: files/s and
   MB/s, each the best of three runs, cluster start-up excluded.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import shankgait
from shankgait import cohort


def cli_path() -> Path:
    if os.environ.get("SHANKGAIT_CLI"):
        return Path(os.environ["SHANKGAIT_CLI"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", "target"))
    return target / "release" / "shankgait"


def timed(run, repeats: int) -> list[float]:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return times


def row(what: str, times: list[float]) -> str:
    return f"| {what} | {statistics.median(times) * 1000:.1f} ms | {min(times) * 1000:.1f}–{max(times) * 1000:.1f} ms | {len(times)} |"


def overhead(cli: Path, path: Path, repeats: int) -> None:
    size = path.stat().st_size / 1e6
    print(f"\n{path.name}: {size:.1f} MB, {repeats} runs each (median, range, runs)")
    print("| call | median | range | runs |\n|---|---|---|---|")
    print(row("CLI `analyze --format json` (process)", timed(
        lambda: subprocess.run([str(cli), "analyze", str(path), "--format", "json"],
                               check=True, capture_output=True), repeats)))
    print(row("`shankgait.analyze(path)`", timed(lambda: shankgait.analyze(path), repeats)))
    print(row("`analyze(path).to_dict()`", timed(lambda: shankgait.analyze(path).to_dict(), repeats)))
    print(row("`analyze(path).strides`", timed(lambda: shankgait.analyze(path).strides, repeats)))
    result = shankgait.analyze(path)
    print(row("`.to_dict()` of a result alone", timed(result.to_dict, repeats)))


def throughput(cli: Path, folder: Path) -> None:
    from dask.distributed import Client, LocalCluster

    files = sorted(folder.glob("*.csv"))
    megabytes = sum(f.stat().st_size for f in files) / 1e6
    print(f"\n{len(files)} files, {megabytes:.1f} MB; best of 3 runs")
    print("| route | time | files/s | MB/s |\n|---|---|---|---|")
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          dashboard_address=":0") as cluster, Client(cluster) as client:
            # A first run imports the package in each worker and is left out.
            cohort.analyze_files(files[:workers], client=client)
            with tempfile.TemporaryDirectory() as out:
                best = min(timed(lambda: cohort.analyze_files(folder, client=client, output=out), 3))
        print(f"| `cohort.analyze_files`, {workers} worker{'s' if workers > 1 else ''} | {best:.2f} s | "
              f"{len(files) / best:.2f} | {megabytes / best:.1f} |")
    best = min(timed(lambda: subprocess.run([str(cli), "batch", str(folder)], check=True,
                                            capture_output=True), 3))
    print(f"| CLI `batch` ({os.cpu_count()} cores) | {best:.2f} s | {len(files) / best:.2f} | {megabytes / best:.1f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hour", type=Path, help="a one-hour walk (else simulated: 3 300 strides)")
    parser.add_argument("--files", type=int, default=24, help="recordings in the cohort folder")
    args = parser.parse_args()
    cli = cli_path()
    if not cli.is_file():
        sys.exit(f"the CLI is not built: {cli}")
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        short = work / "walk.csv"
        shankgait.simulate(short, seed=7)
        overhead(cli, short, 20)
        hour = args.hour
        if hour is None:
            hour = work / "hour.csv"
            shankgait.simulate(hour, seed=3, strides=3300)
        overhead(cli, hour, 5)
        folder = work / "cohort"
        folder.mkdir()
        for seed in range(args.files):
            shankgait.simulate(folder / f"walk-{seed:02}.csv", seed=seed, strides=120)
        throughput(cli, folder)


if __name__ == "__main__":
    main()
