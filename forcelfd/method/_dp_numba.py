"""Compiled Douglas–Peucker kernel (numba), used by :func:`forcelfd.method.simplify.douglas_peucker` when available.

Private: other modules reach it only through :mod:`forcelfd.method.simplify` (``douglas_peucker(..., backend=...)``,
:func:`forcelfd.method.simplify.dp_backends`, :func:`forcelfd.method.simplify.load_dp_kernel`).  Importing this module
imports numba (about 0.7 s) and, on the first call of :func:`load`, compiles the kernel or loads it from
numba's on-disk cache (``cache=True``: ``forcelfd/__pycache__``, or ``NUMBA_CACHE_DIR``).

The kernel is the classic algorithm with an explicit stack, one pass over each segment's interior, with the
arithmetic of the NumPy path step by step, so the kept indices are identical bit for bit (the test suite checks
that, :mod:`tests.test_simplify`):

* ``AB = B − A`` and ``AB·AB`` summed over the dimensions in order 0, 1, ...; when ``AB·AB == 0`` AB is set to
  0 and ``AB·AB`` to 1;
* for every interior point ``AP = P − A``, ``t = (AP·AB) / (AB·AB)`` (sum in order), residual ``AP − AB·t``,
  its squared length summed in order and the square root;
* the first point of largest distance is split when its distance exceeds the tolerance.

No fast-math (no reassociation, no fused multiply–add: LLVM contracts only under fast-math flags), and
``error_model="numpy"`` (IEEE division, no zero-division check: ``AB·AB`` is never 0 here).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["dp_mark", "load", "run", "transpose_into"]


_BLOCK = 256  # points per block: the block's coordinates and sums stay in L1 (12 x 256 x 8 bytes = 24 KiB)


@njit(cache=True, nogil=True, error_model="numpy")
def transpose_into(x: np.ndarray, xt: np.ndarray) -> None:  # pragma: no cover - compiled
    """Copy ``x`` (n, d) into ``xt`` (d, n, C-contiguous), in tiles of 512 rows (each read once from memory)."""
    n, d = x.shape
    for i0 in range(0, n, 512):
        i1 = min(i0 + 512, n)
        for k in range(d):
            for i in range(i0, i1):
                xt[k, i] = x[i, k]


@njit(cache=True, nogil=True, error_model="numpy")
def dp_mark(xt: np.ndarray, tol: float, keep: np.ndarray, stack: np.ndarray) -> int:  # pragma: no cover - compiled
    """Mark the points Douglas–Peucker keeps in ``keep`` (bool, n_points; the end points already True).

    ``xt`` is the C-contiguous transpose (n_dims, n_points) of the float64 points, already rescaled (see
    :func:`forcelfd.method.simplify._scale_for_range`); ``stack`` is int64 scratch of shape (n_points // 2 + 1, 2)
    (the pending segments have disjoint interiors of at least one point).  Returns the number of point-to-line
    distances computed (the work: the sum over the recursion of the segments' interior points).
    The interior of a segment is processed in blocks of ``_BLOCK`` points, dimension by dimension, so that
    the loops over the points of a block run in SIMD lanes while every point's sums still run over the
    dimensions in order.
    """
    d, n = xt.shape
    top = 0
    work = 0
    if n >= 3:
        stack[0, 0] = 0
        stack[0, 1] = n - 1
        top = 1
    ab = np.empty(d)
    a = np.empty(d)
    num = np.empty(_BLOCK)
    s2 = np.empty(_BLOCK)
    while top > 0:
        top -= 1
        s = stack[top, 0]
        e = stack[top, 1]
        for k in range(d):
            a[k] = xt[k, s]
            ab[k] = xt[k, e] - a[k]
        den = ab[0] * ab[0]
        for k in range(1, d):
            den = den + ab[k] * ab[k]
        if den == 0.0:
            for k in range(d):
                ab[k] = 0.0
            den = 1.0
        best = -1.0
        arg = -1
        for i0 in range(s + 1, e, _BLOCK):
            m = min(_BLOCK, e - i0)
            row = xt[0, i0 : i0 + m]
            ak, abk = a[0], ab[0]
            for j in range(m):
                num[j] = (row[j] - ak) * abk
            for k in range(1, d):
                row = xt[k, i0 : i0 + m]
                ak, abk = a[k], ab[k]
                for j in range(m):
                    num[j] = num[j] + (row[j] - ak) * abk
            for j in range(m):
                num[j] = num[j] / den  # the projection parameter t
            row = xt[0, i0 : i0 + m]
            ak, abk = a[0], ab[0]
            for j in range(m):
                r = (row[j] - ak) - abk * num[j]
                s2[j] = r * r
            for k in range(1, d):
                row = xt[k, i0 : i0 + m]
                ak, abk = a[k], ab[k]
                for j in range(m):
                    r = (row[j] - ak) - abk * num[j]
                    s2[j] = s2[j] + r * r
            for j in range(m):
                s2[j] = np.sqrt(s2[j])
            for j in range(m):
                if s2[j] > best:
                    best = s2[j]
                    arg = i0 + j
        work += e - s - 1
        if best > tol:
            keep[arg] = True
            if e - arg >= 2:
                stack[top, 0] = arg
                stack[top, 1] = e
                top += 1
            if arg - s >= 2:
                stack[top, 0] = s
                stack[top, 1] = arg
                top += 1
    return work


def run(x: np.ndarray, tol: float, keep: np.ndarray) -> int:
    """Douglas–Peucker on ``x`` (n, d) float64, already rescaled: marks ``keep``, returns the work.

    The buffers are NumPy allocations (so :mod:`tracemalloc` sees them): the transpose (n·d·8 bytes) and the
    stack (n·8 bytes).
    """
    n, d = x.shape
    xt = np.empty((d, n))
    transpose_into(x, xt)
    stack = np.empty((n // 2 + 1, 2), dtype=np.int64)
    return int(dp_mark(xt, tol, keep, stack))


def load() -> None:
    """Compile the kernel (or load it from numba's cache) by one call on a tiny input."""
    x = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    keep = np.zeros(3, dtype=np.bool_)
    keep[0] = keep[-1] = True
    run(x, 0.0, keep)
