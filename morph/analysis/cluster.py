"""Analysis on a Dask cluster: checking the client, and sums over blocks of shapes.

The statistics that are sums over shapes (the Fréchet mean's gradient, the variance) or over
pairs of shapes (the distance matrix) split into blocks that ``dask.distributed`` workers compute
independently; the calling process only adds the blocks' results. Connect with
``distributed.Client("tcp://scheduler:8786")`` (or ``Client(LocalCluster())`` on one machine) and
pass the client; dask is an optional dependency (``pip install 'morph-shapes[dask]'``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..errors import InvalidInputError

__all__ = ["check_client", "block_sum"]


def check_client(client) -> None:
    """Raise unless ``client`` looks like a ``distributed.Client`` (submit, scatter, gather).

    Parameters
    ----------
    client : object
    """
    if not all(hasattr(client, name) for name in ("submit", "scatter", "gather")):
        raise InvalidInputError(
            f"`client` must be a dask.distributed Client, got {type(client).__name__}")


def block_sum(client, func: Callable, parts: list, *args) -> np.ndarray:
    """sum_b func(part_b, *args) over blocks already scattered to the workers, the terms
    computed there; ``args`` are sent once to every worker.

    Parameters
    ----------
    client : distributed.Client
    func : callable
    parts : list of futures
    *args
        Further arguments of ``func``.

    Returns
    -------
    ndarray
    """
    shared = [client.scatter(a, broadcast=True, hash=False) for a in args]
    terms = client.gather([client.submit(func, p, *shared, pure=False) for p in parts])
    return np.sum(terms, axis=0)
