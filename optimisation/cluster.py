"""The dask cluster a sweep may run on, kept apart from the sweep so that the command line can
name its errors without importing the simulator: a client of an existing scheduler, or a
LocalCluster of single-threaded worker processes here."""

from __future__ import annotations

import os

SCHEDULER_ENV = "DASK_SCHEDULER_ADDRESS"


class DaskMissing(RuntimeError):
    """dask.distributed is not installed: a one-line error naming the extra and how to do without it."""


def connect(scheduler: str | None = None, workers: int = 2, local: bool = False):
    """A dask client: on ``scheduler`` (or $DASK_SCHEDULER_ADDRESS) when given and not ``local``,
    else a LocalCluster of ``workers`` single-threaded processes on this machine. Without the dask
    extra installed, :class:`DaskMissing`."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise DaskMissing("the sweep's dask workers need the dask extra (pip install 'seat-rig[dask]'); "
                          f"or run it in this process (leave out --scheduler and --workers, and unset "
                          f"${SCHEDULER_ENV})") from None

    address = None if local else scheduler or os.environ.get(SCHEDULER_ENV)
    if address:
        return Client(address, timeout="10s")
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    return Client(cluster)
