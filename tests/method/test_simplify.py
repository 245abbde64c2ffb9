"""Tests of forcelfd.method.simplify: N-D Douglas–Peucker against a recursive reference, and Visvalingam–Whyatt."""

from __future__ import annotations

import contextlib
import itertools
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import forcelfd.method.simplify as S
from forcelfd.core.errors import ForceLfDError
from forcelfd.method.simplify import douglas_peucker, max_deviation, simplify, visvalingam_whyatt

SETTINGS = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])


# ----------------------------------------------------------------------------------------------------------
# references, written as plainly as possible
# ----------------------------------------------------------------------------------------------------------
def ref_distance(p: list[float], a: list[float], b: list[float]) -> float:
    """Distance of p to the line through a and b (to a when they coincide), scalar arithmetic in order."""
    d = len(p)
    ap = [p[k] - a[k] for k in range(d)]
    ab = [b[k] - a[k] for k in range(d)]
    den = ab[0] * ab[0]
    for k in range(1, d):
        den = den + ab[k] * ab[k]
    if den == 0.0:
        r = ap
    else:
        num = ap[0] * ab[0]
        for k in range(1, d):
            num = num + ap[k] * ab[k]
        t = num / den
        r = [ap[k] - ab[k] * t for k in range(d)]
    s2 = r[0] * r[0]
    for k in range(1, d):
        s2 = s2 + r[k] * r[k]
    return math.sqrt(s2)


def ref_douglas_peucker(points: np.ndarray, tol: float) -> list[int]:
    """The classic recursive algorithm: split at the first farthest point while it is farther than tol."""
    pts = np.asarray(points, dtype=float).tolist()
    n = len(pts)
    keep = {0, n - 1}

    def rec(i: int, j: int) -> None:
        best, arg = -1.0, -1
        for m in range(i + 1, j):
            dm = ref_distance(pts[m], pts[i], pts[j])
            if dm > best:
                best, arg = dm, m
        if arg >= 0 and best > tol:
            keep.add(arg)
            rec(i, arg)
            rec(arg, j)

    rec(0, n - 1)
    return sorted(keep)


