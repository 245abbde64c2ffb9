"""forcelfd: learning trajectories with motion and interaction forces from demonstrations.

A reproduction of Manrique-Cordoba et al., *Trajectory Learning Using HMM: Towards Surgical Robotics
Implementation*, Sensors 2025, 25(11), 3487: filter and crop demonstrations, normalise each magnitude with a
weight, simplify with N-dimensional Douglas–Peucker, quantise key points into a codebook, train a discrete
HMM (states = codebook entries, observations = discretised normalised time), decode with Viterbi.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

#: The public names and the module each lives in.  They are imported on first use (PEP 562), so that
#: ``import forcelfd`` and every command-line call load only what they need.
_EXPORTS: dict[str, str] = {
    "MAGNITUDES": "data",
    "Codebook": "codebook",
    "Demonstration": "data",
    "ForceLfD": "pipeline",
    "ForceLfDError": "errors",
    "MagnitudeScaler": "scaling",
    "PipelineConfig": "pipeline",
    "douglas_peucker": "simplify",
    "lasa_shapes": "lasa",
    "load_demonstrations": "dataset_io",
    "load_lasa": "lasa",
    "visvalingam_whyatt": "simplify",
}
__all__ = [
    "MAGNITUDES",
    "Codebook",
    "Demonstration",
    "ForceLfD",
    "ForceLfDError",
    "MagnitudeScaler",
    "PipelineConfig",
    "PreprocessConfig",
    "__version__",
    "douglas_peucker",
    "lasa_shapes",
    "load_demonstrations",
    "load_lasa",
    "preprocess",
    "visvalingam_whyatt",
]

# Imported now, not on first use: importing the submodule ``forcelfd.preprocess`` would otherwise bind the
# package attribute ``preprocess`` to the module, hiding the function of the same name.
from .preprocess import PreprocessConfig, preprocess  # noqa: E402

if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs
    from .codebook import Codebook
    from .data import MAGNITUDES, Demonstration
    from .dataset_io import load_demonstrations
    from .errors import ForceLfDError
    from .lasa import lasa_shapes, load_lasa
    from .pipeline import ForceLfD, PipelineConfig
    from .scaling import MagnitudeScaler
    from .simplify import douglas_peucker, visvalingam_whyatt


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'forcelfd' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
