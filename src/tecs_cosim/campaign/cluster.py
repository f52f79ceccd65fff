"""The Dask client a campaign runs on: a LocalCluster of one-thread worker processes, or a running
scheduler reached by its address."""

from __future__ import annotations

import contextlib
import logging
import os


@contextlib.contextmanager
def client(workers: int | None = None, scheduler: str | None = None):
    """A `dask.distributed.Client`, closed (with its cluster) on leaving.

    Parameters
    ----------
    workers : int, optional
        Worker processes of the LocalCluster, one thread each (default: the CPU count).
    scheduler : str, optional
        Address of a running scheduler (e.g. ``tcp://host:8786``); then no cluster is started
        and `workers` is not used.
    """
    from dask.distributed import Client, LocalCluster

    if scheduler:
        remote = Client(scheduler)
        try:
            yield remote
        finally:
            remote.close()
        return
    cluster = LocalCluster(
        n_workers=workers or os.cpu_count() or 1,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        silence_logs=logging.ERROR,
    )
    local = Client(cluster)
    try:
        yield local
    finally:
        local.close()
        cluster.close()