def numpy_reference_dp(points: np.ndarray, tol: float) -> list[int]:
    """Same algorithm with an explicit stack and one NumPy evaluation per segment (for long inputs)."""
    x = np.asarray(points, dtype=float)
    n = len(x)
    keep = {0, n - 1}
    stack = [(0, n - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        p, a, b = x[i + 1 : j], x[i], x[j]
        ap = p - a
        ab = b - a
        den = ab[0] * ab[0]
        for k in range(1, x.shape[1]):
            den = den + ab[k] * ab[k]
        if den == 0.0:
            r = ap
        else:
            num = ap[:, 0] * ab[0]
            for k in range(1, x.shape[1]):
                num = num + ap[:, k] * ab[k]
            r = ap - np.outer(num / den, ab)
        s2 = r[:, 0] * r[:, 0]
        for k in range(1, x.shape[1]):
            s2 = s2 + r[:, k] * r[:, k]
        dist = np.sqrt(s2)
        m = int(np.argmax(dist))  # first index among ties
        if dist[m] > tol:
            keep.add(i + 1 + m)
            stack += [(i, i + 1 + m), (i + 1 + m, j)]
    return sorted(keep)


def independent_deviations(points: np.ndarray, kept: np.ndarray) -> list[float]:
    """Distance of every dropped point to its bracketing kept points' line, by least squares, in a loop.

    End points count as coinciding as the module docstring defines it: when AB·AB is 0 in floating point, after
    the exact power-of-two rescaling of coordinates whose squares would under- or overflow (a segment of length
    4.5e-206 among coordinates near 1 is a point: its direction is lost to underflow, the distance is to A).
    """
    scale = S._scale_for_range(np.asarray(points, dtype=float))  # a power of two: distances scale exactly
    x = np.asarray(points, dtype=float) * scale
    out = []
    for a, b in zip(kept[:-1], kept[1:], strict=True):
        ab = x[b] - x[a]
        for m in range(a + 1, b):
            ap = x[m] - x[a]
            if not float(ab @ ab) > 0.0:
                out.append(float(np.linalg.norm(ap)))
            else:
                t = np.linalg.lstsq(ab[:, None], ap, rcond=None)[0][0]
                out.append(float(np.linalg.norm(ap - t * ab)))
    return [v / scale for v in out]


@contextlib.contextmanager
def dp_params(chunk: int, long_: int, compact: float):
    """Temporarily change the chunking parameters, to exercise every code path on small inputs."""
    old = S._CHUNK, S._LONG, S._COMPACT_BELOW
    S._CHUNK, S._LONG, S._COMPACT_BELOW = chunk, long_, compact
    try:
        yield
    finally:
        S._CHUNK, S._LONG, S._COMPACT_BELOW = old


PARAMS = [
    (8192, 2048, 0.75),  # the defaults
    (4, 2, 0.75),  # small chunks: broadcast, repeat and mixed groups
    (3, 10**9, 1.0),  # every group repeated; re-pack at the first retired point
    (2, 1, 0.0),  # every segment broadcast, in pieces of one or two columns; never re-pack
    (5, 3, 0.5),
]

#: The Douglas–Peucker back-ends of this installation (the compiled kernel only with numba).
BACKENDS_AVAILABLE = S.dp_backends()
needs_numba = pytest.mark.skipif("numba" not in BACKENDS_AVAILABLE, reason="numba is not installed")
BACKENDS = ["numpy", pytest.param("numba", marks=needs_numba)]


# ----------------------------------------------------------------------------------------------------------
# strategies
# ----------------------------------------------------------------------------------------------------------
def int_points(max_n: int = 30, max_d: int = 4):
    """Small-integer coordinates: many ties, collinear runs, coincident end points and repeated rows."""
    shape = st.tuples(st.integers(1, max_n), st.integers(1, max_d))
    return hnp.arrays(np.float64, shape, elements=st.integers(-3, 3).map(float))


def float_points(max_n: int = 30, max_d: int = 12):
    shape = st.tuples(st.integers(1, max_n), st.integers(1, max_d))
    elements = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False, width=64)
    return hnp.arrays(np.float64, shape, elements=elements)


tolerances = st.one_of(
    st.just(0.0),
    st.floats(0.0, 10.0, allow_nan=False),
    st.sampled_from([0.5, 1.0, math.sqrt(2.0), 2.0, 1e300, math.inf]),
)


def tolerance_at_a_distance(x: np.ndarray, data) -> float:
    """A tolerance equal to the distance of some point to the first–last line (exercises ``>`` vs ``>=``)."""
    m = data.draw(st.integers(0, len(x) - 1))
    return ref_distance(x[m].tolist(), x[0].tolist(), x[-1].tolist())


def check_basic(idx: np.ndarray, n: int) -> None:
    assert isinstance(idx, np.ndarray) and idx.dtype == np.int64 and idx.ndim == 1
    assert idx[0] == 0 and idx[-1] == n - 1
    assert np.all(np.diff(idx) > 0)


# ----------------------------------------------------------------------------------------------------------
# Douglas–Peucker: properties and equality with the recursive reference
# ----------------------------------------------------------------------------------------------------------
@SETTINGS
@given(x=int_points(), tol=tolerances, params=st.sampled_from(PARAMS))
def test_dp_equals_reference_integer_grid(x, tol, params):
    with dp_params(*params):
        got = douglas_peucker(x, tol, backend="numpy")
    check_basic(got, len(x))
    assert got.tolist() == ref_douglas_peucker(x, tol)


@SETTINGS
@given(x=float_points(), tol=tolerances, params=st.sampled_from(PARAMS))
def test_dp_equals_reference_floats(x, tol, params):
    assume(not 0 < np.abs(x).max() < 2.0**-480)  # we rescale such data (exactly); the plain loop underflows
    with dp_params(*params):
        got = douglas_peucker(x, tol, backend="numpy")
    check_basic(got, len(x))
    assert got.tolist() == ref_douglas_peucker(x, tol)


@SETTINGS
@given(x=st.one_of(int_points(), float_points()), data=st.data(), params=st.sampled_from(PARAMS))
def test_dp_equals_reference_at_boundary_tolerance(x, data, params):
    assume(not 0 < np.abs(x).max() < 2.0**-480)
    tol = tolerance_at_a_distance(x, data)
    with dp_params(*params):
        got = douglas_peucker(x, tol, backend="numpy")
    assert got.tolist() == ref_douglas_peucker(x, tol)


@pytest.mark.parametrize("backend", BACKENDS)
@SETTINGS
@given(x=st.one_of(int_points(), float_points()), tol=tolerances)
@example(x=np.array([[4.48763942e-206], [1.0], [0.0]]), tol=1.0)  # end points 4.5e-206 apart: AB·AB underflows
def test_dp_bound_holds(x, tol, backend):
    x0 = x.copy()
    got = douglas_peucker(x, tol, backend=backend)
    assert np.array_equal(x, x0)  # the input is not modified
    check_basic(got, len(x))
    dev = independent_deviations(x, got)
    scale = 1.0 + float(np.abs(x).max())
    assert all(v <= tol + 1e-9 * scale for v in dev)
    assert max_deviation(x, got) <= tol  # the same arithmetic as the algorithm: exactly within
    if dev:
        assert max_deviation(x, got) == pytest.approx(max(dev), rel=1e-6, abs=1e-9 * scale)


@SETTINGS
@given(x=float_points(max_n=40, max_d=12), params=st.sampled_from(PARAMS))
def test_dp_large_tolerance_keeps_only_the_ends(x, params):
    with dp_params(*params):
        assert douglas_peucker(x, math.inf, backend="numpy").tolist() == sorted({0, len(x) - 1})
        assert douglas_peucker(x, 1e9, backend="numpy").tolist() == sorted({0, len(x) - 1})
    for backend in BACKENDS_AVAILABLE:
        assert douglas_peucker(x, math.inf, backend=backend).tolist() == sorted({0, len(x) - 1})


@pytest.mark.parametrize("backend", BACKENDS)
@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 60), d=st.integers(2, 12))
def test_dp_zero_tolerance_keeps_all_points_in_general_position(seed, n, d, backend):
    x = np.random.default_rng(seed).normal(size=(n, d))
    assert douglas_peucker(x, 0.0, backend=backend).tolist() == list(range(n))


