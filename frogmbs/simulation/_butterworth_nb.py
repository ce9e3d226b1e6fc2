"""The numba kernel of :mod:`frogmbs.simulation.butterworth` (imported only when numba is already loaded)."""

from __future__ import annotations

import numpy as np
from numba import njit
from .. import _numba_cache  # noqa: F401  (before the kernels: their cache stamp)


@njit(cache=True)
def filter_columns_nb(sos, x, state):
    """Cascade of transposed direct form II sections along axis 0 of ``x`` (n, m), every column independently;
    ``sos`` rows ``[b0, b1, b2, 1, a1, a2]``; ``state`` (n_sections, 2, m) updated in place. Same operations, in
    the same order, as ``butterworth._filter_columns_numpy``."""
    n, m = x.shape
    ns = sos.shape[0]
    y = np.empty_like(x)
    for i in range(n):
        for j in range(m):
            v = x[i, j]
            for s in range(ns):
                w = sos[s, 0] * v + state[s, 0, j]
                state[s, 0, j] = sos[s, 1] * v - sos[s, 4] * w + state[s, 1, j]
                state[s, 1, j] = sos[s, 2] * v - sos[s, 5] * w
                v = w
            y[i, j] = v
    return y
