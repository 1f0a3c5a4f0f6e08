"""The run releases the GIL; Ctrl-C stops it; runs in threads agree."""

from __future__ import annotations

import _thread
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import formation


def test_another_thread_makes_progress_during_a_run() -> None:
    count = 0
    stop = threading.Event()

    def counter() -> None:
        nonlocal count
        while not stop.is_set():
            count += 1

    thread = threading.Thread(target=counter)
    thread.start()
    try:
        time.sleep(0.05)
        started = time.perf_counter()
        before = count
        run = formation.run("paper-formation", overrides={"duration": 600.0})
        during = count - before
        elapsed = time.perf_counter() - started
    finally:
        stop.set()
        thread.join()
    assert run.summary["steps"] == 600_000
    # Holding the GIL, the counter would stand still for the whole run (some
    # hundreds of milliseconds); released, it counts on at Python's speed
    # (millions a second).
    assert elapsed > 0.1, f"the run took {elapsed:.3f} s: too short to tell"
    assert during > 10_000, f"the counter moved {during} times in {elapsed:.3f} s"


def test_ctrl_c_stops_a_run() -> None:
    timer = threading.Timer(0.3, _thread.interrupt_main)
    started = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            # About ten seconds of computation if not stopped.
            formation.run("paper-formation", overrides={"duration": 6000.0})
    finally:
        timer.cancel()
    assert time.perf_counter() - started < 10.0


def test_runs_in_threads_give_the_same_numbers() -> None:
    overrides = [{"duration": 3.0, "estimator.alpha": a} for a in (5.0, 10.0, 20.0, 40.0)]
    alone = [formation.run("paper-formation", overrides=o) for o in overrides]
    with ThreadPoolExecutor(max_workers=4) as pool:
        together = list(pool.map(lambda o: formation.run("paper-formation", overrides=o), overrides))
    for a, b in zip(alone, together):
        assert a.scenario_toml == b.scenario_toml
        for name in a.columns:
            assert np.array_equal(a.timeseries[name], b.timeseries[name]), name