@pytest.mark.parametrize("backend", BACKENDS)
def test_dp_zero_tolerance_drops_exactly_collinear_points(backend):
    t = np.arange(7.0)
    x = np.column_stack([t, 2 * t, np.zeros_like(t)])  # on one line, residuals exactly 0
    assert douglas_peucker(x, 0.0, backend=backend).tolist() == [0, 6]
    y = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [2, 2], [2, 3]], dtype=float)
    assert douglas_peucker(y, 0.0, backend=backend).tolist() == [0, 2, 5]


@pytest.mark.parametrize("backend", BACKENDS)
def test_dp_closed_loop_coincident_end_points(backend):
    # a square walked back to its start: first and last rows equal; distances are then to that point
    sq = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [2, 2], [1, 2], [0, 2], [0, 1], [0, 0]], dtype=float)
    got = douglas_peucker(sq, 0.1, backend=backend)
    assert got.tolist() == ref_douglas_peucker(sq, 0.1) == [0, 2, 4, 6, 8]
    # the farthest point from the coincident ends is kept even with a large tolerance below its distance
    assert douglas_peucker(sq, 2.8, backend=backend).tolist() == [0, 4, 8]  # |(2, 2)| = 2.83 > 2.8
    assert douglas_peucker(sq, 2.9, backend=backend).tolist() == [0, 8]
    # out and back along a line: the turning point must survive
    back = np.array([[0.0], [1.0], [2.0], [3.0], [2.0], [1.0], [0.0]])
    assert douglas_peucker(back, 0.5, backend=backend).tolist() == [0, 3, 6]


@pytest.mark.parametrize("backend", BACKENDS)
def test_dp_pause_with_repeated_rows(backend):
    # a pause at a corner: the first of the equal rows is the farthest point (ties go to the first index),
    # and the kept indices are the true time indices (no search for equal rows)
    x = np.array([[0, 0], [1, 0], [2, 0], [2, 0], [2, 0], [2, 1], [2, 2]], dtype=float)
    assert douglas_peucker(x, 0.1, backend=backend).tolist() == ref_douglas_peucker(x, 0.1) == [0, 2, 6]
    # a pause at the start, an excursion, and the return to the pause point: coincident ends
    y = np.array([[0, 0], [0, 0], [0, 0], [1, 0], [0, 0]], dtype=float)
    assert douglas_peucker(y, 0.5, backend=backend).tolist() == [0, 3, 4]
    # [0, 0] -> [1, 1] -> [0, 0]: the authors' code returned only the first point here
    assert douglas_peucker([[0, 0], [1, 1], [0, 0]], 0.5, backend=backend).tolist() == [0, 1, 2]
    # a pause in the middle of a straight line drops the repeated rows
    line = np.array([[0, 0], [1, 0], [1, 0], [1, 0], [2, 0]], dtype=float)
    assert douglas_peucker(line, 0.0, backend=backend).tolist() == [0, 4]


