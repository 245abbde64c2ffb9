"""The scores of an executed run: what a simulated robot following a learner's reference achieves.

Defined here, beside the other metrics, and computed by :func:`forcelfd.playback.executed_metrics` (which runs the
physics).  Every key is lower-is-better, as :data:`forcelfd.metrics.scores.METRICS`' are; contact *kept* is 100
minus ``exec_contact_lost_pct``.
"""

from __future__ import annotations

__all__ = ["EXECUTED_METRICS"]

#: The keys of :func:`forcelfd.playback.executed_metrics` and their meaning.
EXECUTED_METRICS: dict[str, str] = {
    "exec_contact_lost_pct": "executed contact lost [%]: share of the held-out demonstration's contact samples "
    "(|F| > 1 N, paired by normalised time) at which the stylus following the reference does not touch the "
    "surface (contact kept = 100 - this)",
    "exec_force_rmse_n": "executed normal-force RMSE [N]: the stylus's achieved normal force against the held-out "
    "demonstration's, over its contact samples (paired by normalised time)",
    "exec_peak_err_n": "executed press-peak error [N]: |achieved peak normal force - the demonstration's|",
    "exec_tracking_mm": "executed tracking error [mm]: RMS distance between the achieved and the commanded contact "
    "point (how well the stylus follows the learner's reference)",
    "exec_divider_contact_pct": "executed divider contact [% of samples]: the stylus touches the divider between "
    "the lanes (lane scenarios)",
    "exec_divider_depth_mm": "executed divider depth [mm]: the deepest the stylus presses into the divider's "
    "contact (0 when clear; lane scenarios)",
}
