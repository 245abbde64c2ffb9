"""Regenerate the "own recordings" test folders (committed beside this script; run from the repository root).

Each folder is what a user might bring: six trials (2 users x 3) of the simulated experiment written as
another lab would record them, without the columns their set-up lacks:

* ``no_torque_50hz/``: ``t,x,y,z,vx,vy,vz,fx,fy,fz`` at 50 Hz (a force sensor without torque, a faster logger);
* ``no_torque/``: ``t,x,y,z,vx,vy,vz,fx,fy,fz`` at 10 Hz;
* ``position_only/``: ``t,x,y,z,vx,vy,vz`` at 10 Hz (no force sensor).

``python tests/data/own/make.py`` rewrites them (seed 7); ``tests/test_own_recordings.py`` checks they match.
"""

from __future__ import annotations

import dataclasses
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
FOLDERS = {
    "no_torque_50hz": (50.0, ("position", "velocity", "force")),
    "no_torque": (10.0, ("position", "velocity", "force")),
    "position_only": (10.0, ("position", "velocity")),
}


def build(name: str, out: Path) -> list[Path]:
    from forcelfd.data.folder import write_dataset
    from forcelfd.data.simulate import SimulationConfig, simulate_dataset

    rate, magnitudes = FOLDERS[name]
    cfg = SimulationConfig(sampling_rate_hz=rate, tracker_rate_hz=150.0 if rate == 50.0 else 120.0,
                           timestamp_jitter_s=0.002 * 10.0 / rate)  # the same jitter relative to the period
    demos, meta = simulate_dataset(seed=7, n_users=2, n_trials=3, config=cfg)
    keep = [c for c in demos[0].columns if any(c in cols for cols in (_cols(m) for m in magnitudes))]
    kept = [dataclasses.replace(d, values=d.values[:, [d.columns.index(c) for c in keep]], columns=tuple(keep))
            for d in demos]
    meta = dataclasses.replace(meta, description=f"own-recordings test folder {name!r}: the simulator at "
                               f"{rate:g} Hz (seed 7), columns {', '.join(('t', *keep))}; see tests/data/own/make.py",
                               extra={})
    if out.exists():
        shutil.rmtree(out)
    return write_dataset(out, kept, meta)


def _cols(magnitude: str) -> tuple[str, ...]:
    from forcelfd.data.types import MAGNITUDES

    return MAGNITUDES[magnitude]


if __name__ == "__main__":
    for name in FOLDERS if len(sys.argv) < 2 else sys.argv[1:]:
        print(name, len(build(name, HERE / name)), "files")