@pytest.mark.parametrize("backend", BACKENDS)
def test_dp_identical_rows(backend):
    x = np.ones((50, 12))
    assert douglas_peucker(x, 0.0, backend=backend).tolist() == [0, 49]
    x[20] = 2.0  # a single outlier in a run of identical rows (coincident ends all the way down)
    assert douglas_peucker(x, 0.0, backend=backend).tolist() == [0, 20, 49]


@pytest.mark.parametrize("backend", BACKENDS)
def test_dp_small_inputs(backend):
    assert douglas_peucker([[1.0, 2.0]], 0.1, backend=backend).tolist() == [0]
    assert douglas_peucker([[1.0, 2.0], [1.0, 2.0]], 0.1, backend=backend).tolist() == [0, 1]
    # in one dimension every point is on the line through two distinct end points
    assert douglas_peucker([[0.0], [5.0], [1.0]], 0.0, backend=backend).tolist() == [0, 2]
    # coincident ends: |AP|
    assert douglas_peucker([[0.0], [5.0], [0.0]], 4.0, backend=backend).tolist() == [0, 1, 2]
    assert douglas_peucker(np.array([[0, 0], [1, 5], [2, 0]]), 1, backend=backend).tolist() == [0, 1, 2]  # ints


@pytest.mark.parametrize("backend", BACKENDS)
@SETTINGS
@given(x=hnp.arrays(np.float64, st.tuples(st.integers(2, 40), st.just(1)),
                   elements=st.integers(-5, 5).map(float)))
def test_dp_one_dimensional(x, backend):
    got = douglas_peucker(x, 0.5, backend=backend)
    assert got.tolist() == ref_douglas_peucker(x, 0.5)
    if x[0, 0] != x[-1, 0]:  # every point lies on the line through distinct ends
        assert got.tolist() == [0, len(x) - 1]


def test_dp_twelve_dimensional_against_reference():
    rng = np.random.default_rng(7)
    t = np.linspace(0, 1, 300)[:, None]
    x = np.sin(2 * np.pi * t * rng.uniform(0.5, 3, 12) + rng.uniform(0, 6, 12))
    x += rng.normal(0, 0.01, (300, 12))
    x = (x - x.min(0)) / np.ptp(x, axis=0)
    for tol in (0.0, 0.005, 0.05, 0.3):
        ref = ref_douglas_peucker(x, tol)
        for params in PARAMS:
            with dp_params(*params):
                assert douglas_peucker(x, tol, backend="numpy").tolist() == ref, (tol, params)
        for backend in BACKENDS_AVAILABLE:
            assert douglas_peucker(x, tol, backend=backend).tolist() == ref, (tol, backend)


@pytest.mark.parametrize("backend", BACKENDS)
def test_dp_long_input_no_recursion_and_matches_reference(backend):
    rng = np.random.default_rng(3)
    x = np.cumsum(rng.normal(size=(100_000, 3)), axis=0)
    x[50_000:50_010] = x[50_000]  # a pause
    depth = 0
    frame = sys._getframe()
    while frame is not None:
        depth += 1
        frame = frame.f_back
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(depth + 40)  # no room for a recursive implementation
    try:
        got = douglas_peucker(x, 25.0, backend=backend)
    finally:
        sys.setrecursionlimit(old)
    check_basic(got, len(x))
    assert got.tolist() == numpy_reference_dp(x, 25.0)
    assert max_deviation(x, got) <= 25.0


@pytest.mark.parametrize("backend", BACKENDS)
def test_dp_deep_splitting_sequence(backend):
    # a decaying zigzag: every split peels off one point, so the classic recursion is n levels deep
    # (2000 levels, beyond Python's default recursion limit of 1000)
    n = 2000
    i = np.arange(n, dtype=float)
    x = np.column_stack([i, (-1.0) ** i * 0.99**i])
    assert douglas_peucker(x, 0.0, backend=backend).tolist() == list(range(n))


