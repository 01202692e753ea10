"""Cohort runs on Dask: one analysis per recording, a Parquet dataset out.

:func:`analyze_files` maps :func:`shankgait.analyze` over recordings with
``dask.distributed`` (a ``Client`` you pass, or a local cluster started for
the run) and streams each file's tables into a Parquet dataset as soon as
its analysis is back::

    OUTPUT/strides/part-00000.parquet   every stride of every analysed file
    OUTPUT/summary/part-00000.parquet   one row per analysed file and leg
    OUTPUT/errors/part-00000.parquet    one row per file (or leg) that failed

Each table has one pinned schema (``STRIDES_SCHEMA`` …), so
``pandas.read_parquet(OUTPUT / "strides")`` reads the dataset back whole.
A file that cannot be read or analysed becomes a row of ``errors`` with the
core's message; it never stops the cohort.

Which files and legs are analysed follows ``shankgait batch``: a folder
gives its ``*.csv``, ``*.csv.gz`` and ``*.cwa`` files sorted by name; a
two-leg file is analysed as such, a one-leg file as the leg its name says
(``left`` or ``right``). An item may also be a mapping ``{"left": path,
"right": path}`` for a pair of one-leg files.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import pandas as pd

from . import _core, _frames, _mapping, analyze

PathLike = Union[str, "os.PathLike[str]"]
Item = Union[PathLike, Mapping[str, PathLike]]

_FILE = (("file", "string"),)
#: ``strides``: the file, then :data:`shankgait._frames.STRIDE_COLUMNS`.
STRIDES_COLUMNS = _FILE + tuple(_frames.STRIDE_COLUMNS)
#: ``summary``: the file, the per-leg summary, and the file's SLR.
SUMMARY_COLUMNS = _FILE + tuple(_frames.SUMMARY_COLUMNS) + (("slr", "float64"),)
#: ``errors``: the file, the leg when only one leg failed (else NA), the
#: exception's class (``ParseError``, ``InputError``, ``AnalysisError``,
#: ``OptionError``, ``LegNotAnalysed`` for a failed leg of a file whose
#: other leg was analysed, or a Python error's class) and its message.
ERRORS_COLUMNS = (
    ("file", "string"),
    ("leg", "string"),
    ("kind", "string"),
    ("message", "string"),
)

TABLES = ("strides", "summary", "errors")
_COLUMNS = {"strides": STRIDES_COLUMNS, "summary": SUMMARY_COLUMNS, "errors": ERRORS_COLUMNS}


def recordings_in(folder: PathLike) -> List[str]:
    """The recordings of ``folder`` that ``shankgait batch`` analyses:
    ``*.csv``, ``*.csv.gz``, ``*.cwa`` (any case), sorted by name."""
    folder = os.fspath(folder)
    names = sorted(
        os.path.join(folder, name)
        for name in os.listdir(folder)
        if name.lower().endswith((".csv", ".csv.gz", ".cwa"))
    )
    if not names:
        raise _core.InputError(f"{folder}: no .csv, .csv.gz or .cwa recordings in this folder")
    return names


def _leg_from_name(path: str) -> Optional[str]:
    name = os.path.basename(path).lower()
    left, right = "left" in name, "right" in name
    if left and not right:
        return "left"
    if right and not left:
        return "right"
    return None


def _label(item: Item) -> str:
    if isinstance(item, Mapping):
        return " + ".join(os.fspath(item[leg]) for leg in ("left", "right") if leg in item)
    return os.fspath(item)


def analyze_one(item: Item, options: Mapping[str, Any]) -> Dict[str, pd.DataFrame]:
    """The three tables of one recording (run on a Dask worker). Never
    raises for bad data: a failure is a row of ``errors``."""
    label = _label(item)
    try:
        if isinstance(item, Mapping):
            legs: Dict[str, Any] = {leg: os.fspath(p) for leg, p in item.items()}
            result = analyze(**legs, **options)
        else:
            path = os.fspath(item)
            mapping_json, mapping_name = _mapping(options.get("mapping"))
            if _core.is_one_leg_file(path, mapping_json=mapping_json, mapping_name=mapping_name):
                leg = _leg_from_name(path)
                if leg is None:
                    raise _core.InputError(
                        f"{path}: a one-leg file whose name says neither left nor right"
                    )
                one: Dict[str, Any] = {leg: path}
                result = analyze(**one, **options)
            else:
                result = analyze(path, **options)
    except BaseException as error:  # noqa: BLE001 - every failure is a row
        # BaseException, not Exception: a panic in the core would arrive as
        # pyo3's PanicException, which derives from BaseException. The core
        # promises not to panic on input; if it ever does, that file is a
        # row of errors and the cohort goes on.
        if isinstance(error, (KeyboardInterrupt, SystemExit)):
            raise
        return {
            "strides": _frames.frame([], STRIDES_COLUMNS),
            "summary": _frames.frame([], SUMMARY_COLUMNS),
            "errors": _frames.frame(
                [{"file": label, "kind": type(error).__name__, "message": str(error)}],
                ERRORS_COLUMNS,
            ),
        }
    strides = result.strides
    strides.insert(0, "file", pd.Series([label] * len(strides), dtype=pd.StringDtype()))
    summary = result.summary
    summary.insert(0, "file", pd.Series([label] * len(summary), dtype=pd.StringDtype()))
    slr = result.symmetry.get("slr")
    summary["slr"] = pd.Series([float("nan") if slr is None else slr] * len(summary), dtype="float64")
    errors = _frames.frame(
        [
            {"file": label, "leg": f["leg"], "kind": "LegNotAnalysed", "message": f["message"]}
            for f in result.failed_legs
        ],
        ERRORS_COLUMNS,
    )
    return {"strides": strides, "summary": summary, "errors": errors}


def _arrow_schema(columns: Sequence[Tuple[str, str]]):
    import pyarrow as pa

    types = {"string": pa.string(), "float64": pa.float64(), "int64": pa.int64(), "bool": pa.bool_()}
    return pa.schema([(name, types[dtype]) for name, dtype in columns])


def _write(output: Path, table: str, part: int, df: pd.DataFrame) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    arrow = pa.Table.from_pandas(df, schema=_arrow_schema(_COLUMNS[table]), preserve_index=False)
    path = output / table / f"part-{part:05d}.parquet"
    tmp = path.with_suffix(".parquet.tmp")
    pq.write_table(arrow, tmp)
    os.replace(tmp, path)


def read_table(output: PathLike, table: str) -> pd.DataFrame:
    """One table of a cohort's Parquet dataset, with its pinned dtypes,
    rows in the order of the run's inputs."""
    import pyarrow.parquet as pq

    folder = Path(os.fspath(output)) / table
    columns = _COLUMNS[table]
    parts = sorted(folder.glob("part-*.parquet"))
    if not parts:
        return _frames.frame([], columns)
    schema = _arrow_schema(columns)
    rows = pd.concat([pq.read_table(p, schema=schema).to_pandas() for p in parts], ignore_index=True)
    return rows.astype({c: _frames._dtype(d) for c, d in columns})


