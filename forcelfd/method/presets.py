"""One registry of named configurations: the paper's experiments (§3.1–§3.5) and the decoding variants.

Python and every subcommand (``train``, ``evaluate``, ``experiments``, ``benchmark``: ``--variant``) use the
same presets, with the same default (:data:`DEFAULT_VARIANT`).

Unstated values (method notes §1) are chosen here and said so: the §3.1 tolerance (0.01, the value §3.3
starts from), the weights (1), the number of time groups (the authors' code rule).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..core.errors import ForceLfDError
from .pipeline import PipelineConfig

__all__ = ["ABLATION_STEPS", "DEFAULT_VARIANT", "EXPERIMENTS", "Experiment", "VARIANTS", "check_variant",
           "experiment_config", "preset"]


@dataclass(frozen=True)
class Experiment:
    """One of the paper's experiments.

    Attributes
    ----------
    name : str
        Identifier, e.g. ``"3.3b"``.
    title : str
    config : PipelineConfig
        The configuration as the paper gives it (bin-centre decoding, MATLAB start convention).
    protocol : str
        ``"holdout"`` (one test trial, the rest trained) or ``"digital"`` (all trained, uniform sequence).
    paper_rmse_mm : float
        The RMSE the paper reports [mm].
    figure : str
        The paper's figure.
    """

    name: str
    title: str
    config: PipelineConfig
    protocol: str
    paper_rmse_mm: float
    figure: str


_PAPER = {"decode": "center", "start": "matlab"}
_MOTION = ("position", "velocity")
_RES_31A = {"position": 100, "velocity": 10}
_RES_31B = {"position": 100, "velocity": [20, 20, 10]}
_RES_FORCE = {**_RES_31B, "force": [20, 20, 5]}
_RES_FULL = {**_RES_FORCE, "torque": [20, 20, 5]}
_ALL = ("position", "velocity", "force", "torque")

#: The paper's experiments, in order.
EXPERIMENTS: dict[str, Experiment] = {
    e.name: e
    for e in [
        Experiment("3.1a", "Motion only: position 100, velocity 10 groups",
                   PipelineConfig(magnitudes=_MOTION, resolution=_RES_31A, tolerance=0.01, **_PAPER),
                   "holdout", 0.44, "fig4a"),
        Experiment("3.1b", "Motion only: velocity x,y 20 groups",
                   PipelineConfig(magnitudes=_MOTION, resolution=_RES_31B, tolerance=0.01, **_PAPER),
                   "holdout", 0.34, "fig4b"),
        Experiment("3.3a", "Motion + linear force, tolerance 0.01",
                   PipelineConfig(magnitudes=_MOTION + ("force",), resolution=_RES_FORCE, tolerance=0.01, **_PAPER),
                   "holdout", 0.46, "fig6a"),
        Experiment("3.3b", "Motion + linear force, tolerance 0.005",
                   PipelineConfig(magnitudes=_MOTION + ("force",), resolution=_RES_FORCE, tolerance=0.005, **_PAPER),
                   "holdout", 0.31, "fig6b"),
        Experiment("3.4", "Motion + force + torque (12-D), tolerance 0.005",
                   PipelineConfig(magnitudes=_ALL, resolution=_RES_FULL, tolerance=0.005, **_PAPER),
                   "holdout", 0.29, "fig6c"),
        Experiment("3.5", "12-D, all 30 trained, digital observation sequence",
                   PipelineConfig(magnitudes=_ALL, resolution=_RES_FULL, tolerance=0.005, **_PAPER),
                   "digital", 0.21, "fig7a"),
    ]
}

#: The ablation from the paper's procedure to forcelfd's best HMM variant: cumulative steps, each a label
#: and the configuration changes it adds to the previous step.  Measured in notebook 12 (leave-one-out on the
#: simulated dataset; LASA and the scenarios are reported with these choices, not tuned on them).
ABLATION_STEPS: tuple[tuple[str, dict[str, object]], ...] = (
    ("paper (center, matlab)", {}),
    ("+ centroid decoding", {"decode": "centroid"}),
    ("+ empirical start", {"start": "empirical"}),
    ("+ pseudo-emissions 0.1", {"pseudo_emissions": 0.1}),
)

#: The named variants: the paper's procedure (the authors' code: bin centre, MATLAB ``hmmviterbi`` start),
#: forcelfd's decoding fixes (centroid decoding, estimated start), and ``hmm``, every step of
#: :data:`ABLATION_STEPS` (the variant leave-one-out found best).  Each maps to the configuration changes it
#: applies to a base configuration.
VARIANTS: dict[str, dict] = {
    "paper": dict(_PAPER),
    "forcelfd": {"decode": "centroid", "start": "empirical"},
    "hmm": {k: v for _, changes in ABLATION_STEPS for k, v in changes.items()},
}
#: The variant every command and function uses when none is named.
DEFAULT_VARIANT = "hmm"


def check_variant(variant: str) -> str:
    """``variant`` if it names a preset, else a :class:`ForceLfDError` listing them."""
    if variant not in VARIANTS:
        raise ForceLfDError(f"unknown variant {variant!r}; expected one of {', '.join(VARIANTS)}")
    return variant


def preset(variant: str = DEFAULT_VARIANT, base: PipelineConfig | None = None, **overrides) -> PipelineConfig:
    """A named variant applied to a base configuration (default: the paper's richest experiment, §3.4).

    ``preset("paper")`` is the paper's procedure, ``preset("hmm")`` forcelfd's best variant — what
    ``forcelfd train``, ``evaluate``, ``experiments`` and ``benchmark`` use by default (``--variant``).
    """
    check_variant(variant)
    if base is not None and not isinstance(base, PipelineConfig):
        raise ForceLfDError(f"base must be a PipelineConfig, got {type(base).__name__}")
    cfg = base if base is not None else EXPERIMENTS["3.4"].config
    return cfg.replace(**{**VARIANTS[variant], **overrides})


def experiment_config(name: str, variant: str = "paper", **overrides) -> PipelineConfig:
    """The configuration of a named experiment, in a decoding variant, with optional overrides."""
    if name not in EXPERIMENTS:
        raise ForceLfDError(f"unknown experiment {name!r}; expected one of {', '.join(EXPERIMENTS)}")
    check_variant(variant)
    return EXPERIMENTS[name].config.replace(**{**VARIANTS[variant], **overrides})
