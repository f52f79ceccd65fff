"""Shared timing helper of the benchmark scripts."""

from __future__ import annotations

import statistics
import time


def median_us_per_step(run, steps: int | None = None, repeats: int = 5) -> float:
    """Median over `repeats` of the wall time per step [us]; `run(steps)` returns the steps done
    (or None, then `steps` is used)."""
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        done = run(steps) if steps is not None else run()
        samples.append((time.perf_counter() - t0) / (done or steps) * 1e6)
    return statistics.median(samples)
