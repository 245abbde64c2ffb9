"""Robot-ready dense reference trajectories from decoded key points."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from forcelfd import ForceLfD, ForceLfDError
from forcelfd.method.trajectory import dense_trajectory


def keypoints(n: int = 25, seed: int = 0, duration: float = 6.0) -> pd.DataFrame:
    """Irregular key points with jumpy values (a spline through them would overshoot)."""
    rng = np.random.default_rng(seed)
    gaps = rng.uniform(0.5, 1.5, n - 1)
    tau = np.concatenate(([0.0], np.cumsum(gaps) / gaps.sum()))
    tau[-1] = 1.0
    df = pd.DataFrame({"t": tau * duration, "tau": tau, "symbol": np.arange(n), "state": np.arange(n)})
    for c in ("x", "y", "z"):
        df[c] = np.cumsum(rng.choice([0.0, 0.0, 5.0, -5.0], n))
    for c in ("vx", "vy", "vz"):
        df[c] = rng.normal(0, 100, n)  # nonsense decoded velocity: must be replaced
    for c in ("fx", "fy", "fz", "tx", "ty", "tz"):
        df[c] = rng.choice([0.0, 1.0, 4.0], n)
    return df


def test_columns_rate_and_duration():
    kp = keypoints()
    out = dense_trajectory(kp, 100.0, 3.0)
    assert list(out.columns) == ["t", "tau", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz", "tx", "ty", "tz"]
    assert len(out) == 301
    assert np.allclose(np.diff(out["t"]), 0.01)
    assert out["t"].iloc[0] == 0.0 and np.isclose(out["t"].iloc[-1], 3.0)
    assert out["tau"].iloc[0] == 0.0 and out["tau"].iloc[-1] == 1.0
    assert out.attrs["rate_hz"] == 100.0 and np.isclose(out.attrs["duration_s"], 3.0)
    # default duration: the generated frame's t / tau (ForceLfD: the mean training duration)
    assert np.isclose(dense_trajectory(kp, 50).attrs["duration_s"], 6.0)
    # a duration that is not a whole number of periods is rounded by at most half a period
    odd = dense_trajectory(kp, 10.0, 2.04)
    assert np.isclose(odd.attrs["duration_s"], 2.0) and len(odd) == 21 and np.allclose(np.diff(odd["t"]), 0.1)


def test_endpoints_match_the_key_points():
    kp = keypoints(seed=1)
    out = dense_trajectory(kp, 200.0, 4.0)
    cols = ["x", "y", "z", "fx", "fy", "fz", "tx", "ty", "tz"]
    assert np.allclose(out[cols].iloc[0], kp[cols].iloc[0])
    assert np.allclose(out[cols].iloc[-1], kp[cols].iloc[-1])


@pytest.mark.parametrize("seed", range(5))
def test_no_overshoot_between_key_points(seed):
    kp = keypoints(seed=seed)
    out = dense_trajectory(kp, 500.0, 5.0)
    knots = kp["tau"].to_numpy()
    j = np.clip(np.searchsorted(knots, out["tau"].to_numpy(), side="right") - 1, 0, knots.size - 2)
    for c in ("x", "y", "z", "fx", "fy", "fz", "tx", "ty", "tz"):
        lo = np.minimum(kp[c].to_numpy()[j], kp[c].to_numpy()[j + 1])
        hi = np.maximum(kp[c].to_numpy()[j], kp[c].to_numpy()[j + 1])
        v = out[c].to_numpy()
        assert np.all(v >= lo - 1e-9) and np.all(v <= hi + 1e-9), c


def test_velocity_is_the_derivative_of_position():
    kp = keypoints(seed=2)
    out = dense_trajectory(kp, 1000.0, 5.0)
    t = out["t"].to_numpy()
    for p, v in (("x", "vx"), ("y", "vy"), ("z", "vz")):
        num = np.gradient(out[p].to_numpy(), t)
        scale = np.abs(out[v]).max()
        assert np.abs(num[1:-1] - out[v].to_numpy()[1:-1]).max() < 0.02 * scale
        # the decoded velocity was replaced
        assert not np.allclose(out[v].iloc[0], kp[v].iloc[0])
    # integrating the velocity gives back the position (mm, mm/s consistent)
    x_int = out["x"].iloc[0] + np.concatenate(([0], np.cumsum(0.5 * (out["vx"][1:].to_numpy()
                                                                      + out["vx"][:-1].to_numpy()) * np.diff(t))))
    assert np.abs(x_int - out["x"]).max() < 0.05


def test_repeated_tau_is_averaged_and_order_does_not_matter():
    kp = pd.DataFrame({"tau": [0.0, 0.5, 0.5, 1.0], "x": [0.0, 2.0, 4.0, 6.0], "y": [1.0, 1.0, 1.0, 1.0]})
    out = dense_trajectory(kp.iloc[::-1], 10.0, 1.0)
    assert np.isclose(out.loc[np.isclose(out["tau"], 0.5), "x"].item(), 3.0)
    assert list(out.columns) == ["t", "tau", "x", "y", "vx", "vy"]  # 2-D position: 2-D velocity
    assert np.allclose(out["vy"], 0.0)
    assert out.attrs["n_keypoints"] == 3


def test_columns_subset_and_holding_outside_the_key_points():
    kp = pd.DataFrame({"tau": [0.2, 0.5, 0.8], "x": [0.0, 1.0, 3.0], "fz": [1.0, 2.0, 1.0]})
    out = dense_trajectory(kp, 100.0, 1.0, columns=["fz"])
    assert list(out.columns) == ["t", "tau", "fz"]
    full = dense_trajectory(kp, 100.0, 1.0)
    early, late = full["tau"] < 0.2, full["tau"] > 0.8
    assert np.allclose(full.loc[early, "x"], 0.0) and np.allclose(full.loc[late, "x"], 3.0)
    assert np.allclose(full.loc[early | late, "vx"], 0.0)


def test_on_a_fitted_model(processed_demos):
    model = ForceLfD().fit(processed_demos[:6])
    gen = model.generate()
    out = dense_trajectory(gen, 100.0)
    assert np.isclose(out.attrs["duration_s"], model.train_duration_, atol=0.005)
    assert np.isfinite(out.to_numpy()).all()
    cols = ["x", "y", "z", "fx", "fy", "fz"]
    assert np.allclose(out[cols].iloc[0], gen.groupby("tau")[cols].mean().iloc[0])


@pytest.mark.parametrize("rate", [0, -10.0, float("nan"), float("inf"), "100", True, None])
def test_bad_rate(rate):
    with pytest.raises(ForceLfDError, match="rate_hz"):
        dense_trajectory(keypoints(), rate, 2.0)


@pytest.mark.parametrize(
    "kp, kw, match",
    [
        (pd.DataFrame({"x": [0.0, 1.0]}), {"duration_s": 1.0}, "tau"),
        (pd.DataFrame({"tau": [0.3, 0.3], "x": [0.0, 1.0]}), {"duration_s": 1.0}, "2 or more"),
        (pd.DataFrame({"tau": [0.0, 1.0], "x": [0.0, np.nan]}), {"duration_s": 1.0}, "NaN"),
        (pd.DataFrame({"tau": [0.0, 1.0], "x": [0.0, 1.0]}), {"columns": ["speed"]}, "unknown"),
        (pd.DataFrame({"tau": [0.0, 1.0], "x": [0.0, 1.0]}), {"columns": ["fz"]}, "lacks"),
        (pd.DataFrame({"tau": [0.0, 1.0], "x": [0.0, 1.0]}), {"columns": ["vy"]}, "position"),
        (pd.DataFrame({"tau": [0.0, 1.0], "x": [0.0, 1.0]}), {"duration_s": -1.0}, "duration_s"),
        (pd.DataFrame({"tau": [0.0, 1.0], "x": [0.0, 1.0]}), {}, "duration_s"),  # no t to infer it from
        (pd.DataFrame({"tau": [0.0, 1.0], "symbol": [0, 1]}), {"duration_s": 1.0}, "no physical"),
    ],
)
def test_bad_input(kp, kw, match):
    with pytest.raises(ForceLfDError, match=match):
        dense_trajectory(kp, 100.0, **kw)
    with pytest.raises(ForceLfDError, match="DataFrame"):
        dense_trajectory(kp.to_numpy(), 100.0, 1.0)
