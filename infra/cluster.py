"""Dask (``dask.distributed``) for sweeps and ensembles: one way to get a client.

Optional: needs the ``dask`` extra (``pip install -e '.[dask]'``). Nothing
imports dask at module level, so everything else works without it;
:func:`distributed` raises :class:`DaskMissing` (a ``ValueError``: the CLIs
print one line and exit 2) when it is not installed.

``scheduler=None`` starts a :class:`~dask.distributed.LocalCluster` of
``workers`` single-threaded worker *processes* (``nthreads=1``: the solvers
are single-threaded and the runs independent), closed on exit;
``scheduler="tcp://host:8786"`` connects to an existing cluster (started
with ``dask scheduler`` and ``dask worker --nthreads 1``), whose workers must
have the package installed. Results come back to the client; workers need
no shared file system.
"""
from __future__ import annotations

import contextlib
import os


class DaskMissing(ValueError):
    """dask.distributed is not installed."""


def distributed(what: str = "this"):
    """Return the ``dask.distributed`` module, or raise :class:`DaskMissing`."""
    try:
        from dask import distributed as dist
    except ImportError:
        raise DaskMissing(f"{what} needs dask.distributed: pip install -e '.[dask]'") from None
    return dist


@contextlib.contextmanager
def cluster_client(scheduler: str | None = None, workers: int | None = None,
                   what: str = "the Dask run"):
    """Yield a dask Client: on ``scheduler`` if given, else on a new local cluster
    of ``workers`` single-threaded processes (default: all cores)."""
    dist = distributed(what)
    if scheduler:
        try:
            client = dist.Client(scheduler, timeout="20s")
        except (OSError, TimeoutError) as exc:
            raise ValueError(f"cannot connect to the Dask scheduler {scheduler}: {exc}") from None
        with client:
            yield client
        return
    n = (os.cpu_count() or 1) if workers is None else workers
    if not isinstance(n, int) or n < 1:
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    with dist.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=None) as cluster:
        with dist.Client(cluster) as client:
            yield client


def progress_bar(total: int, initial: int, progress: bool, unit: str = "run"):
    """A tqdm bar on stderr (None when ``progress`` is false or tqdm is missing)."""
    if not progress:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, initial=initial, disable=None, leave=False, unit=unit)
