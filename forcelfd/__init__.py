"""forcelfd: learning trajectories with motion and interaction forces from demonstrations.

A reproduction of Manrique-Cordoba et al., *Trajectory Learning Using HMM: Towards Surgical Robotics
Implementation*, Sensors 2025, 25(11), 3487: filter and crop demonstrations, normalise each magnitude with a
weight, simplify with N-dimensional Douglas–Peucker, quantise key points into a codebook, train a discrete
HMM (states = codebook entries, observations = discretised normalised time), decode with Viterbi.
"""

from __future__ import annotations

from .codebook import Codebook
from .data import MAGNITUDES, Demonstration
from .dataset_io import load_demonstrations
from .errors import ForceLfDError
from .lasa import lasa_shapes, load_lasa
from .pipeline import ForceLfD, PipelineConfig
from .preprocess import PreprocessConfig, preprocess
from .scaling import MagnitudeScaler
from .simplify import douglas_peucker, visvalingam_whyatt

__version__ = "0.1.0"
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