def analyze_files(
    paths: Union[PathLike, Iterable[Item]],
    client: Any = None,
    output: Optional[PathLike] = None,
    **options: Any,
) -> pd.DataFrame:
    """Analyse every recording of ``paths`` (a folder, or an iterable of
    files and ``{"left": …, "right": …}`` pairs) on Dask and return one row
    per file and leg: the per-leg summary, the file's SLR and, for a file
    or leg that failed, its ``error`` (NA otherwise).

    ``client`` is a ``dask.distributed.Client``; without one a
    ``LocalCluster`` with one single-threaded worker process per CPU is
    started for the run and closed after it (its processes import the main
    module: in a script, call this under ``if __name__ == "__main__":``). ``output`` is the folder of
    the Parquet dataset (``strides``, ``summary``, ``errors``; created, and
    emptied of a previous run's parts); each file's parts are written as
    soon as its analysis returns, so memory holds one file's tables at a
    time. ``options`` are :func:`shankgait.analyze`'s (``sensor_to_ankle_m``,
    ``model``, ``paretic``, ``mapping``, …), the same for every file.
    """
    from dask.distributed import Client, LocalCluster, as_completed

    if isinstance(paths, (str, os.PathLike)) and os.path.isdir(os.fspath(paths)):
        items: List[Item] = list(recordings_in(paths))
    elif isinstance(paths, (str, os.PathLike)):
        items = [paths]
    else:
        items = list(paths)
    options = dict(options)
    out: Optional[Path] = None
    if output is not None:
        out = Path(os.fspath(output))
        for table in TABLES:
            (out / table).mkdir(parents=True, exist_ok=True)
            for old in (out / table).glob("part-*.parquet"):
                old.unlink()

    own_cluster = None
    if client is None:
        own_cluster = LocalCluster(
            n_workers=os.cpu_count() or 1, threads_per_worker=1, processes=True,
            dashboard_address=":0",
        )
        client = Client(own_cluster)
    try:
        futures = client.map(analyze_one, items, options=options, pure=False)
        index = {future.key: i for i, future in enumerate(futures)}
        rows: List[Optional[pd.DataFrame]] = [None] * len(items)
        for future in as_completed(futures):
            i = index[future.key]
            tables = future.result()
            future.release()
            if out is not None:
                for table in TABLES:
                    _write(out, table, i, tables[table])
            rows[i] = _summary_rows(tables)
    finally:
        if own_cluster is not None:
            client.close()
            own_cluster.close()
    frames = [df for df in rows if df is not None]
    return pd.concat(frames, ignore_index=True) if frames else _summary_rows(
        {"summary": _frames.frame([], SUMMARY_COLUMNS), "errors": _frames.frame([], ERRORS_COLUMNS)}
    )


#: The returned summary: :data:`SUMMARY_COLUMNS` and ``error``; its counts
#: are nullable (``Int64``), NA on the row of a file that failed.
RESULT_COLUMNS = tuple(
    (name, "Int64" if dtype == "int64" else dtype) for name, dtype in SUMMARY_COLUMNS
) + (("error", "string"),)


def _summary_rows(tables: Mapping[str, pd.DataFrame]) -> pd.DataFrame:
    summary = tables["summary"].copy()
    summary["error"] = pd.Series([pd.NA] * len(summary), dtype=pd.StringDtype())
    errors = tables["errors"]
    failed = _frames.frame(
        [
            {"file": e["file"], "leg": None if pd.isna(e["leg"]) else e["leg"], "error": e["message"]}
            for e in errors.to_dict("records")
        ],
        RESULT_COLUMNS,
    )
    both = [df for df in (summary, failed) if len(df)]
    if not both:
        return _frames.frame([], RESULT_COLUMNS)
    return pd.concat(both, ignore_index=True).astype(
        {c: _frames._dtype(d) for c, d in RESULT_COLUMNS}
    )