@pytest.mark.parametrize("backend", BACKENDS)
def test_dp_extreme_magnitudes_are_rescaled_exactly(backend):
    rng = np.random.default_rng(11)
    x = rng.normal(size=(200, 4))
    base = douglas_peucker(x, 0.3, backend=backend)
    for s in (2.0**600, 2.0**-600):
        assert douglas_peucker(x * s, 0.3 * s, backend=backend).tolist() == base.tolist()
    big = np.array([[0.0, 0.0], [1e300, 1e300], [2e300, -1e300], [3e300, 0.0]])
    assert douglas_peucker(big, 1e299, backend=backend).tolist() == [0, 1, 2, 3]
    assert max_deviation(big, [0, 3]) == pytest.approx(1e300 / 1.0)
    for col in (np.full((3, 1), 2e-167), np.array([[1e-300], [3e-300], [1e-300]]), np.full((4, 1), 1e250)):
        before = col.copy()
        for tol in (0.0, 1e-301, 1e9, math.inf):
            douglas_peucker(col, tol, backend=backend)
            visvalingam_whyatt(col, tolerance=tol)
        assert np.array_equal(col, before)  # rescaling never touches the caller's array
    tiny = np.array([[1e-300], [3e-300], [1e-300]])
    assert douglas_peucker(tiny, 1e-301, backend=backend).tolist() == [0, 1, 2]
    assert visvalingam_whyatt(big, n_keep=3).tolist() == [0, 2, 3]


def test_dot_mode_is_sequential():
    rng = np.random.default_rng(0)
    for d, w in itertools.product((1, 2, 5, 8, 12, 13), (1, 2, 3, 4, 5, 100)):
        a = rng.standard_normal((d, w)) * 10.0 ** rng.integers(-8, 8, (d, w))
        b = rng.standard_normal((d, w))
        out = np.empty(w)
        S._dot0(a, b, out, np.empty_like(a))
        for j in range(w):
            acc = a[0, j] * b[0, j]
            for k in range(1, d):
                acc = acc + a[k, j] * b[k, j]
            assert out[j] == acc


# ----------------------------------------------------------------------------------------------------------
# the compiled kernel against the NumPy path (the reference) and the recursive loop
# ----------------------------------------------------------------------------------------------------------
@needs_numba
@SETTINGS
@given(x=st.one_of(int_points(), float_points(max_n=60)), tol=tolerances)
def test_kernel_equals_numpy_path_and_reference(x, tol):
    assume(not 0 < np.abs(x).max() < 2.0**-480)
    got = douglas_peucker(x, tol, backend="numba")
    check_basic(got, len(x))
    assert got.tolist() == douglas_peucker(x, tol, backend="numpy").tolist() == ref_douglas_peucker(x, tol)


@needs_numba
@SETTINGS
@given(x=st.one_of(int_points(), float_points()), data=st.data())
def test_kernel_equals_numpy_path_at_boundary_tolerance(x, data):
    assume(not 0 < np.abs(x).max() < 2.0**-480)
    tol = tolerance_at_a_distance(x, data)
    assert douglas_peucker(x, tol, backend="numba").tolist() == douglas_peucker(x, tol, backend="numpy").tolist()


@needs_numba
@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 3000), d=st.integers(1, 13),
       noise=st.sampled_from([0.0, 1e-4, 1e-3, 1e-2, 0.1]), tol=st.sampled_from([0.0, 1e-3, 0.005, 0.05]),
       repeat=st.booleans())  # fmt: skip
