"""Timing on a shared, noisy machine: interleaved blocks, medians, ratios from one run.

Absolute times on these machines drift by tens of percent from one minute
to the next. `measure` therefore times every subject in short blocks,
taking turns, so that all of them see the same conditions, and reports the
median per-call time of each; ratios between subjects of one call are what
a report should lean on.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Timing:
    """Per-call times of one subject, in microseconds."""

    median: float
    """Median over the blocks."""
    low: float
    """25th percentile."""
    high: float
    """75th percentile."""
    calls: int
    """Calls per block."""

    def summary(self) -> dict[str, float | int]:
        """JSON-ready figures."""
        return {
            "median_us": self.median,
            "p25_us": self.low,
            "p75_us": self.high,
            "calls_per_block": self.calls,
        }


def measure(
    subjects: Mapping[str, Callable[[], object]], *, rounds: int = 15, block_seconds: float = 0.02
) -> dict[str, Timing]:
    """Time each callable; see the module documentation.

    Each subject is first warmed up and calibrated to a block of about
    ``block_seconds``; then ``rounds`` rounds time one block of every subject,
    in an order that rotates from round to round.
    """
    names = list(subjects)
    calls = {}
    for name in names:
        function = subjects[name]
        function()
        count = 1
        while True:
            start = time.perf_counter()
            for _ in range(count):
                function()
            if time.perf_counter() - start >= block_seconds / 4 or count >= 1 << 20:
                break
            count *= 2
        calls[name] = max(1, int(count * block_seconds / max(time.perf_counter() - start, 1e-9)))
    samples: dict[str, list[float]] = {name: [] for name in names}
    for round_index in range(rounds):
        shift = round_index % len(names)
        for name in names[shift:] + names[:shift]:
            function, count = subjects[name], calls[name]
            start = time.perf_counter()
            for _ in range(count):
                function()
            samples[name].append((time.perf_counter() - start) / count * 1e6)
    result = {}
    for name in names:
        low, median, high = np.percentile(samples[name], [25, 50, 75])
        result[name] = Timing(float(median), float(low), float(high), calls[name])
    return result
