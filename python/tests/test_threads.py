"""The GIL is released while the core analyses."""

from __future__ import annotations

import threading
import time

import shankgait


def test_python_runs_while_the_core_analyses(tmp_path):
    long_walk = tmp_path / "long.csv"
    shankgait.simulate(long_walk, strides=400, seed=5)
    stamps = []
    stop = threading.Event()

    def spin():
        # Pure Python: it runs only while it holds the GIL.
        n = 0
        while not stop.is_set():
            n += 1
            if n % 2000 == 0:
                stamps.append(time.perf_counter())

    thread = threading.Thread(target=spin)
    thread.start()
    try:
        time.sleep(0.05)
        start = time.perf_counter()
        shankgait.analyze(long_walk)
        end = time.perf_counter()
    finally:
        stop.set()
        thread.join()
    assert end - start > 0.1, "the analysis is too short to tell"
    # With the GIL held for the whole call, the spinning thread could only
    # run in the first switch interval (5 ms); it ran all through.
    inside = [t for t in stamps if start + 0.03 < t < end - 0.01]
    assert len(inside) > 10


def test_threads_analyse_files_at_once(tmp_path):
    paths = []
    for seed in range(4):
        path = tmp_path / f"walk{seed}.csv"
        shankgait.simulate(path, seed=seed)
        paths.append(path)
    alone = [shankgait.analyze(p).to_json() for p in paths]
    together = [None] * len(paths)

    def run(i):
        together[i] = shankgait.analyze(paths[i]).to_json()

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(paths))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert together == alone