def test_kernel_equals_numpy_path_on_trajectories(seed, n, d, noise, tol, repeat):
    """Longer smooth-plus-noise trajectories (several blocks of the kernel per segment), with pauses."""
    from forcelfd.tooling.testing import smooth_plus_noise

    x = smooth_plus_noise(n, d, noise, seed=seed % 1000)
    if repeat:  # a pause: repeated rows, and coincident end points when it reaches the end
        x[n // 3 :] = x[n // 3]
    assert douglas_peucker(x, tol, backend="numba").tolist() == douglas_peucker(x, tol, backend="numpy").tolist()


@needs_numba
@pytest.mark.parametrize("noise", [0.001, 0.01])
def test_kernel_equals_numpy_path_at_bench_size(noise):
    from forcelfd.tooling.testing import smooth_plus_noise

    x = smooth_plus_noise(20_000, 12, noise)
    got = douglas_peucker(x, 0.005, backend="numba")
    assert np.array_equal(got, douglas_peucker(x, 0.005, backend="numpy"))
    assert np.array_equal(got, numpy_reference_dp(x, 0.005))


@needs_numba
def test_kernel_accepts_any_layout_and_leaves_the_input_alone():
    rng = np.random.default_rng(4)
    base = np.cumsum(rng.normal(size=(500, 6)), axis=0)
    ref = douglas_peucker(base, 1.0, backend="numpy").tolist()
    for x in (np.asfortranarray(base), base[:, ::-1][:, ::-1], base.astype(np.float32).astype(float)):
        before = x.copy()
        want = douglas_peucker(x, 1.0, backend="numpy").tolist()
        assert douglas_peucker(x, 1.0, backend="numba").tolist() == want
        assert np.array_equal(x, before)
    assert douglas_peucker(np.asfortranarray(base), 1.0, backend="numba").tolist() == ref
    wide = np.repeat(base, 2, axis=0)[::2]  # a strided view
    assert douglas_peucker(wide, 1.0, backend="numba").tolist() == ref


def ref_work(points: np.ndarray, tol: float) -> int:
    """Interior points summed over the segments the classic recursion examines (plain loop, explicit stack)."""
    pts = np.asarray(points, dtype=float).tolist()
    work, stack = 0, [(0, len(pts) - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        work += j - i - 1
        best, arg = -1.0, -1
        for m in range(i + 1, j):
            dm = ref_distance(pts[m], pts[i], pts[j])
            if dm > best:
                best, arg = dm, m
        if best > tol:
            stack += [(i, arg), (arg, j)]
    return work


@pytest.mark.parametrize("backend", BACKENDS)
@SETTINGS
@given(x=st.one_of(int_points(), float_points()), tol=tolerances)
def test_dp_work_counts_the_classic_recursion(x, tol, backend):
    assume(not 0 < np.abs(x).max() < 2.0**-480)
    assert S.douglas_peucker_work(x, tol, backend=backend) == ref_work(x, tol)


def test_backend_choice(monkeypatch):
    x = np.random.default_rng(2).normal(size=(40, 3))
    want = douglas_peucker(x, 0.5, backend="numpy").tolist()
    with pytest.raises(ForceLfDError, match="backend must be one of auto, numba, numpy; got 'fast'"):
        douglas_peucker(x, 0.5, backend="fast")
    calls = []
    real = S._kernel
    monkeypatch.setattr(S, "_kernel", lambda required=False: calls.append(required) or real(required))
    monkeypatch.setattr(S, "_KERNEL", None)  # not loaded in this process
    assert douglas_peucker(x, 0.5).tolist() == want and calls == []  # small input: NumPy, numba not imported
    monkeypatch.setattr(S, "DP_KERNEL_MIN_POINTS", 40)
    assert douglas_peucker(x, 0.5).tolist() == want and calls == [False]  # large enough: the kernel if any
    monkeypatch.setattr(S, "_KERNEL", False)  # numba missing
    monkeypatch.setattr(S, "_KERNEL_ERROR", "ModuleNotFoundError: No module named 'numba'")
    assert douglas_peucker(x, 0.5).tolist() == want  # auto falls back to NumPy
    with pytest.raises(ForceLfDError, match="backend 'numba' needs numba .*No module named 'numba'"):
        douglas_peucker(x, 0.5, backend="numba")
    assert S.dp_backends() == ("numpy",) and S.load_dp_kernel() is False


@needs_numba
def test_loaded_kernel_serves_auto_at_every_size():
    assert S.load_dp_kernel() is True and S.dp_backends() == ("numba", "numpy")
    x = np.random.default_rng(9).normal(size=(30, 4))
    assert douglas_peucker(x, 0.5).tolist() == douglas_peucker(x, 0.5, backend="numpy").tolist()


def test_small_inputs_do_not_import_numba():
    """A short-lived process (the command line) that simplifies small trajectories never pays for numba."""
    code = ("import sys, numpy as np; from forcelfd.method.simplify import douglas_peucker; "
            "douglas_peucker(np.random.default_rng(0).normal(size=(5000, 12)), 0.1); print('numba' in sys.modules)")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "False"


# ----------------------------------------------------------------------------------------------------------
# validation
# ----------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("points", "match"),
    [
        (np.zeros(5), "points must be a 2-D array"),
        (np.zeros((2, 3, 4)), "points must be a 2-D array"),
        (np.zeros((0, 3)), "points is empty"),
        (np.zeros((4, 0)), "points has no dimensions"),
        ([[0.0, 1.0], [np.nan, 2.0]], "points contains NaN or inf.*row 1"),
        ([[0.0, 1.0], [1.0, np.inf]], "points contains NaN or inf"),
        ([[1, 2], [3]], "points must be a 2-D array"),
        ([["a", "b"]], "points must hold real numbers"),
        (np.array([[1 + 2j, 0]]), "points must hold real numbers"),
        (None, "points must"),
    ],
)
def test_bad_points(points, match):
    with pytest.raises(ForceLfDError, match=match):
        douglas_peucker(points, 0.1)
    with pytest.raises(ForceLfDError, match=match):
        visvalingam_whyatt(points, tolerance=0.1)


@pytest.mark.parametrize(
    ("tol", "match"),
    [
        (-0.1, "tolerance must be >= 0"),
        (float("nan"), "tolerance must be a real number >= 0, got NaN"),
        ("0.1", "tolerance must be a real number"),
        (None, "tolerance must be a real number"),
        (True, "tolerance must be a real number"),
        (np.array([0.1, 0.2]), "tolerance must be a real number"),
    ],
)
def test_bad_tolerance(tol, match):
    x = np.zeros((5, 2))
    with pytest.raises(ForceLfDError, match=match):
        douglas_peucker(x, tol)


def test_errors_are_value_errors_and_numpy_scalars_accepted():
    with pytest.raises(ValueError):
        douglas_peucker(np.zeros((3, 2)), -1)
    x = np.random.default_rng(1).normal(size=(30, 3))
    assert douglas_peucker(x, np.float32(0.5)).tolist() == douglas_peucker(x, 0.5).tolist()
    assert douglas_peucker(x, np.array(0.5)).tolist() == douglas_peucker(x, 0.5).tolist()
    assert douglas_peucker(x.astype(np.float32), 0.5).tolist() == douglas_peucker(
        x.astype(np.float32).astype(float), 0.5
    ).tolist()


def test_max_deviation():
    x = np.array([[0, 0], [1, 0.5], [2, 0], [3, -0.25], [4, 0]], dtype=float)
    assert max_deviation(x, [0, 4]) == pytest.approx(0.5)
    assert max_deviation(x, [0, 1, 2, 4]) == pytest.approx(0.25)
    assert max_deviation(x, [0, 1, 2, 3, 4]) == 0.0
    assert max_deviation([[0.0, 0.0], [3.0, 4.0], [0.0, 0.0]], [0, 2]) == 5.0  # coincident ends
    for bad, match in [([1, 4], "start with 0"), ([0, 3], "end with"), ([0, 2, 2, 4], "strictly increasing"),
                       ([[0, 4]], "1-D"), ([0.0, 4.0], "integer")]:  # fmt: skip
        with pytest.raises(ForceLfDError, match=match):
            max_deviation(x, bad)


# ----------------------------------------------------------------------------------------------------------
# Visvalingam–Whyatt
# ----------------------------------------------------------------------------------------------------------
VW_CASE = np.array([[0, 0], [1, 0.1], [2, 2], [3, 0], [4, 0]], dtype=float)


def test_vw_hand_checked():
    # areas: P1 = 0.5·|(1, .1) × (2, 2)| = 0.9, P2 = 1.95, P3 = 1.0.  P1 goes first; P2's area with its new
    # neighbours (0, 0), (3, 0) becomes 3; then P3 (1.0) goes, and P2's area becomes 4.
    order, eff = S._vw_removals(VW_CASE)
    assert order.tolist() == [1, 3, 2]
    assert eff == pytest.approx([0.9, 1.0, 4.0])
    assert visvalingam_whyatt(VW_CASE, tolerance=0.0).tolist() == [0, 1, 2, 3, 4]
    assert visvalingam_whyatt(VW_CASE, tolerance=0.95).tolist() == [0, 2, 3, 4]
    assert visvalingam_whyatt(VW_CASE, tolerance=1.5).tolist() == [0, 2, 4]
    assert visvalingam_whyatt(VW_CASE, tolerance=4.5).tolist() == [0, 4]
    assert visvalingam_whyatt(VW_CASE, n_keep=4).tolist() == [0, 2, 3, 4]
    assert visvalingam_whyatt(VW_CASE, n_keep=3).tolist() == [0, 2, 4]
    assert visvalingam_whyatt(VW_CASE, n_keep=2).tolist() == [0, 4]
    assert visvalingam_whyatt(VW_CASE, n_keep=99).tolist() == [0, 1, 2, 3, 4]
    assert simplify(VW_CASE, 1.5, method="visvalingam-whyatt").tolist() == [0, 2, 4]


def test_vw_monotonicity_rule_raises_smaller_areas():
    # a closed loop: P2 (area 0.5) goes first, then P1 (0.5, the lower index of a tie); P3's triangle with
    # its new neighbours P0 = P4 then has area 0, which the rule raises to 0.5
    x = np.array([[3, 2], [2, 1], [3, 0], [2, 2], [3, 2]], dtype=float)
    order, eff = S._vw_removals(x)
    assert order.tolist() == [2, 1, 3]
    assert eff.tolist() == [0.5, 0.5, 0.5]
    assert visvalingam_whyatt(x, tolerance=0.5).tolist() == [0, 1, 2, 3, 4]
    assert visvalingam_whyatt(x, tolerance=0.6).tolist() == [0, 4]


@SETTINGS
@given(x=st.one_of(int_points(max_n=40, max_d=4), float_points(max_n=40, max_d=12)),
       t1=st.floats(0, 100), t2=st.floats(0, 100), k=st.integers(2, 45))  # fmt: skip
def test_vw_properties(x, t1, t2, k):
    n = len(x)
    lo, hi = sorted((t1, t2))
    a = visvalingam_whyatt(x, tolerance=lo)
    b = visvalingam_whyatt(x, tolerance=hi)
    for idx in (a, b):
        check_basic(idx, n)
    assert set(b.tolist()) <= set(a.tolist())  # monotone in the tolerance
    c = visvalingam_whyatt(x, n_keep=k)
    check_basic(c, n)
    assert len(c) == min(k, n)
    if k > 2:
        assert set(visvalingam_whyatt(x, n_keep=k - 1).tolist()) <= set(c.tolist())
    if n > 2:
        order, eff = S._vw_removals(x)
        assert np.all(np.diff(eff) >= 0)
        assert sorted(order.tolist()) == list(range(1, n - 1))


def test_vw_bad_arguments():
    x = np.zeros((5, 2))
    cases = [
        ({}, "exactly one"),
        ({"tolerance": 1.0, "n_keep": 3}, "exactly one"),
        ({"n_keep": 1}, "n_keep must be an integer >= 2"),
        ({"n_keep": 2.5}, "n_keep"),
        ({"n_keep": True}, "n_keep"),
        ({"tolerance": -1.0}, "tolerance must be >= 0"),
    ]
    for kwargs, match in cases:
        with pytest.raises(ForceLfDError, match=match):
            visvalingam_whyatt(x, **kwargs)
    assert visvalingam_whyatt([[1.0, 1.0]], n_keep=5).tolist() == [0]


# ----------------------------------------------------------------------------------------------------------
# dispatcher
# ----------------------------------------------------------------------------------------------------------
def test_simplify_dispatch():
    rng = np.random.default_rng(5)
    x = np.cumsum(rng.normal(size=(300, 6)), axis=0)
    assert simplify(x, 2.0).tolist() == douglas_peucker(x, 2.0).tolist()
    assert simplify(x, 2.0, method="Douglas_Peucker").tolist() == douglas_peucker(x, 2.0).tolist()
    vw = visvalingam_whyatt(x, tolerance=2.0)
    assert simplify(x, 2.0, method="visvalingam-whyatt").tolist() == vw.tolist()
    with pytest.raises(ForceLfDError, match="unknown simplification method 'rdp'.*douglas-peucker"):
        simplify(x, 2.0, method="rdp")
    with pytest.raises(ForceLfDError, match="method must be one of"):
        simplify(x, 2.0, method=None)
