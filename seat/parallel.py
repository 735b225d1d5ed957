"""Simulations on every core: the compiled kernel releases the GIL (``nogil``), and so do numpy's
and scipy's FFTs, so threads run a batch of runs in parallel without copying the recordings."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

T = TypeVar("T")
R = TypeVar("R")


def workers() -> int:
    """Threads for a batch: the cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def thread_map(fn: Callable[[T], R], items: Iterable[T]) -> list[R]:
    """``[fn(x) for x in items]`` on :func:`workers` threads, in order; the first exception is raised.
    The first item runs alone, so that whatever numba compiles on first use is compiled once."""
    items = list(items)
    if len(items) < 2 or workers() < 2:
        return [fn(x) for x in items]
    first = fn(items[0])
    with ThreadPoolExecutor(max_workers=min(workers(), len(items) - 1)) as pool:
        return [first, *pool.map(fn, items[1:])]
