"""The cases of the speed suite (:data:`forcelfd.tooling.bench.CASES`): each times forcelfd against a named
reference in the same run (see :mod:`forcelfd.tooling.bench`) and returns
:class:`~forcelfd.tooling.timing.BenchRow` s."""

from __future__ import annotations

import math
import os
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..core.errors import ForceLfDError
from .testing import digital_observations, nd_line_distance, paper_like_demos, smooth_plus_noise
from .timing import MIB, TEST_COMMAND, BenchRow, Sizes, best_of, dist_version, met_budget, peak_mib, speed_ratio

__all__ = [
    "EXPLORER_UPDATES",
    "case_benchmark_grid",
    "case_dp_kernel",
    "case_dp_large",
    "case_dp_large_deep",
    "case_dp_rdp",
    "case_dp_rdp_deep",
    "case_end_to_end",
    "case_explorer_update",
    "case_hmm_hmmlearn",
    "case_hmm_large",
    "case_playback",
    "case_read_csv",
    "case_reproduce",
    "case_test_suite",
]


def _n_symbols_for(m: int, sizes: Sizes) -> int:
    # a demonstration has m // 10 visits: at least two per symbol, so that every symbol is emitted
    return max(1, min(sizes.hmm_symbols, m // 20))


# ----------------------------------------------------------------------------------------------------------
# cases
# ----------------------------------------------------------------------------------------------------------
def _read_pass_s(x: np.ndarray, repeat: int = 5) -> float:
    """The physical floor of one pass over ``x``: the best wall time of a streaming read (``x.sum()``) [s]."""
    best = math.inf
    for _ in range(max(3, repeat)):
        t0 = time.perf_counter()
        x.sum()
        best = min(best, time.perf_counter() - t0)
    return best


def _floor_note(x: np.ndarray, ours: float, floor: float, work: int) -> str:
    n = x.shape[0]
    return (f"floor: one read pass over the {x.nbytes / MIB:.1f} MiB input takes {floor * 1e3:.2f} ms here, ours is "
            f"{ours / floor:.0f}x that; the recursion computes {work / n:.1f} point-to-line distances per point "
            f"({ours / work * 1e9:.1f} ns each), so {work / n:.0f} passes of reading alone would take "
            f"{floor * work / n * 1e3:.0f} ms")


def _kernel_label() -> str:
    from ..method.simplify import load_dp_kernel

    return "numba kernel" if load_dp_kernel() else "NumPy path (numba not installed)"


def _dp_rdp(sizes: Sizes, noise: float, name: str) -> list[BenchRow]:
    from ..method.simplify import douglas_peucker, douglas_peucker_work

    n, d, tol = sizes.dp_rdp_points, sizes.dims, sizes.tolerance
    x = smooth_plus_noise(n, d, noise)
    label = _kernel_label()  # loads the kernel (its cost is the dp-kernel case's)
    backend = "numba" if label == "numba kernel" else "numpy"
    ours, ours_cpu, kept = best_of(lambda: douglas_peucker(x, tol, backend=backend), sizes.repeat)
    t_np, c_np, kept_np = best_of(lambda: douglas_peucker(x, tol, backend="numpy"), sizes.repeat)
    work = douglas_peucker_work(x, tol)
    floor = _read_pass_s(x)
    target = 150
    row = BenchRow(name, f"Douglas-Peucker, {n:,} x {d}, noise {noise:g}, tolerance {tol:g} ({label})", ours,
                   ours_cpu, "rdp (not installed)", target=f"ratio >= {target}, same kept indices",
                   note=(f"{kept.size:,} of {n:,} points kept; {label}; NumPy path {t_np:.4f} s "
                         f"(CPU {c_np:.4f} s, same indices: {np.array_equal(kept, kept_np)}); "
                         + _floor_note(x, ours, floor, work)))
    version = dist_version("rdp")
    if version is None:
        return [row]
    import rdp

    # rdp evaluates one point per Python call: one run (it takes seconds to minutes)
    ref, ref_cpu, mask = best_of(
        lambda: rdp.rdp(x, epsilon=tol, dist=nd_line_distance, algo="iter", return_mask=True), 1
    )
    row.reference, row.reference_s, row.ratio = f"rdp {version}", ref, speed_ratio(ref, ours)
    row.reference_cpu_s = ref_cpu
    same = np.array_equal(np.flatnonzero(mask), kept) and np.array_equal(kept_np, kept)
    row.agree = "yes" if same else "NO"
    row.met = "yes" if row.ratio >= target and row.agree == "yes" else "no"
    row.note += f"; NumPy path {speed_ratio(ref, t_np):.0f}x rdp"
    return [row]


def case_dp_rdp(sizes: Sizes) -> list[BenchRow]:
    """Douglas–Peucker vs rdp at 20,000 × 12 (quick: 1,000), simulator-like noise (a fifth of points kept)."""
    return _dp_rdp(sizes, 0.001, "dp-rdp")


def case_dp_rdp_deep(sizes: Sizes) -> list[BenchRow]:
    """As :func:`case_dp_rdp` with noise 0.01: every point kept, the deepest recursion."""
    return _dp_rdp(sizes, 0.01, "dp-rdp-deep")


#: Seconds of the NumPy path and of the kernel at the dp-large sizes, by noise (for the dp-kernel case).
_DP_LARGE_TIMES: dict[float, tuple[float, float]] = {}


def _dp_large(sizes: Sizes, noise: float, name: str, budget: float) -> list[BenchRow]:
    from ..method.simplify import douglas_peucker, douglas_peucker_work, max_deviation

    n, d, tol = sizes.dp_large_points, sizes.dims, sizes.tolerance
    x = smooth_plus_noise(n, d, noise)
    label = _kernel_label()
    backend = "numba" if label == "numba kernel" else "numpy"
    ours, ours_cpu, kept = best_of(lambda: douglas_peucker(x, tol, backend=backend), sizes.repeat)
    if max_deviation(x, kept) > tol:  # pragma: no cover - would be a bug in simplify
        raise ForceLfDError(f"{name}: a dropped point is farther than the tolerance {tol:g} from its segment")
    ref, ref_cpu, kept_np = best_of(lambda: douglas_peucker(x, tol, backend="numpy"), max(1, sizes.repeat - 1))
    _DP_LARGE_TIMES[noise] = (ref_cpu, ours_cpu)
    peak = peak_mib(lambda: douglas_peucker(x, tol, backend=backend))
    quarter = x[: n // 4]
    peak_q = peak_mib(lambda: douglas_peucker(quarter, tol, backend=backend))
    work = douglas_peucker_work(x, tol)
    floor = _read_pass_s(x)
    linear = peak <= 4.5 * peak_q + 1.0
    return [BenchRow(
        name, f"Douglas-Peucker, {n:,} x {d}, noise {noise:g}, tolerance {tol:g} ({label})", ours, ours_cpu,
        "NumPy path (forcelfd)", reference_s=ref, reference_cpu_s=ref_cpu, ratio=speed_ratio(ref, ours),
        agree="yes" if np.array_equal(kept, kept_np) else "NO", memory_mib=peak,
        target=f"< {budget:g} s CPU, memory linear in n",
        met=met_budget(ours, ours_cpu, budget, linear and np.array_equal(kept, kept_np)),
        note=(f"{kept.size:,} of {n:,} points kept; {label}; input {x.nbytes / MIB:.0f} MiB; peak {peak:.0f} MiB "
              f"at n, {peak_q:.0f} MiB at n/4 ({peak / max(peak_q, 1e-9):.2f}x for 4x the points; "
              f"{peak * MIB / n:.0f} bytes per point); " + _floor_note(x, ours, floor, work)),
    )]


def case_dp_large(sizes: Sizes) -> list[BenchRow]:
    """Douglas–Peucker at 1,000,000 × 12 (quick: 50,000), simulator-like noise: under 0.5 s CPU."""
    return _dp_large(sizes, 0.001, "dp-large", 0.5)


def case_dp_large_deep(sizes: Sizes) -> list[BenchRow]:
    """As :func:`case_dp_large` with noise 0.01 (every point kept, the deepest recursion): under 1 s CPU."""
    return _dp_large(sizes, 0.01, "dp-large-deep", 1.0)


_KERNEL_PROBE = r"""
import json, sys, time
from forcelfd.method.simplify import load_dp_kernel
t0 = time.perf_counter()
import numba
t1 = time.perf_counter()
ok = load_dp_kernel()
t2 = time.perf_counter()
print(json.dumps({"import_numba": t1 - t0, "load": t2 - t1, "ok": ok}))
"""


def _kernel_startup(cache_dir: str | None) -> dict[str, float]:
    """Import numba and load the kernel in a fresh interpreter (``cache_dir``: an empty numba cache: compile)."""
    import json
    import subprocess
    import sys

    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    res = subprocess.run([sys.executable, "-c", _KERNEL_PROBE], capture_output=True, text=True, env=env,
                         timeout=600, check=False)
    if res.returncode != 0:
        raise ForceLfDError(f"dp-kernel: the probe failed: {res.stderr.strip().splitlines()[-1:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def case_dp_kernel(sizes: Sizes) -> list[BenchRow]:
    """What the compiled kernel costs before its first call, against what it saves on one dp-large call.

    In fresh interpreters: importing numba plus loading the kernel from numba's cache (what every new process
    pays), and the same with an empty cache (compiling: what the first run after an install or an edit pays).
    The saving is the NumPy path's CPU time minus the kernel's on ``dp-large`` (measured by that case in the
    same run, or here).  Installing numba and llvmlite with pip took 5.9 s on this machine (README).
    """
    import tempfile

    from ..method.simplify import douglas_peucker, dp_backends

    if "numba" not in dp_backends():
        return [BenchRow("dp-kernel", "numba import + kernel load in a fresh process", math.nan, math.nan,
                         "numba (not installed)", target="load < the saving of one dp-large call",
                         note="numba is not installed: douglas_peucker runs the NumPy path")]
    if 0.001 not in _DP_LARGE_TIMES:
        x = smooth_plus_noise(sizes.dp_large_points, sizes.dims, 0.001)
        _, c_np, _ = best_of(lambda: douglas_peucker(x, sizes.tolerance, backend="numpy"), 1)
        _, c_nb, _ = best_of(lambda: douglas_peucker(x, sizes.tolerance, backend="numba"), 2)
        _DP_LARGE_TIMES[0.001] = (c_np, c_nb)
    c_np, c_nb = _DP_LARGE_TIMES[0.001]
    saving = c_np - c_nb
    probes = [_kernel_startup(None) for _ in range(1 if sizes.quick else 1 + sizes.repeat)]
    warm = min(probes[-max(1, len(probes) - 1):], key=lambda r: r["load"])  # the first one may fill the cache
    if sizes.quick:  # compiling takes seconds: measured at the full sizes only
        cold = {"import_numba": math.nan, "load": math.nan}
    else:
        with tempfile.TemporaryDirectory(prefix="forcelfd-numba-") as tmp:
            cold = _kernel_startup(tmp)
    ours = warm["import_numba"] + warm["load"]
    compile_s = cold["import_numba"] + cold["load"]
    return [BenchRow(
        "dp-kernel", f"numba import + kernel load (warm cache) in a fresh process, vs the saving on dp-large "
                     f"({sizes.dp_large_points:,} x {sizes.dims})", ours, math.nan,
        "saving on one dp-large call", reference_s=saving, reference_cpu_s=math.nan, ratio=speed_ratio(saving, ours),
        target="load < the saving of one dp-large call", met="yes" if ours < saving else "no",
        note=(f"import numba {warm['import_numba']:.2f} s + load {warm['load']:.2f} s (warm cache); with an empty "
              f"cache (compiling) {compile_s:.2f} s ({cold['load']:.2f} s compile); saving = NumPy path "
              f"{c_np:.2f} s - kernel {c_nb:.2f} s CPU; auto uses the kernel from "
              f"{_dp_min_points():,} points or once loaded; pip install numba+llvmlite: 5.9 s here (README)"),
    )]


def _dp_min_points() -> int:
    from ..method.simplify import DP_KERNEL_MIN_POINTS

    return DP_KERNEL_MIN_POINTS


def case_hmm_hmmlearn(sizes: Sizes) -> list[BenchRow]:
    """Viterbi on a paper-like model of 2,000 states × 1,000 steps (quick: 200 × 200) vs hmmlearn's decode.

    Two rows: ours with the sparse model (what :func:`forcelfd.method.hmm.estimate` picks above ``SPARSE_THRESHOLD``)
    and ours with dense ndarrays (what it picks below), both against the same hmmlearn run.
    """
    from ..method.hmm import estimate, log_likelihood_of_path, viterbi

    m, steps = sizes.hmm_states, sizes.hmm_steps
    n_symbols = _n_symbols_for(m, sizes)
    obs = digital_observations(n_symbols, steps)
    states, observations = paper_like_demos(m, n_symbols)
    pi, A, B = estimate(states, observations, m, n_symbols, 1 / m, 0.0, sparse=True)
    A_dense, B_dense = A.toarray(), B.toarray()
    t_sp, c_sp, (lp_sp, path_sp) = best_of(lambda: viterbi(obs, pi, A, B), sizes.repeat)
    t_de, c_de, (lp_de, path_de) = best_of(lambda: viterbi(obs, pi, A_dense, B_dense), sizes.repeat)
    desc = f"Viterbi, {m:,} states x {steps:,} steps, paper-like model, pseudo-count 1/m"
    target = "ratio >= 100, same path and log-probability"
    rows = [
        BenchRow("hmm-hmmlearn", desc + " (sparse)", t_sp, c_sp, "hmmlearn (not installed)", target=target),
        BenchRow("hmm-hmmlearn-dense", desc + " (dense)", t_de, c_de, "hmmlearn (not installed)", target=target),
    ]
    from ..method.hmm import SPARSE_THRESHOLD

    auto = "sparse" if m > SPARSE_THRESHOLD else "dense"
    base_note = (f"estimate(sparse=None) picks {auto} at {m:,} states; log-prob sparse {lp_sp:.12g}, "
                 f"dense {lp_de:.12g}; sparse and dense paths equal: {np.array_equal(path_sp, path_de)}")
    for r in rows:
        r.note = base_note
    version = dist_version("hmmlearn")
    if version is None:
        return rows
    from hmmlearn.hmm import CategoricalHMM

    ref_model = CategoricalHMM(n_components=m, n_features=n_symbols, init_params="", params="")
    ref_model.startprob_, ref_model.transmat_, ref_model.emissionprob_ = pi, A_dense, B_dense
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t_ref, c_ref, (lp_ref, path_ref) = best_of(
            lambda: ref_model.decode(obs.reshape(-1, 1), algorithm="viterbi"), 1
        )
    for r, lp, path in ((rows[0], lp_sp, path_sp), (rows[1], lp_de, path_de)):
        same_lp = math.isclose(lp, lp_ref, rel_tol=1e-10, abs_tol=1e-10)
        if np.array_equal(path, path_ref) and same_lp:
            r.agree = "yes"
        elif same_lp and math.isclose(log_likelihood_of_path(obs, path_ref, pi, A, B), lp, rel_tol=1e-10):
            r.agree = "yes (tie)"  # an equally probable path: hmmlearn breaks ties differently
        else:
            r.agree = "NO"
        r.reference, r.reference_s, r.ratio = f"hmmlearn {version}", t_ref, speed_ratio(t_ref, r.ours_s)
        r.reference_cpu_s = c_ref
        r.met = "no" if r.ratio < 100 or r.agree == "NO" else "yes" if r.agree == "yes" else "yes (ties)"
        r.note += f"; hmmlearn {lp_ref:.12g} (|diff| {abs(lp - lp_ref):.2g})"
        if r.agree == "yes (tie)":
            r.note += (f"; the paths differ at {int(np.count_nonzero(path != path_ref))} of {steps} steps between "
                       "equally probable states (ours breaks ties to the smallest index, hmmlearn to the largest)")
    return rows


def case_hmm_large(sizes: Sizes) -> list[BenchRow]:
    """Estimate (counting, sparse) and Viterbi at 1,000,000 states × 1,000 steps (quick: 20,000 states).

    Every state emits only the few time symbols it was seen with; transitions carry the uniform pseudo-count
    1/m as a rank-one term.  Budget: 10 s and 2 GB for estimation plus decoding.
    """
    from ..method.hmm import estimate, viterbi

    m, steps = sizes.hmm_large_states, sizes.hmm_steps
    n_symbols = _n_symbols_for(m, sizes)
    obs = digital_observations(n_symbols, steps)
    states, observations = paper_like_demos(m, n_symbols)
    n_samples = sum(map(len, states))

    def run() -> tuple[Any, ...]:
        t0 = time.perf_counter()
        model = estimate(states, observations, m, n_symbols, 1 / m, 0.0)
        t1 = time.perf_counter()
        lp, path = viterbi(obs, *model)
        return t1 - t0, time.perf_counter() - t1, model, lp, path

    ours, ours_cpu, (t_est, t_vit, (_, A, B), lp, _) = best_of(run, sizes.repeat)
    del A, B
    peak = peak_mib(run)
    budget = 10.0
    return [BenchRow(
        "hmm-large", f"estimate + Viterbi, {m:,} states x {steps:,} steps (30 demos, {n_samples:,} samples)",
        ours, ours_cpu, f"target {budget:g} s", reference_s=budget, reference_cpu_s=budget,
        ratio=speed_ratio(budget, ours), memory_mib=peak,
        target="< 10 s and < 2 GB", met=met_budget(ours, ours_cpu, budget, peak < 2048),
        note=f"estimate {t_est:.2f} s, Viterbi {t_vit:.2f} s; log-prob {lp:.12g}; sparse model chosen by size",
    )]


def case_end_to_end(sizes: Sizes) -> list[BenchRow]:
    """1,000 simulated demonstrations (100 users × 10 trials; quick: 20) fitted with the paper's §3.4
    configuration (12-D, tolerance 0.005) and one trajectory generated (§3.5 digital sequence); budget 30 s.

    The simulation is not timed against the budget; its time is in the note.  When the model is small enough
    for both HMM back-ends (≤ 5000 states), the automatically chosen one is checked against the other.
    """
    from ..data.simulate import simulate_dataset
    from ..method.pipeline import ForceLfD
    from ..method.presets import SECTION_34_CONFIG

    w0 = time.perf_counter()
    demos, _ = simulate_dataset(seed=0, n_users=sizes.e2e_users, n_trials=sizes.e2e_trials)
    t_sim = time.perf_counter() - w0
    cfg = SECTION_34_CONFIG

    def run() -> tuple[ForceLfD, Any]:
        model = ForceLfD(cfg).fit(demos)
        return model, model.generate()

    ours, ours_cpu, (model, traj) = best_of(run, min(2, sizes.repeat))
    m = model.n_states_
    backend = type(model.transmat_).__name__
    agree = "-"
    if m <= 5000:
        from ..method.hmm import SPARSE_THRESHOLD

        other = ForceLfD(cfg.replace(sparse=m <= SPARSE_THRESHOLD)).fit(demos).generate()
        same = (np.array_equal(other["state"].to_numpy(), traj["state"].to_numpy())
                and math.isclose(other.attrs["log_prob"], traj.attrs["log_prob"], rel_tol=1e-12))
        agree = "yes" if same else "NO"
    budget = 30.0
    return [BenchRow(
        "end-to-end", f"fit {len(demos):,} simulated demonstrations (§3.4, 12-D) + generate one trajectory",
        ours, ours_cpu, f"target {budget:g} s", reference_s=budget, reference_cpu_s=budget,
        ratio=speed_ratio(budget, ours), agree=agree,
        target="< 30 s", met=met_budget(ours, ours_cpu, budget),
        note=(f"simulating them took {t_sim:.1f} s (not counted); {m:,} states, {model.n_time_groups_} time "
              f"groups, HMM matrices {backend} (chosen by size); {len(traj)} points generated"
              + ("; agree = same path and log-probability as the other back-end" if agree != "-" else "")),
    )]


def case_playback(sizes: Sizes) -> list[BenchRow]:
    """One embedded trial replayed by the simulated stylus and the Panda (``forcelfd.playback.play``) against
    MuJoCo's bare ``mj_step`` loop for the same steps of the same scene, in the same run.

    Targets (issue "Close the loop", item 6), scaled to the trial's duration: a 10 s trial at 1 kHz under 0.5 s
    CPU with the stylus and under 2 s CPU with the Panda.  The ratio is bare loop / ours (the share of the time
    spent in the physics); the note gives the CPU seconds per simulated second.
    """
    from ..data.folder import load_demonstrations
    from ..data.workspace import workspace_of
    from ..evaluation.experiments import select_test_trial
    from ..method.preprocessing import preprocess
    from ..playback.run import bare_step_seconds, play, reference_from
    from ..playback.scene import SceneConfig

    demos = [preprocess(d) for d in load_demonstrations(Path(__file__).resolve().parents[2] / "data" / "raw")]
    demo = demos[select_test_trial(demos)]
    ref = reference_from(demo.to_frame(), demo.meta.get("sensor_to_platform"))
    ws = workspace_of(demo.meta.get("scene"))
    config = SceneConfig()
    duration = float(ref["t"].iloc[-1] - ref["t"].iloc[0])
    rows = []
    for robot, per_10s in (("stylus", 0.5), ("panda", 2.0)):
        repeat = 1 if sizes.quick else sizes.repeat
        ours, ours_cpu, run = best_of(lambda robot=robot: play(ref, config, ws, robot), repeat)
        steps = int(run.attrs["steps"])
        bare = min((bare_step_seconds(ref, robot, steps, config, ws) for _ in range(repeat)), key=lambda x: x[0])
        budget = per_10s * duration / 10.0
        rows.append(BenchRow(
            f"playback-{robot}", f"replay of {demo.name} ({duration:.1f} s, {steps:,} steps at "
            f"{1 / config.timestep_s:.0f} Hz) by the {robot}, controller and recording included",
            ours, ours_cpu, "bare mj_step loop, same scene and steps", reference_s=bare[0], reference_cpu_s=bare[1],
            ratio=speed_ratio(bare[0], ours), target=f"< {per_10s:g} s CPU per 10 s trial",
            met=("" if sizes.quick else "yes" if ours_cpu <= budget else "no"),
            note=(f"{ours_cpu / duration:.3f} s CPU per simulated second (bare loop {bare[1] / duration:.3f}); "
                  f"budget for this trial {budget:.2f} s CPU; {1e6 * bare[0] / steps:.1f} us per bare step, "
                  f"{1e6 * ours / steps:.1f} us per step with the controller"),
            sizes="quick" if sizes.quick else "full"))
    return rows


def _tree_cpu_s() -> float:
    """CPU seconds of this process, its reaped children and its live descendants (Linux ``/proc``; joblib's
    worker processes outlive a call, so their time is read from ``/proc/<pid>/stat``)."""
    import resource

    own = time.process_time()
    reaped = resource.getrusage(resource.RUSAGE_CHILDREN)
    total = own + reaped.ru_utime + reaped.ru_stime
    try:
        tick = os.sysconf("SC_CLK_TCK")
        parent: dict[int, int] = {}
        cpu: dict[int, float] = {}
        for entry in os.listdir("/proc"):
            if not entry.isdigit():
                continue
            try:
                with open(f"/proc/{entry}/stat", encoding="ascii", errors="replace") as fh:
                    fields = fh.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            parent[int(entry)] = int(fields[1])
            cpu[int(entry)] = (int(fields[11]) + int(fields[12])) / tick
        me = os.getpid()
        for pid in cpu:
            p, seen = parent.get(pid), 0
            while p is not None and p not in (me, 0, 1) and seen < 64:
                p, seen = parent.get(p), seen + 1
            if p == me and pid != me:
                total += cpu[pid]
    except (OSError, ValueError, IndexError):
        pass
    return total


def _timed_tree(fn: Callable[[], Any]) -> tuple[float, float, Any]:
    w0, c0 = time.perf_counter(), _tree_cpu_s()
    out = fn()
    return time.perf_counter() - w0, _tree_cpu_s() - c0, out


def _numbers(folds) -> Any:
    """The folds table without its timing columns (what must not depend on the number of workers)."""
    return folds.drop(columns=[c for c in folds.columns if c.endswith("_seconds")]).reset_index(drop=True)


def case_benchmark_grid(sizes: Sizes) -> list[BenchRow]:
    """``forcelfd benchmark``'s full grid with 2 workers against the same grid with 1, bit-identical numbers.

    :func:`forcelfd.evaluation.benchmark.run_benchmark` with every
    dataset (``paper``, ``timing``, ``two-routes``, the 30
    LASA shapes), every learner, splits ``paper``, ``loo``, ``louo``, given ``start`` (quick: ``paper`` only,
    split ``paper``).  The datasets are loaded once beforehand (timed separately, in the note).  CPU time
    includes the worker processes.
    """
    from ..data.registry import DATASETS, load_dataset
    from ..evaluation.benchmark import run_benchmark

    names = DATASETS if not sizes.quick else ("paper",)
    splits = ("paper", "loo", "louo") if not sizes.quick else ("paper",)
    w0 = time.perf_counter()
    data = {name: load_dataset(name) for name in names}
    t_load = time.perf_counter() - w0

    def grid(jobs: int):
        return run_benchmark(data, given=("start",), splits=splits, n_jobs=jobs)

    ref, ref_cpu, serial = _timed_tree(lambda: grid(1))
    ours, ours_cpu, parallel = _timed_tree(lambda: grid(2))
    same = _numbers(serial).equals(_numbers(parallel))
    budget = 180.0
    n_err = int((parallel["error"].fillna("").astype(str) != "").sum())
    return [BenchRow(
        "benchmark-grid", f"forcelfd benchmark: {', '.join(names)} x {', '.join(splits)} x every learner, given "
                          f"start, n_jobs=2 ({len(parallel):,} folds)",
        ours, ours_cpu, "same grid, n_jobs=1", reference_s=ref, reference_cpu_s=ref_cpu, ratio=speed_ratio(ref, ours),
        agree="yes" if same else "NO", target=f"< {budget:g} s with 2 workers, numbers bit-identical to 1 worker",
        met="no" if not same else ("yes" if ours < budget else "no"),
        note=(f"loading the datasets {t_load:.1f} s (not counted); {n_err} failed folds; every column but "
              f"fit/generate seconds compared bit for bit (DataFrame.equals); CPU includes the worker processes; "
              f"2-worker efficiency {speed_ratio(ref, ours) / 2:.0%}"),
    )]


#: Explorer updates timed by :func:`case_explorer_update`: one control changed at a time, each a new state.
EXPLORER_UPDATES: tuple[dict[str, Any], ...] = (
    {"tolerance": 0.004}, {"tolerance": 0.006}, {"test": 3}, {"learner": "hmm-paper"}, {"learner": "promp"},
    {"learner": "mean"}, {"given": "none"}, {"learner": "gmr"}, {"learner": "hmm"}, {"tolerance": 0.005},
)


def case_read_csv(sizes: Sizes) -> list[BenchRow]:
    """One trial CSV of 1,000,000 rows x 13 columns (quick: 20,000) read and validated by
    :func:`forcelfd.data.folder.read_trial_csv`, against pandas' C parser reading the same file (no validation).

    Budget: 10 s and under 3 times the file's size in traced memory (issue: a 10^6-row trial took over 60 s and
    1.45 GB).
    """
    import tempfile

    import pandas as pd

    from ..data.folder import read_trial_csv

    n = sizes.csv_rows
    rng = np.random.default_rng(0)
    t = np.arange(n) / 100.0
    values = rng.normal(0.0, 50.0, (n, 12))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "big_trial.csv"
        with path.open("w", encoding="utf-8") as fh:
            fh.write("t,x,y,z,vx,vy,vz,fx,fy,fz,tx,ty,tz\n")
            np.savetxt(fh, np.column_stack([t, values]), fmt="%.5f", delimiter=",")
        size_mib = path.stat().st_size / MIB
        ours, ours_cpu, demo = best_of(lambda: read_trial_csv(path), sizes.repeat)
        ref, ref_cpu, frame = best_of(lambda: pd.read_csv(path), sizes.repeat)
        peak = peak_mib(lambda: read_trial_csv(path))
    agree = np.array_equal(demo.t, frame["t"].to_numpy()) and np.array_equal(
        demo.values, frame[list(demo.columns)].to_numpy())
    budget = 10.0
    return [BenchRow(
        "read-csv", f"read and validate one trial CSV, {n:,} rows x 13 columns ({size_mib:.0f} MiB)",
        ours, ours_cpu, f"pandas {pd.__version__} read_csv", reference_s=ref, reference_cpu_s=ref_cpu,
        ratio=speed_ratio(ref, ours), agree="yes" if agree else "NO", memory_mib=peak,
        target="< 10 s and < 3x the file in memory",
        met=met_budget(ours, ours_cpu, budget, peak < 3 * size_mib),
        note=f"peak traced memory {peak / size_mib:.2f}x the file's {size_mib:.0f} MiB; pandas' parser does not "
             "validate (columns, numbers, bounds, increasing time)",
    )]


def case_explorer_update(sizes: Sizes) -> list[BenchRow]:
    """One update of the explorer (``forcelfd.explorer.Explorer.update``) on the embedded dataset: < 300 ms.

    After a first (cold) update that loads and preprocesses the dataset, the updates of
    :data:`EXPLORER_UPDATES` are timed one by one, each a state not computed before (one fit, one generation,
    the metrics and the key-point counts); ours is the slowest, the note has the median.  The figure is not
    drawn.
    """
    from ..explorer.engine import Explorer

    budget = 0.3
    target = f"< {budget * 1e3:.0f} ms per update"
    ex = Explorer()
    w0 = time.perf_counter()
    ex.update()
    cold = time.perf_counter() - w0
    updates = EXPLORER_UPDATES[:3] if sizes.quick else EXPLORER_UPDATES
    times: list[tuple[float, float, str]] = []
    for change in updates:
        w, c, result = _timed_tree(lambda change=change: ex.update(**change))
        label = ", ".join(f"{k}={v}" for k, v in change.items())
        times.append((w, c, label + (" (cached)" if getattr(result, "cached", False) else "")))
    worst = max(times)
    med = float(np.median([t[0] for t in times]))
    return [BenchRow(
        "explorer-update", f"Explorer.update on the embedded dataset, {len(times)} updates one control at a time",
        worst[0], worst[1], f"target {budget * 1e3:.0f} ms", reference_s=budget, reference_cpu_s=budget,
        ratio=speed_ratio(budget, worst[0]), target=target, met=met_budget(worst[0], worst[1], budget),
        note=(f"slowest: {worst[2]} ({worst[0] * 1e3:.0f} ms); median {med * 1e3:.0f} ms; first update (loads "
              f"and preprocesses the dataset) {cold:.2f} s; "
              + "; ".join(f"{lab} {w * 1e3:.0f} ms" for w, _, lab in times)),
    )]


def _subprocess_tree(args: Sequence[str], cwd: str | os.PathLike[str], env: dict[str, str] | None = None
                     ) -> tuple[float, float, Any]:
    """Run a command; (wall seconds, CPU seconds of it and its descendants, the completed process)."""
    import subprocess

    return _timed_tree(lambda: subprocess.run(list(args), cwd=cwd, env=env, capture_output=True, text=True))


def _fresh_env() -> dict[str, str]:
    """This process's environment without the test suite's variables (``FORCELFD_QUICK*``, ``PYTEST_*``), so a
    command timed from inside pytest runs as a user's would (full notebooks, no worker folders)."""
    return {k: v for k, v in os.environ.items() if not k.startswith(("FORCELFD_QUICK", "PYTEST_"))}


def _tail(text: str, lines: int = 3) -> str:
    return " | ".join(line.strip() for line in text.strip().splitlines()[-lines:])


def case_reproduce(sizes: Sizes) -> list[BenchRow]:
    """``forcelfd reproduce`` of every notebook in full, two at a time: < 4 min on the 2-core machine.

    Run as ``forcelfd reproduce --check --jobs 2`` in a fresh process: the same notebooks and computations as
    ``forcelfd reproduce``, into a temporary folder (the repository is not written), plus the comparison of
    the fresh records with ``results/`` (agree = the check passed).  Quick: notebook 06 only, the quickest
    of those measured (``--only`` 06, 04, 09, 01, 05: 6.9, 7.7, 8.8, 9.6, 10.6 s in all on the 2-core machine);
    it has no record in ``results/``, so the quick check compares none.
    """
    import sys
    import tempfile

    from ..core.paths import repo_root

    budget = 240.0
    only = ["--only", "06"] if sizes.quick else []
    with tempfile.TemporaryDirectory(prefix="forcelfd-bench-reproduce-") as tmp:
        wall, cpu, proc = _subprocess_tree(
            [sys.executable, "-m", "forcelfd", "reproduce", "--check", "--jobs", "2", "--no-progress", "--out",
             str(Path(tmp) / "out"), *only], cwd=repo_root(), env=_fresh_env())
    per_nb = [line for line in proc.stdout.splitlines() if line.endswith(" s") and ".ipynb: " in line]
    slowest = sorted(per_nb, key=lambda line: -float(line.rsplit(": ", 1)[1][:-2]))[:3]
    ok = proc.returncode == 0
    return [BenchRow(
        "reproduce", f"forcelfd reproduce --check --jobs 2: {len(per_nb)} notebook{'s' * (len(per_nb) != 1)} in full "
                     "(a fresh process; the repository is not written)",
        wall, cpu, f"target {budget:g} s", reference_s=budget, reference_cpu_s=budget, ratio=speed_ratio(budget, wall),
        agree="yes" if ok else "NO", target=f"< {budget:g} s (every notebook, the benchmark included)",
        met="yes" if ok and wall < budget else "no",  # a two-core budget: wall-clock time only
        note=(f"exit status {proc.returncode}; agree = every full-run claim held and every record equals "
              f"results/; CPU includes the kernels and their workers; slowest: {'; '.join(slowest) or '-'}"
              + ("" if ok else f"; stderr: {_tail(proc.stderr)}")),
    )]


def case_test_suite(sizes: Sizes) -> list[BenchRow]:
    """The README's test command (:data:`TEST_COMMAND`) in a fresh process: < 3 min on the 2-core machine.

    Not run at the quick sizes (the suite's own tests would run it recursively); the row says so.
    """
    import sys

    from ..core.paths import repo_root

    budget = 180.0
    target = f"< {budget:g} s on 2 cores"
    if sizes.quick:
        return [BenchRow("test-suite", "the README's test command", math.nan, math.nan,
                         f"target {budget:g} s (not run at quick sizes)", target=target,
                         note="not run at the quick sizes (the test suite itself runs them)")]
    wall, cpu, proc = _subprocess_tree([sys.executable, *TEST_COMMAND[1:], "-q", "-p", "no:cacheprovider"],
                                       cwd=repo_root(), env=_fresh_env())
    ok = proc.returncode == 0
    summary = next((line.strip("= ") for line in reversed(proc.stdout.splitlines()) if " in " in line
                    and ("passed" in line or "failed" in line)), "no summary line")
    return [BenchRow(
        "test-suite", f"the README's test command ({' '.join(TEST_COMMAND)}), a fresh process",
        wall, cpu, f"target {budget:g} s", reference_s=budget, reference_cpu_s=budget, ratio=speed_ratio(budget, wall),
        agree="yes" if ok else "NO", target=target, met="yes" if ok and wall < budget else "no",
        note=f"{summary}; {os.cpu_count()} cores; CPU includes the xdist workers, kernels and subprocesses",
    )]


