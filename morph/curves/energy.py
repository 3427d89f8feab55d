"""Mean square acceleration of a curve on a manifold, to compare interpolation methods."""

from __future__ import annotations

import numpy as np

from .composite import PiecewiseBezier

__all__ = ["acceleration_energy"]


def acceleration_energy(curve: PiecewiseBezier, samples: int = 2000) -> float:
    r"""Integral of the squared covariant acceleration, by the discrete model of Manopt:

    .. math::

        \int_{t_0}^{t_n} \|\ddot\gamma\|^2\,dt \approx \sum_j h
        \left\|\frac{\operatorname{Log}_{\gamma_j}\gamma_{j+1} + \operatorname{Log}_{\gamma_j}
        \gamma_{j-1}}{h^2}\right\|^2_{\gamma_j}

    over ``samples`` intervals of equal length h (periodic for closed curves). For a C0 curve the
    value grows with ``samples`` (the kinks), for a C1 curve it converges.

    Parameters
    ----------
    curve : PiecewiseBezier
    samples : int, default: 2000
        Number of intervals of the discretisation.

    Returns
    -------
    float
    """
    t0, t1 = curve.times[0], curve.times[-1]
    ts = np.linspace(t0, t1, samples + 1)
    g = curve(ts)
    h = (t1 - t0) / samples
    m = curve.manifold
    if curve.closed:
        g = g[:-1]
        prev, nxt = np.roll(g, 1, axis=0), np.roll(g, -1, axis=0)
        mid = g
    else:
        prev, mid, nxt = g[:-2], g[1:-1], g[2:]
    acc = (m.log(mid, nxt) + m.log(mid, prev)) / h**2
    return float(np.sum(m.inner(mid, acc, acc)) * h)
