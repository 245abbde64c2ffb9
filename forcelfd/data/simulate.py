"""A physically grounded simulator of the paper's experiment (§2.1), the default dataset of this repository.

The paper's 30 recordings (10 users x 3 trials) are not public.  This module simulates the same experiment so
that every stage of the pipeline has data with the same structure, units and statistics:

* **Task** (Fig. 2b).  On a workspace platform stands an obstacle: a prism whose ridge runs across the path,
  with a straight ascent, a flat top (the white "X" at its middle) and a straight descent, edges rounded.  The
  tool tip starts at Point 1 on the platform, slides up the slope, across the top and down to Point 2 along a
  straight line in plan, keeping contact throughout.  At the X the demonstrator slows down (or stops) and
  presses.  Before contact the tool comes down from above (no contact force); after Point 2 it lifts off.
* **Human motion.**  Between the path's corners (Point 1, foot of the ascent, top edge, X, top edge, foot of
  the descent, Point 2) the progress along the path is a minimum-jerk (quintic Hermite) profile with reduced
  speed at the corners and a slow creep (or a dwell) at the X; approach and retreat are minimum-jerk too.
  Each demonstrator has a style (speed, normal force, press strength and duration, smoothness, lateral offset,
  tool tilt); each trial varies around it.  Faster demonstrators tend to be smoother.  The hand is not a
  machine: the speed fluctuates by a few per cent (a time warp) and the tip wobbles sideways across the drawn
  line (band-limited sub-movements, 0.2-2 mm RMS, that pause when the tip sticks).  Contact constrains the tip
  to the surface, so demonstrations differ mostly along the path (timing) and only by millimetres across it.
* **Contact mechanics.**  Normal force ``N`` (a base level with a slow wobble, loaded at touchdown, unloaded
  at lift-off, plus a raised-cosine press bump at the X); tangential force from regularised Coulomb friction
  ``mu N`` along the sliding direction, blending into the tool's own push (its tilt) when the tip sticks; the
  platform/tool compliance moves the tip into the surface by ``c N`` (a fraction of a millimetre, most visible
  during the press: "the positional variation associated with the force applied at the midpoint").
* **Force/torque sensor** (OnRobot HEX, under the platform).  Its z axis is parallel to the platform surface
  and perpendicular to the path (paper §3.2), so the force lies in its x-y plane and ``fz`` carries only small
  lateral components; its x, y axes are rolled about z so that both see the normal force (Fig. 5).  Torque is
  the moment about the sensor origin, ``(p_contact - o_sensor) [m] x F [N]``.  White noise and a small
  constant per-trial bias (residual after taring) are added.
* **Tracker** (OptiTrack V120:Trio overhead, 120 frames/s).  The tip position in the tracker's own frame (Y up,
  yawed and slightly tilted with respect to the platform) with white per-frame noise of a few hundredths of a
  millimetre.  The tracker software differentiates at the frame rate (central differences); the logger
  averages the 12 frames of each 0.1 s logging interval, for position and velocity alike (tracker frame, mm,
  mm/s).  The F/T sensor is read once per logging instant.  Signals are at the nominal instants k / rate; the
  logged timestamps carry the logger's jitter.

**Scenarios** (``scenario=`` of :func:`simulate_dataset`, ``forcelfd simulate --scenario``).  Every scenario
keeps the task, the instruments, the users' styles and the seed contract above; a scenario's own random draws
come from a separate stream (``SeedSequence(seed)``'s third child), so with the same seed the users, their
styles and every trial's other parameters are those of ``paper``.  Its parameters are the fields of its
dataclass, recorded in ``metadata.json`` under ``simulation.scenario`` (absent for ``paper``) and per trial in
the ground truth.

* ``"paper"`` (:class:`PaperScenario`, the default): the experiment as described above; the committed
  ``data/raw``.  One route, a mild per-trial time warp (trial speed CV 0.06, segment speed CV 0.05), presses of
  0.8-1.5 s per user (x a trial CV of 0.12), users' lateral offsets ~1.5 mm and trials' ~0.5 mm.
* ``"timing"`` (:class:`TimingScenario`): the same geometry and route with strong timing variability, as
  hurried or hesitant demonstrators.  (1) Each moving segment of the slide (lead-in, ascent, the two halves of
  the top, descent, lead-out) gets its own per-trial speed factor, and the approach and retreat durations one
  each: log-normal with log-sd ``segment_speed_cv`` = 0.25 (clipped at 2.5 sigma, factors 0.54-1.87; CV of the
  factor ~0.25).  This replaces the paper's segment CV 0.05; the trial speed (CV 0.06) is kept.  (2) 0-2
  hesitations per trial (``hesitation_count_range``, uniform integer): a near-stop at 0-10 % of the trial's
  speed (``hesitation_speed_ratio_range``) lasting ``hesitation_duration_range_s`` = 0.1-0.4 s, with
  minimum-jerk slowing into and out of it, at a uniformly drawn place of the moving segments at least
  ``hesitation_margin_mm`` = 8 mm from the path's corners, the press creep and each other.  At the slowest the
  tip sticks (friction gives way to the tool's push) and the sideways sub-movements pause, as in a stop at the
  X, but the normal force stays at its base level.  (3) The press
  lasts ``press_duration_range_s`` = 0.8-3 s, uniform per trial (the user's press duration is not used); its
  creep (70 % of it) covers at most ``max_creep_length_mm`` = 20 mm, so long presses creep more slowly.
* ``"two-routes"`` (:class:`TwoRoutesScenario`): multi-modal demonstrations.  The obstacle is a prism wide
  enough for two crossing lanes, and its top carries two X marks, ``lane_offset_mm`` = 20 mm to the left and
  to the right of the straight line Point 1 -> Point 2 (40 mm apart, at the X's place along the path).  Each
  trial crosses the obstacle in one lane and presses at that lane's X: the tip leaves Point 1, veers into the
  lane with a minimum-jerk lateral transition over the lead-in and ascent (complete at the top edge), crosses
  the whole top in the lane, and returns to the line over the descent and lead-out to end at Point 2.  Both
  routes climb, press and descend exactly as in ``paper`` (same heights, forces, contact), so the contact crop
  works unchanged; they differ laterally, by ~40 mm at the obstacle.  *Route choice*: each user prefers one
  lane, exactly ``n_users // 2`` users each (a random permutation; an odd user out flips a coin); each trial
  takes the other lane with probability ``switch_probability`` = 0.2 (independently).  *Predictability from
  the start*: a demonstrator places the tool at Point 1 leaning towards the lane they are about to take: the
  touchdown point's lateral offset gains ``start_lean_mm`` = 4 mm towards the chosen lane, with a per-trial
  std ``start_lean_std_mm`` = 4 mm (clipped at 2 sigma), on top of the paper's user/trial offsets (~1.6 mm).
  The lean fades out with the lateral transition.  So the side of the first contact sample (relative to the
  line) predicts the route in about 80 % of trials (measured: 80 +- 9 % over seeds 0-19, 22 of 30 for seed 0);
  the hovering start before the approach (+-5 mm uniform lateral scatter added) somewhat less (seed 0: 21 of
  30).  The timing of ``two-routes`` is the paper's (same draws), so its contact lengths are those of
  ``data/raw``.

* ``"independent-routes"`` (:class:`IndependentRoutesScenario`): the lanes of ``two-routes``, but each trial's
  lane is a fair coin, independent of the user and of the start (``switch_probability`` 0.5, no lean at the
  touchdown), so that nothing a robot measures before the ascent tells the route (seed 0: 18 of 30 trials
  take the left lane; the side of the first contact sample matches the lane in 15 of 30).
* ``"dwell"`` (:class:`DwellScenario`): ``timing``'s model with long dwells -- 1-3 near-stops of 0.5-1.5 s per
  trial at 0-5 % of the sliding speed, presses of 2-5 s and segment speed factors of log-sd 0.3 -- so that the
  normalised time of every landmark varies strongly from trial to trial.

*The divider* (both lane scenarios): between the two lanes the obstacle's top is blocked by a ridge -- lateral
half-width ``lane_offset_mm / 2`` (10 mm at 20), along the whole top between its edges, 10 mm high -- as a
structure between two access corridors.  No demonstration comes near it (the lanes are 10 mm from its faces,
the tip's lateral scatter a few mm), so it changes no recorded signal; it is what a path between the lanes
runs into (:class:`forcelfd.data.workspace.Workspace`, the geometric obstacle check and the physics scene).

The calibration transforms tracker->platform and sensor->platform go into the metadata ``frames``.  The ground
truth of each trial (contact start/stop sample, press time, the demonstrator's style, noise-free signals) is
in each :class:`~forcelfd.data.Demonstration`'s ``meta`` and, for the scalars, in ``metadata.json`` under
``"simulation"`` (see :func:`load_ground_truth`).  The CSV files hold only the columns a real recording has.

Platform frame: z up (normal to the platform surface), x and y in its plane; the path heads at
``path_heading_deg`` from the platform x axis.  Sensor frame: ``z_s`` = the horizontal direction perpendicular
to the path (to the left of travel), ``x_s = cos(a) d + sin(a) z``, ``y_s = sin(a) d - cos(a) z`` where ``d``
is the path direction in plan and ``a = sensor_roll_deg`` (``a = 0``: x along the path, y down).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import ClassVar

import numpy as np

from ..core.errors import ForceLfDError
from .folder import load_metadata, write_dataset
from .types import DatasetMetadata, Demonstration, RigidTransform

__all__ = [
    "CSV_DECIMALS",
    "DwellScenario",
    "IndependentRoutesScenario",
    "SCENARIOS",
    "PaperScenario",
    "Scenario",
    "SimulationConfig",
    "TimingScenario",
    "TwoRoutesScenario",
    "get_scenario",
    "load_ground_truth",
    "scenario_demonstrations",
    "simulate_dataset",
    "write_simulated_dataset",
]

#: Decimal places written to the CSV files: 1 ms, 1 um, 0.01 mm/s, 1 mN, 0.1 mN*m -- all far below the noise.
CSV_DECIMALS: dict[str, int] = {"t": 3, "position": 3, "velocity": 2, "force": 3, "torque": 4}

_COLUMNS = ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz", "tx", "ty", "tz")


@dataclass(frozen=True)
class SimulationConfig:
    """Every constant of the simulator, with its unit (in the name) and why it has this value.

    Ranges ``(lo, hi)`` are the spread of a demonstrator's style across users; ``*_cv`` are trial-to-trial
    coefficients of variation (log-normal, clipped at 2 sigma) and ``*_std_*`` trial-to-trial standard
    deviations.  Round-trips through JSON with :meth:`to_dict` / :meth:`from_dict`.
    """

    # ---------------------------------------------------------------- logging
    #: Logged sample rate [Hz].  The paper's trials have 42-102 contact samples (mean 73) for a careful
    #: 4-10 s slide: ~10 Hz logging (the tracker runs at 120 Hz and the sensor faster; the logger decimates).
    sampling_rate_hz: float = 10.0
    #: Std of the logger's timestamp jitter [s] (network logging; clipped at 2.5 sigma, far below 1/rate).
    timestamp_jitter_s: float = 0.002

    # ---------------------------------------------------------------- task geometry (platform frame)
    #: Direction of the path in the platform plane from the platform x axis [deg]; oblique, so that both
    #: platform x and y carry the motion (the paper's velocity varies most in x and y).
    path_heading_deg: float = 30.0
    #: Point 1 on the platform surface (x, y) [mm], away from the platform's corner.
    point1_xy_mm: tuple[float, float] = (60.0, 40.0)
    #: Flat stretch from Point 1 to the foot of the ascent [mm].
    lead_in_mm: float = 30.0
    #: Horizontal run of the ascent [mm] (with the height: a 34 deg slope a hand tool can climb sliding).
    ramp_up_run_mm: float = 45.0
    #: Height of the obstacle [mm] ("tens of mm").
    obstacle_height_mm: float = 30.0
    #: Length of the flat top along the path [mm]; the X is at its middle.
    top_length_mm: float = 50.0
    #: Horizontal run of the descent [mm].
    ramp_down_run_mm: float = 45.0
    #: Flat stretch from the foot of the descent to Point 2 [mm] (whole path ~218 mm).
    lead_out_mm: float = 30.0
    #: Softplus width of the obstacle's rounded edges [mm] (fillet radius ~5-7 mm, a machined/printed part).
    edge_rounding_mm: float = 1.0

    # ---------------------------------------------------------------- tracker
    #: Native frame rate of the tracker [Hz] (V120:Trio: 120 fps).  Must be a whole multiple of the logging
    #: rate: each logged position/velocity is the mean of the frames of its logging interval.
    tracker_rate_hz: float = 120.0
    #: Std of the tracker's white position noise per axis and frame [mm]: a rigid tool body (several markers)
    #: close to the bar jitters by a few hundredths of a mm ("the raw position signal exhibits high
    #: precision", paper 2.2.1).  After the logger's 12-frame mean: ~0.006 mm; velocity: ~10 x this per s.
    tracker_noise_mm: float = 0.02
    #: Yaw of the tracker frame about the platform normal [deg] (the bar is not aligned with the platform).
    tracker_yaw_deg: float = 23.0
    #: Tilts of the tracker frame about platform x and y [deg] (its ground plane is not exactly the platform).
    tracker_tilt_deg: tuple[float, float] = (1.2, -0.8)
    #: Translation of tracker->platform [mm]: the tracker origin in platform coordinates.
    tracker_translation_mm: tuple[float, float, float] = (-312.4, 145.8, -41.7)

    # ---------------------------------------------------------------- force/torque sensor
    #: Horizontal distance from Point 1 along the path to the sensor origin [mm] (under the X).
    sensor_along_path_mm: float = 100.0
    #: Distance from the path line to the sensor origin along the sensor z axis [mm]: the sensor sits on its
    #: side on an L-bracket under the platform's far half, off the path, so the x/y torques (lever arm x
    #: the in-plane force) carry the press and vary more than z (normal force x along-path arm).
    sensor_lateral_offset_mm: float = 200.0
    #: Depth of the sensor origin below the platform surface [mm] (plate + bracket).
    sensor_depth_mm: float = 40.0
    #: Roll of the sensor x/y axes about its z axis [deg] (bolt-pattern orientation); both x and y see N.
    sensor_roll_deg: float = 40.0
    #: Std of the sensor's white force noise per axis and logged sample [N] (order of the OnRobot HEX
    #: datasheet's signal noise, a few hundredths of a N; the paper's 5-sample moving average leaves ~0.02 N).
    force_noise_n: float = 0.04
    #: Std of the sensor's white torque noise per axis and logged sample [N*m] (HEX datasheet order, ~0.002).
    torque_noise_nm: float = 0.002
    #: Std of the per-trial residual force bias per axis after taring [N] (thermal drift between tares).
    force_bias_n: float = 0.05
    #: Largest magnitude of the force bias [N]; keeps the off-contact filtered |F| well below 0.5 N.
    force_bias_max_n: float = 0.15
    #: Std of the per-trial residual torque bias per axis [N*m].
    torque_bias_nm: float = 0.002

    # ---------------------------------------------------------------- contact mechanics
    #: Kinetic Coulomb friction coefficient of the tool tip on the platform/obstacle [-] (metal on PLA/wood).
    friction_coefficient: float = 0.25
    #: Slip speed below which friction fades into the tool's static push [mm/s] (regularised Coulomb).
    stick_speed_mm_s: float = 2.0
    #: Compliance of platform mount + tool along the surface normal [mm/N]: a few N moves the tip ~0.2-1 mm.
    contact_compliance_mm_per_n: float = 0.1

    # ---------------------------------------------------------------- demonstrator styles (across users)
    #: Mean sliding speed [mm/s], drawn stratified and uniform in pace (s/mm) so contact lengths spread
    #: evenly like the paper's 42-102 samples (mean 73, the midpoint).
    speed_range_mm_s: tuple[float, float] = (28.5, 74.0)
    #: Base normal force [N] ("slight" contact pressure; keeps |F| well above the 1 N contact threshold).
    normal_force_range_n: tuple[float, float] = (2.3, 4.5)
    #: Peak extra normal force of the press at the X [N] ("slight pressure", clearly visible in Fig. 5).
    press_force_range_n: tuple[float, float] = (2.5, 6.5)
    #: Duration of the press force bump [s] (a deliberate human push).
    press_duration_range_s: tuple[float, float] = (0.8, 1.5)
    #: Fraction of the press duration spent creeping/dwelling at the X [-].
    creep_duration_fraction: float = 0.7
    #: Speed while pressing as a fraction of the sliding speed [-] (0 = full stop).
    creep_speed_ratio_range: tuple[float, float] = (0.0, 0.4)
    #: Speed at the path's corners as a fraction of the adjacent segments' mean speeds [-] (the smoothest users
    #: hardly slow down, the least smooth slow to ~60 %).
    corner_speed_ratio_range: tuple[float, float] = (0.6, 1.0)
    #: Relative amplitude of the slow wobble of the normal force [-] (jerky users wobble more).
    force_wobble_range: tuple[float, float] = (0.04, 0.12)
    #: Frequencies of the normal-force wobble [Hz] (slow hand-force fluctuations).
    force_wobble_hz: tuple[float, float] = (0.2, 0.8)
    #: Amplitude of the lateral wander off the drawn line [mm] (smooth users wander less).
    lateral_wander_range_mm: tuple[float, float] = (0.2, 1.0)
    #: Wavelengths of the lateral wander along the path [mm].
    lateral_wander_wavelength_mm: tuple[float, float] = (50.0, 250.0)
    #: Share of a demonstrator's smoothness set by their speed rank [-] (the rest is individual): faster
    #: demonstrators move more smoothly, a robust finding of surgical motion analysis (skill ~ speed ~ few
    #: velocity peaks).
    smoothness_speed_correlation: float = 0.6
    #: RMS of the hand's wobble across the drawn line [mm] (freehand, visually guided tracing of a line on a
    #: 3-D part: ~0.2 mm for the steadiest users, ~2 mm for the least steady).  Unlike the wander (fixed to
    #: the part), it follows the hand: sideways corrective sub-movements made while the tip slides.
    hand_wobble_range_mm: tuple[float, float] = (0.2, 2.0)
    #: Band of the hand's sideways sub-movements at the trial's mean speed [Hz] (slow visuomotor corrections,
    #: ~0.3-1 Hz; they pause when the tip sticks.  Physiological tremor, 8-12 Hz and tens of um on a braced
    #: tool, is not modelled; the logger's 0.1 s averaging would attenuate it several-fold).
    hand_wobble_hz: tuple[float, float] = (0.3, 1.0)
    #: RMS of the relative fluctuation of the sliding speed [-] (sub-movements along the path; smooth users
    #: none).  Applied as a time warp, so the tip never moves backwards and a dwell stays a dwell.
    speed_wobble_range: tuple[float, float] = (0.0, 0.06)
    #: Band of the sliding-speed fluctuation [Hz] (the rate of velocity peaks of hand movements).
    speed_wobble_hz: tuple[float, float] = (0.5, 2.0)
    #: Time over which the speed wobble fades in after the slide starts and out before it ends [s].
    wobble_taper_s: float = 0.5
    #: Std across users of the constant lateral offset from the drawn line [mm].
    lateral_offset_std_mm: float = 1.5
    #: Std across users of the sideways push as a fraction of N [-] (small: fz stays minimal).
    lateral_push_ratio_std: float = 0.03
    #: Tangential push of the tilted tool when the tip sticks, as a fraction of N [-] (tan of the tilt,
    #: below the static friction coefficient so the tip does stick).
    tool_push_ratio_range: tuple[float, float] = (0.08, 0.2)
    #: Time to load the normal force at touchdown and to unload it before lift-off [s] (a quick human touch).
    load_time_range_s: tuple[float, float] = (0.15, 0.3)
    #: Mean speed on the ascent relative to the user's speed [-] (climbing is slower).
    ramp_up_speed_factor: float = 0.8
    #: Mean speed on the top relative to the user's speed [-] (care near the X).
    top_speed_factor: float = 0.9
    #: Mean speed on the descent relative to the user's speed [-].
    ramp_down_speed_factor: float = 0.9

    # ---------------------------------------------------------------- trial-to-trial variation
    #: CV of a trial's overall speed around the user's [-].
    trial_speed_cv: float = 0.06
    #: CV of each segment's speed within a trial [-].
    segment_speed_cv: float = 0.05
    #: CV of a trial's base normal force [-].
    trial_force_cv: float = 0.08
    #: CV of a trial's press force and press duration [-].
    trial_press_cv: float = 0.12
    #: Std of a trial's lateral offset around the user's [mm].
    trial_lateral_std_mm: float = 0.5
    #: Std of where along the path the press is centred relative to the X [mm].
    press_position_std_mm: float = 1.5
    #: Std of the press force's timing relative to the creep at the X [s].
    press_timing_std_s: float = 0.08

    # ---------------------------------------------------------------- off contact (approach / retreat)
    #: Hovering still before the approach [s].
    hold_before_range_s: tuple[float, float] = (0.4, 0.9)
    #: Duration of the descent onto Point 1 [s].
    approach_duration_range_s: tuple[float, float] = (0.9, 1.4)
    #: Height above Point 1 the approach starts from [mm].
    approach_height_range_mm: tuple[float, float] = (25.0, 45.0)
    #: Duration of the lift-off from Point 2 [s].
    retreat_duration_range_s: tuple[float, float] = (0.8, 1.2)
    #: Height above Point 2 the retreat ends at [mm].
    retreat_height_range_mm: tuple[float, float] = (25.0, 45.0)
    #: Hovering after the retreat before the recording stops [s].
    hold_after_range_s: tuple[float, float] = (0.3, 0.7)

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            vals = v if isinstance(v, tuple) else (v,)
            if any(isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x) for x in vals):
                raise ForceLfDError(f"simulate.{f.name} must be finite number(s), got {v!r}")
            if "_range_" in f.name:
                if len(vals) != 2 or vals[0] > vals[1] or vals[0] < 0:
                    raise ForceLfDError(f"simulate.{f.name} must be a range (lo, hi) with 0 <= lo <= hi, got {v!r}")
        expected_len = {"point1_xy_mm": 2, "tracker_tilt_deg": 2, "tracker_translation_mm": 3,
                        "force_wobble_hz": 2, "lateral_wander_wavelength_mm": 2, "hand_wobble_hz": 2,
                        "speed_wobble_hz": 2}
        for name, n in expected_len.items():
            if len(getattr(self, name)) != n:
                raise ForceLfDError(f"simulate.{name} must have {n} numbers, got {getattr(self, name)!r}")
        positive = ("sampling_rate_hz", "tracker_rate_hz", "lead_in_mm", "ramp_up_run_mm", "obstacle_height_mm",
                    "top_length_mm", "ramp_down_run_mm", "lead_out_mm", "edge_rounding_mm", "stick_speed_mm_s",
                    "wobble_taper_s")
        for name in positive:
            if getattr(self, name) <= 0:
                raise ForceLfDError(f"simulate.{name} must be positive, got {getattr(self, name)!r}")
        if self.speed_range_mm_s[0] <= 0:
            raise ForceLfDError(f"simulate.speed_range_mm_s must be positive, got {self.speed_range_mm_s!r}")
        ratio = self.tracker_rate_hz / self.sampling_rate_hz
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ForceLfDError("simulate.tracker_rate_hz must be a whole multiple of sampling_rate_hz")
        for name in ("hand_wobble_hz", "speed_wobble_hz", "force_wobble_hz"):
            lo, hi = getattr(self, name)
            if not 0 < lo <= hi:
                raise ForceLfDError(f"simulate.{name} must be a band (lo, hi) with 0 < lo <= hi")
        if not 0 <= self.smoothness_speed_correlation <= 1:
            raise ForceLfDError("simulate.smoothness_speed_correlation must be in [0, 1]")
        if self.speed_wobble_range[1] >= 0.3:
            raise ForceLfDError("simulate.speed_wobble_range must stay below 0.3 (the time warp must not reverse)")
        if self.timestamp_jitter_s * 2.5 >= 0.25 / self.sampling_rate_hz:
            raise ForceLfDError("simulate.timestamp_jitter_s is too large for the sampling rate")
        if self.creep_speed_ratio_range[1] >= 1 or self.corner_speed_ratio_range[1] > 1:
            raise ForceLfDError("simulate: creep and corner speed ratios must be below 1")

    def to_dict(self) -> dict:
        """A JSON-ready dict (tuples become lists)."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, d: Mapping) -> SimulationConfig:
        """Build from :meth:`to_dict`'s output (missing keys take their defaults; unknown keys are refused)."""
        if not isinstance(d, Mapping):
            raise ForceLfDError(f"simulate: expected an object, got {type(d).__name__}")
        known = {f.name: f for f in fields(cls)}
        unknown = sorted(set(d) - set(known))
        if unknown:
            raise ForceLfDError(f"simulate: unknown key(s) {', '.join(unknown)}")
        kwargs = {}
        for k, v in d.items():
            default = getattr(cls, k)
            kwargs[k] = tuple(v) if isinstance(default, tuple) and isinstance(v, list | tuple) else v
        return cls(**kwargs)


# ---------------------------------------------------------------------- geometry
def _softplus(x: np.ndarray, w: float) -> np.ndarray:
    return w * np.logaddexp(0.0, x / w)


def _sigmoid(x: np.ndarray, w: float) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(x / (2.0 * w)))


def _rotation(axis: str, deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    if axis == "x":
        return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


class PlatformGeometry:
    """The path on the platform and obstacle surfaces, parametrised by arc length ``s`` [mm]."""

    def __init__(self, cfg: SimulationConfig) -> None:
        psi = math.radians(cfg.path_heading_deg)
        self.d = np.array([math.cos(psi), math.sin(psi), 0.0])  # path direction in plan
        self.lat = np.array([-math.sin(psi), math.cos(psi), 0.0])  # left of travel, horizontal
        self.up = np.array([0.0, 0.0, 1.0])
        self.p1 = np.array([cfg.point1_xy_mm[0], cfg.point1_xy_mm[1], 0.0])
        self.w = cfg.edge_rounding_mm
        self.h = cfg.obstacle_height_mm
        u_b1 = cfg.lead_in_mm
        u_t1 = u_b1 + cfg.ramp_up_run_mm
        u_t2 = u_t1 + cfg.top_length_mm
        u_b2 = u_t2 + cfg.ramp_down_run_mm
        self.u_end = u_b2 + cfg.lead_out_mm
        self.u_corners = np.array([0.0, u_b1, u_t1, u_t1 + cfg.top_length_mm / 2, u_t2, u_b2, self.u_end])
        self.m_up = cfg.obstacle_height_mm / cfg.ramp_up_run_mm
        self.m_dn = cfg.obstacle_height_mm / cfg.ramp_down_run_mm
        self._u = np.linspace(0.0, self.u_end, int(self.u_end / 0.01) + 1)
        ds = np.sqrt(1.0 + self.slope(self._u) ** 2)
        self._s = np.concatenate(([0.0], np.cumsum(0.5 * (ds[1:] + ds[:-1]) * np.diff(self._u))))
        #: Arc length [mm] at Point 1, ascent foot, top edge, X, top edge, descent foot, Point 2.
        self.s_corners = np.interp(self.u_corners, self._u, self._s)
        self.length = float(self._s[-1])

    def height(self, u: np.ndarray) -> np.ndarray:
        b1, t1, _, t2, b2 = self.u_corners[1:6]
        w = self.w
        return (self.m_up * (_softplus(u - b1, w) - _softplus(u - t1, w))
                - self.m_dn * (_softplus(u - t2, w) - _softplus(u - b2, w)))

    def slope(self, u: np.ndarray) -> np.ndarray:
        b1, t1, _, t2, b2 = self.u_corners[1:6]
        w = self.w
        return (self.m_up * (_sigmoid(u - b1, w) - _sigmoid(u - t1, w))
                - self.m_dn * (_sigmoid(u - t2, w) - _sigmoid(u - b2, w)))

    def surface(self, s: np.ndarray, lateral: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Contact point, outward normal and path tangent, each shape (n, 3), at arc length ``s`` [mm]."""
        u = np.interp(s, self._s, self._u)
        hp = self.slope(u)[:, None]
        norm = np.sqrt(1.0 + hp**2)
        point = self.p1 + u[:, None] * self.d + lateral[:, None] * self.lat + self.height(u)[:, None] * self.up
        normal = (self.up - hp * self.d) / norm
        tangent = (self.d + hp * self.up) / norm
        return point, normal, tangent


def platform_frames(cfg: SimulationConfig, geo: PlatformGeometry) -> tuple[RigidTransform, RigidTransform]:
    """The calibration transforms tracker->platform and sensor->platform."""
    # OptiTrack frames are Y-up: tracker x -> platform x, tracker y -> platform z (up), tracker z -> -y.
    base = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])
    r_tp = (_rotation("z", cfg.tracker_yaw_deg) @ _rotation("x", cfg.tracker_tilt_deg[0])
            @ _rotation("y", cfg.tracker_tilt_deg[1]) @ base)
    a = math.radians(cfg.sensor_roll_deg)
    x_s = math.cos(a) * geo.d + math.sin(a) * geo.up
    y_s = math.sin(a) * geo.d - math.cos(a) * geo.up
    r_sp = np.column_stack([x_s, y_s, geo.lat])
    o_s = (geo.p1 + cfg.sensor_along_path_mm * geo.d - cfg.sensor_lateral_offset_mm * geo.lat
           - cfg.sensor_depth_mm * geo.up)
    # Rounded to 10 decimals for a readable metadata.json; still orthonormal to ~1e-10.
    return (RigidTransform(np.round(r_tp, 10), np.round(np.asarray(cfg.tracker_translation_mm, float), 6)),
            RigidTransform(np.round(r_sp, 10), np.round(o_s, 6)))


# ---------------------------------------------------------------------- scenarios
def _scenario_error(name: str, message: str) -> ForceLfDError:
    return ForceLfDError(f"simulate: scenario {name!r}: {message}")


@dataclass(frozen=True)
class _ScenarioBase:
    """Shared validation and JSON round trip of the scenario dataclasses (see the module docstring)."""

    #: The scenario's name (``--scenario``); not a field, so not an argument.
    name: ClassVar[str] = ""

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            vals = v if isinstance(v, tuple) else (v,)
            if any(isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x) for x in vals):
                raise _scenario_error(self.name, f"{f.name} must be finite number(s), got {v!r}")
            if "_range" in f.name:
                if len(vals) != 2 or not 0 <= vals[0] <= vals[1]:
                    raise _scenario_error(self.name, f"{f.name} must be a range (lo, hi) with 0 <= lo <= hi, "
                                                     f"got {v!r}")
            elif v < 0:
                raise _scenario_error(self.name, f"{f.name} must be >= 0, got {v!r}")
        self._check()

    def _check(self) -> None:
        """Scenario-specific constraints (raise :class:`ForceLfDError`)."""

    def to_dict(self) -> dict:
        """A JSON-ready dict: ``{"name": ..., <field>: <value>, ...}`` (tuples become lists)."""
        return {"name": self.name, **{k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}}

    @classmethod
    def from_dict(cls, d: Mapping) -> Scenario:
        """Build from :meth:`to_dict`'s output (missing keys take their defaults; unknown keys are refused)."""
        if not isinstance(d, Mapping):
            raise _scenario_error(cls.name, f"expected an object, got {type(d).__name__}")
        if d.get("name", cls.name) != cls.name:
            raise _scenario_error(cls.name, f"the dict is for scenario {d.get('name')!r}")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - known - {"name"})
        if unknown:
            raise _scenario_error(cls.name, f"unknown key(s) {', '.join(map(str, unknown))}; "
                                            f"known: {', '.join(sorted(known)) or 'none'}")
        kwargs = {}
        for k, v in d.items():
            if k == "name":
                continue
            kwargs[k] = tuple(v) if isinstance(getattr(cls, k), tuple) and isinstance(v, list | tuple) else v
        return cls(**kwargs)

    def _draw_trial(self, rng: np.random.Generator, preferred_side: int) -> dict:
        """The scenario's per-trial random parameters, for :func:`_simulate_trial` (empty: the paper's trial)."""
        return {}


@dataclass(frozen=True)
class PaperScenario(_ScenarioBase):
    """The paper's experiment as the module docstring describes it (the committed ``data/raw``); no parameters."""

    name: ClassVar[str] = "paper"


@dataclass(frozen=True)
class TimingScenario(_ScenarioBase):
    """Strong timing variability on the paper's geometry and route (see the module docstring).

    All durations in s, lengths in mm, ratios and CVs dimensionless.
    """

    name: ClassVar[str] = "timing"

    #: Log-sd of each trial's speed factor per moving segment of the slide and of the approach and retreat
    #: durations [-] (log-normal, clipped at 2.5 sigma: factors 0.54-1.87 at 0.25; CV of the factor ~0.25).
    segment_speed_cv: float = 0.25
    #: Number of hesitations per trial, uniform integer, both ends included [-].
    hesitation_count_range: tuple[int, int] = (0, 2)
    #: Duration of a hesitation's near-stop [s].
    hesitation_duration_range_s: tuple[float, float] = (0.1, 0.4)
    #: Speed during a hesitation as a fraction of the trial's sliding speed [-] (0 = a full stop).
    hesitation_speed_ratio_range: tuple[float, float] = (0.0, 0.1)
    #: Smallest distance along the path from a hesitation to a corner, the press creep or another one [mm].
    hesitation_margin_mm: float = 8.0
    #: Duration of the press force bump at the X, uniform per trial [s] (replaces the user's press duration).
    press_duration_range_s: tuple[float, float] = (0.8, 3.0)
    #: Longest creep at the X [mm]: 70 % of the press is spent creeping, at the user's creep speed but covering
    #: at most this (a long press creeps more slowly), so that the creep stays on the 50 mm top.
    max_creep_length_mm: float = 20.0

    def _check(self) -> None:
        lo, hi = self.hesitation_count_range
        if not (float(lo).is_integer() and float(hi).is_integer()) or hi > 10:
            raise _scenario_error(self.name, f"hesitation_count_range must be whole numbers 0..10, got "
                                             f"{self.hesitation_count_range!r}")
        if self.hesitation_speed_ratio_range[1] >= 1:
            raise _scenario_error(self.name, "hesitation_speed_ratio_range must stay below 1 (a near-stop)")
        if self.segment_speed_cv > 0.5:
            raise _scenario_error(self.name, f"segment_speed_cv must be at most 0.5, got {self.segment_speed_cv!r}")
        if self.press_duration_range_s[0] <= 0 or self.max_creep_length_mm <= 0 or self.hesitation_margin_mm <= 0:
            raise _scenario_error(self.name, "press_duration_range_s, max_creep_length_mm and hesitation_margin_mm "
                                             "must be positive")

    def _draw_trial(self, rng: np.random.Generator, preferred_side: int) -> dict:
        factors = np.exp(np.clip(rng.normal(0.0, 1.0, 8), -2.5, 2.5) * self.segment_speed_cv)
        d_press = _uniform(rng, self.press_duration_range_s)
        lo, hi = self.hesitation_count_range
        n_hes = int(rng.integers(int(lo), int(hi) + 1))
        hes = [(float(rng.uniform()), _uniform(rng, self.hesitation_duration_range_s),
                _uniform(rng, self.hesitation_speed_ratio_range)) for _ in range(n_hes)]
        return {"segment_speed_factors": factors[:6], "approach_speed_factor": float(factors[6]),
                "retreat_speed_factor": float(factors[7]), "press_duration_s": d_press, "hesitations": hes,
                "hesitation_margin_mm": self.hesitation_margin_mm, "max_creep_length_mm": self.max_creep_length_mm}


@dataclass(frozen=True)
class TwoRoutesScenario(_ScenarioBase):
    """Two crossing lanes over the obstacle, a left and a right route (see the module docstring).

    Lengths in mm, probabilities dimensionless.  "Left" is left of the direction of travel (platform frame).
    """

    name: ClassVar[str] = "two-routes"

    #: Distance of each lane (and its X mark) from the straight line Point 1 -> Point 2 [mm].
    lane_offset_mm: float = 20.0
    #: Probability that a trial takes the lane its user does not prefer [-].
    switch_probability: float = 0.2
    #: Mean lateral lean of the touchdown point towards the lane about to be taken [mm].
    start_lean_mm: float = 4.0
    #: Trial-to-trial std of that lean [mm] (normal, clipped at 2 sigma).
    start_lean_std_mm: float = 4.0

    def _check(self) -> None:
        if not 0 <= self.switch_probability <= 1:
            raise _scenario_error(self.name, f"switch_probability must be in [0, 1], got {self.switch_probability!r}")
        if not 0 < self.lane_offset_mm <= 60:
            raise _scenario_error(self.name, f"lane_offset_mm must be in (0, 60], got {self.lane_offset_mm!r}")
        if abs(self.start_lean_mm) + 2 * self.start_lean_std_mm > self.lane_offset_mm:
            raise _scenario_error(self.name, "start_lean_mm + 2 start_lean_std_mm must not exceed lane_offset_mm")

    def _draw_trial(self, rng: np.random.Generator, preferred_side: int) -> dict:
        switched = bool(rng.uniform() < self.switch_probability)
        side = -preferred_side if switched else preferred_side
        lean = side * (self.start_lean_mm + float(_clipped_normal(rng, self.start_lean_std_mm)))
        return {"route_side": side, "route_switched": switched, "start_lean_mm": lean,
                "lane_offset_mm": side * self.lane_offset_mm}


@dataclass(frozen=True)
class IndependentRoutesScenario(TwoRoutesScenario):
    """The two lanes of ``two-routes`` with a route that cannot be guessed (see the module docstring).

    Each trial's lane is a fair coin, independent of the user and of the start: ``switch_probability`` is 0.5
    (a coin flip against the user's preference is a fair coin) and the touchdown does not lean towards the lane
    (``start_lean_mm`` = ``start_lean_std_mm`` = 0).  Only ``lane_offset_mm`` may be changed.
    """

    name: ClassVar[str] = "independent-routes"

    switch_probability: float = 0.5
    start_lean_mm: float = 0.0
    start_lean_std_mm: float = 0.0

    def _check(self) -> None:
        super()._check()
        if (self.switch_probability, self.start_lean_mm, self.start_lean_std_mm) != (0.5, 0.0, 0.0):
            raise _scenario_error(self.name, "the route must be independent of the user and of the start: "
                                             "switch_probability 0.5 and start_lean_mm = start_lean_std_mm = 0 "
                                             "(use scenario 'two-routes' for other values)")


@dataclass(frozen=True)
class DwellScenario(TimingScenario):
    """Long hesitations and a long press on the paper's route: strongly non-linear timing (module docstring).

    The ``timing`` scenario's model with longer, more frequent near-stops and longer presses.  Durations in s,
    lengths in mm, ratios and CVs dimensionless.
    """

    name: ClassVar[str] = "dwell"

    segment_speed_cv: float = 0.3
    hesitation_count_range: tuple[int, int] = (1, 3)
    hesitation_duration_range_s: tuple[float, float] = (0.5, 1.5)
    hesitation_speed_ratio_range: tuple[float, float] = (0.0, 0.05)
    press_duration_range_s: tuple[float, float] = (2.0, 5.0)


#: A scenario's parameters.
Scenario = PaperScenario | TimingScenario | TwoRoutesScenario | IndependentRoutesScenario | DwellScenario

def _scenario_summary(scen: Scenario) -> str:
    """One sentence for the dataset's description (metadata.json); the details are in the module docstring."""
    where = ("parameters under simulation.scenario, each trial's draws under simulation.ground_truth; see the "
             "docstring of forcelfd.simulate")
    if isinstance(scen, DwellScenario):
        (c0, c1), (h0, h1), (p0, p1) = (scen.hesitation_count_range, scen.hesitation_duration_range_s,
                                        scen.press_duration_range_s)
        return (f"dwells on the paper's route -- {c0:g}-{c1:g} near-stops of {h0:g}-{h1:g} s per trial, presses "
                f"of {p0:g}-{p1:g} s and a per-trial speed factor for each segment (log-sd "
                f"{scen.segment_speed_cv:g}): strongly non-linear timing ({where}).")
    if isinstance(scen, IndependentRoutesScenario):
        return (f"routes that cannot be guessed -- each trial crosses the obstacle in a lane "
                f"{scen.lane_offset_mm:g} mm left or right of the straight line, chosen by a fair coin independent "
                f"of the user and of the start (no lean at the touchdown), and presses at that lane's X; the top "
                f"between the lanes is blocked by a divider ridge ({where}).")
    if isinstance(scen, TimingScenario):
        (c0, c1), (h0, h1), (p0, p1) = (scen.hesitation_count_range, scen.hesitation_duration_range_s,
                                        scen.press_duration_range_s)
        return (f"strong timing variability on the paper's route -- a per-trial speed factor for each segment "
                f"(log-sd {scen.segment_speed_cv:g}), {c0:g}-{c1:g} hesitations of {h0:g}-{h1:g} s per trial, "
                f"presses of {p0:g}-{p1:g} s ({where}).")
    if isinstance(scen, TwoRoutesScenario):
        return (f"multi-modal demonstrations -- each trial crosses the obstacle in a lane {scen.lane_offset_mm:g} mm "
                f"left or right of the straight line and presses at that lane's X; each user prefers one lane "
                f"(half the users each) and takes the other with probability {scen.switch_probability:g}; the "
                f"touchdown leans {scen.start_lean_mm:g} mm (sd {scen.start_lean_std_mm:g}) towards the lane "
                f"taken ({where}).")
    return ""

_SCENARIO_CLASSES: dict[str, type[_ScenarioBase]] = {c.name: c for c in (
    PaperScenario, TimingScenario, TwoRoutesScenario, IndependentRoutesScenario, DwellScenario)}
#: The scenario names, the default first.
SCENARIOS: tuple[str, ...] = tuple(_SCENARIO_CLASSES)


def get_scenario(scenario: str | Scenario | Mapping = "paper") -> Scenario:
    """Resolve a scenario: a name from :data:`SCENARIOS` (default parameters), an instance, or a ``to_dict`` dict.

    Raises
    ------
    ForceLfDError
        For an unknown name (the message lists the valid ones) or bad parameters.
    """
    if isinstance(scenario, _ScenarioBase):
        return scenario  # type: ignore[return-value]
    if isinstance(scenario, Mapping):
        name = scenario.get("name")
        if name not in _SCENARIO_CLASSES:
            raise ForceLfDError(f"simulate: unknown scenario {name!r}; valid: {', '.join(SCENARIOS)}")
        return _SCENARIO_CLASSES[name].from_dict(scenario)  # type: ignore[return-value]
    if isinstance(scenario, str) and scenario in _SCENARIO_CLASSES:
        return _SCENARIO_CLASSES[scenario]()  # type: ignore[return-value]
    raise ForceLfDError(f"simulate: unknown scenario {scenario!r}; valid: {', '.join(SCENARIOS)}")


def _route_preferences(rng: np.random.Generator, n_users: int) -> np.ndarray:
    """Each user's preferred lane, +1 left / -1 right: ``n_users // 2`` each, an odd user out by a coin flip."""
    half = n_users // 2
    sides = np.empty(n_users, dtype=int)
    order = rng.permutation(n_users)
    sides[order[:half]] = 1
    sides[order[half:2 * half]] = -1
    if n_users % 2:
        sides[order[-1]] = 1 if rng.uniform() < 0.5 else -1
    return sides


def _route_lateral(geo: PlatformGeometry, s: np.ndarray, lean: float, lane: float) -> np.ndarray:
    """Lateral offset [mm] of the two-routes path at arc length ``s`` [mm]: ``lean`` at Point 1, ``lane`` over the
    whole top (minimum-jerk over the lead-in and ascent), back to 0 at Point 2 (over the descent and lead-out)."""
    u = np.interp(s, geo._s, geo._u)
    u_in, u_out = geo.u_corners[2], geo.u_corners[4]
    return (lean + (lane - lean) * _min_jerk(u / u_in)
            - lane * _min_jerk((u - u_out) / (geo.u_end - u_out)))


def _insert_hesitations(knots_s: np.ndarray, knots_v: np.ndarray, durations: np.ndarray, i_creep: int,
                        draws: list[tuple[float, float, float]], margin: float, speed: float
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int, list[tuple[float, float, float, int]]]:
    """Insert near-stops into the progress knots.

    Each draw ``(q, duration [s], speed ratio)`` places a hesitation at quantile ``q`` of the still eligible arc
    length: the moving segments (all but ``i_creep``) shrunk by ``margin`` [mm] at both ends, minus ``margin``
    around the hesitations already placed.  A hesitation is a constant-speed stretch (``ratio * speed`` mm/s for
    ``duration``) between two new knots; the rest of its segment keeps the segment's mean pace.

    Returns
    -------
    knots_s, knots_v, durations, i_creep
        The new knots (the creep's index shifted), as :func:`_quintic_spline` and the caller expect.
    placed : list of (s [mm], duration [s], speed [mm/s], knot index)
        The hesitations placed, in order along the path (fewer than drawn if no eligible length is left); the
        near-stop runs from knot ``index`` to ``index + 1``.
    """
    free = [(float(knots_s[i]) + margin, float(knots_s[i + 1]) - margin)
            for i in range(durations.size) if i != i_creep]
    free = [(a, b) for a, b in free if b > a]
    placed = []
    for q, d_h, ratio in draws:
        total = sum(b - a for a, b in free)
        if total <= 0:
            break
        target, pos = q * total, free[-1][1]
        for a, b in free:
            if target <= b - a:
                pos = a + target
                break
            target -= b - a
        placed.append((pos, d_h, ratio * speed))
        free = [(a2, b2) for a, b in free
                for a2, b2 in ((a, min(b, pos - margin)), (max(a, pos + margin), b)) if b2 > a2]
    placed.sort()
    s_out, v_out, d_out = [float(knots_s[0])], [float(knots_v[0])], []
    new_creep, indexed = i_creep, []
    for i in range(durations.size):
        s0, s1 = float(knots_s[i]), float(knots_s[i + 1])
        inside = [h for h in placed if s0 < h[0] < s1]
        if i == i_creep:
            new_creep = len(d_out)
        pace = durations[i] / (s1 - s0) if inside else 0.0  # s/mm, the segment's mean
        cur = s0
        for s_h, d_h, v_h in inside:
            a, b = s_h - 0.5 * v_h * d_h, s_h + 0.5 * v_h * d_h
            indexed.append((s_h, d_h, v_h, len(s_out)))
            s_out += [a, b]
            v_out += [v_h, v_h]
            d_out += [(a - cur) * pace, d_h]
            cur = b
        s_out.append(s1)
        v_out.append(float(knots_v[i + 1]))
        d_out.append((s1 - cur) * pace if inside else float(durations[i]))
    return np.array(s_out), np.array(v_out), np.array(d_out), new_creep, indexed


# ---------------------------------------------------------------------- motion primitives
def _min_jerk(tau: np.ndarray) -> np.ndarray:
    """Rest-to-rest minimum-jerk profile, 0 -> 1, of a phase ``tau`` (clipped to [0, 1])."""
    x = np.clip(tau, 0.0, 1.0)
    return x**3 * (10.0 - 15.0 * x + 6.0 * x**2)


def _quintic_spline(t: np.ndarray, knots_t: np.ndarray, knots_s: np.ndarray, knots_v: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Piecewise quintic Hermite with zero acceleration at the knots: position and velocity at ``t``.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Times [s]; before the first knot the first position holds, after the last the last.
    knots_t, knots_s, knots_v : ndarray, shape (m,)
        Knot times [s], positions [mm] and velocities [mm/s].
    """
    seg = np.clip(np.searchsorted(knots_t, t, side="right") - 1, 0, knots_t.size - 2)
    h = np.diff(knots_t)[seg]
    x = np.clip((t - knots_t[seg]) / h, 0.0, 1.0)
    s0, s1, v0, v1 = knots_s[seg], knots_s[seg + 1], knots_v[seg], knots_v[seg + 1]
    h1 = x**3 * (10.0 - 15.0 * x + 6.0 * x**2)
    h2 = x - 6.0 * x**3 + 8.0 * x**4 - 3.0 * x**5
    h3 = -4.0 * x**3 + 7.0 * x**4 - 3.0 * x**5
    d1 = 30.0 * x**2 * (1.0 - x) ** 2
    d2 = 1.0 - 18.0 * x**2 + 32.0 * x**3 - 15.0 * x**4
    d3 = -12.0 * x**2 + 28.0 * x**3 - 15.0 * x**4
    pos = s0 + (s1 - s0) * h1 + h * (v0 * h2 + v1 * h3)
    vel = (s1 - s0) / h * d1 + v0 * d2 + v1 * d3
    return pos, vel


def _clipped_normal(rng: np.random.Generator, std: float, size: int | None = None) -> np.ndarray | float:
    """Normal(0, std) clipped at +-2 std (a bounded trial-to-trial variation)."""
    return np.clip(rng.normal(0.0, 1.0, size), -2.0, 2.0) * std


def _uniform(rng: np.random.Generator, lo_hi: tuple[float, float]) -> float:
    return float(rng.uniform(lo_hi[0], lo_hi[1]))


#: Sinusoids in a band-limited wobble (random frequencies in the band, random phases).
_BAND_TERMS = 4


def _band_draw(rng: np.random.Generator, band: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (log-uniform in ``band`` [Hz]) and phases of a band-limited wobble."""
    f = np.exp(rng.uniform(math.log(band[0]), math.log(band[1]), _BAND_TERMS))
    return f, rng.uniform(0.0, 2 * np.pi, _BAND_TERMS)


def _band(t: np.ndarray, f: np.ndarray, phase: np.ndarray, integrated: bool = False) -> np.ndarray:
    """A unit-RMS band-limited wobble at times ``t`` [s]; ``integrated``: its integral [s], whose derivative
    is the unit-RMS wobble."""
    arg = 2 * np.pi * f * t[:, None] + phase
    terms = -np.cos(arg) / (2 * np.pi * f) if integrated else np.sin(arg)
    return math.sqrt(2.0 / f.size) * terms.sum(axis=1)


def _taper(t: np.ndarray, t0: float, t1: float, ramp: float) -> np.ndarray:
    """0 outside [t0, t1], 1 inside except for minimum-jerk ramps of ``ramp`` seconds at both ends."""
    return np.minimum(_min_jerk((t - t0) / ramp), _min_jerk((t1 - t) / ramp))


def _press_bump(phase: np.ndarray) -> np.ndarray:
    """Raised-cosine bump, 1 at ``phase = 0`` and 0 for ``|phase| >= 0.5`` (phase in press durations)."""
    return np.where(np.abs(phase) < 0.5, np.cos(np.pi * phase) ** 2, 0.0)


def _block_mean(x: np.ndarray, r: int) -> np.ndarray:
    """Mean of consecutive blocks of ``r`` rows: (n * r, ...) -> (n, ...)."""
    return x.reshape(x.shape[0] // r, r, *x.shape[1:]).mean(axis=1)


# ---------------------------------------------------------------------- styles and trials
def _user_style(cfg: SimulationConfig, rng: np.random.Generator, stratum: int, n_users: int) -> dict:
    """A demonstrator's style; the speed is stratified over users (``stratum`` in 0..n_users-1)."""
    lo, hi = cfg.speed_range_mm_s
    q = (stratum + rng.uniform()) / n_users
    pace = 1.0 / hi + q * (1.0 / lo - 1.0 / hi)  # s/mm, uniform across users
    rho = cfg.smoothness_speed_correlation
    smooth = rho * (1.0 - q) + (1.0 - rho) * float(rng.uniform())  # 1 = smoothest; q = 0 is the fastest
    kc, wob, wan = cfg.corner_speed_ratio_range, cfg.force_wobble_range, cfg.lateral_wander_range_mm
    hw, sw = cfg.hand_wobble_range_mm, cfg.speed_wobble_range
    return {
        "speed_mm_s": 1.0 / pace,
        "smoothness": smooth,
        "corner_speed_ratio": kc[0] + smooth * (kc[1] - kc[0]),
        "force_wobble": wob[1] - smooth * (wob[1] - wob[0]),
        "lateral_wander_mm": wan[1] - smooth * (wan[1] - wan[0]),
        "hand_wobble_mm": hw[1] - smooth * (hw[1] - hw[0]),
        "speed_wobble": sw[1] - smooth * (sw[1] - sw[0]),
        "normal_force_n": _uniform(rng, cfg.normal_force_range_n),
        "press_force_n": _uniform(rng, cfg.press_force_range_n),
        "press_duration_s": _uniform(rng, cfg.press_duration_range_s),
        "creep_speed_ratio": _uniform(rng, cfg.creep_speed_ratio_range),
        "tool_push_ratio": _uniform(rng, cfg.tool_push_ratio_range),
        "lateral_offset_mm": float(_clipped_normal(rng, cfg.lateral_offset_std_mm)),
        "lateral_push_ratio": float(_clipped_normal(rng, cfg.lateral_push_ratio_std)),
    }


def _simulate_trial(cfg: SimulationConfig, geo: PlatformGeometry, t2p: RigidTransform, s2p: RigidTransform,
                    style: Mapping[str, float], rng: np.random.Generator, scen: Mapping | None = None
                    ) -> tuple[np.ndarray, np.ndarray, dict]:
    """One trial: timestamps (n,), the 12 recorded columns (n, 12) and its ground truth.

    ``scen`` holds a scenario's per-trial parameters (``Scenario._draw_trial``, from its own stream); empty or
    None: the paper's trial, bit for bit.
    """
    # ---- the trial's parameters (the order of draws is part of the seed contract: do not reorder)
    speed = style["speed_mm_s"] * math.exp(_clipped_normal(rng, cfg.trial_speed_cv))
    seg_jitter = np.exp(_clipped_normal(rng, cfg.segment_speed_cv, 6))
    n0 = style["normal_force_n"] * math.exp(_clipped_normal(rng, cfg.trial_force_cv))
    dn = style["press_force_n"] * math.exp(_clipped_normal(rng, cfg.trial_press_cv))
    d_press = style["press_duration_s"] * math.exp(_clipped_normal(rng, cfg.trial_press_cv))
    lat0 = style["lateral_offset_mm"] + float(_clipped_normal(rng, cfg.trial_lateral_std_mm))
    e_x = float(_clipped_normal(rng, cfg.press_position_std_mm))
    e_tp = float(_clipped_normal(rng, cfg.press_timing_std_s))
    wob_f = rng.uniform(*cfg.force_wobble_hz, 3)
    wob_ph = rng.uniform(0.0, 2 * np.pi, 3)
    wan_l = rng.uniform(*cfg.lateral_wander_wavelength_mm, 3)
    wan_ph = rng.uniform(0.0, 2 * np.pi, 3)
    t_load = _uniform(rng, cfg.load_time_range_s)
    t_unload = _uniform(rng, cfg.load_time_range_s)
    t_hold0 = _uniform(rng, cfg.hold_before_range_s)
    t_app = _uniform(rng, cfg.approach_duration_range_s)
    h_app = _uniform(rng, cfg.approach_height_range_mm)
    off_app = rng.uniform(-5.0, 5.0, 2) + np.array([-8.0, 0.0])  # along (behind Point 1), lateral [mm]
    t_ret = _uniform(rng, cfg.retreat_duration_range_s)
    h_ret = _uniform(rng, cfg.retreat_height_range_mm)
    off_ret = rng.uniform(-5.0, 5.0, 2) + np.array([8.0, 0.0])
    t_hold1 = _uniform(rng, cfg.hold_after_range_s)
    f_bias = rng.normal(0.0, cfg.force_bias_n, 3)
    f_bias *= min(1.0, cfg.force_bias_max_n / max(float(np.linalg.norm(f_bias)), 1e-12))
    t_bias = rng.normal(0.0, cfg.torque_bias_nm, 3)
    # drawn after the others so that the timing above (and the contact lengths) does not depend on them
    hw_f, hw_ph = _band_draw(rng, cfg.hand_wobble_hz)
    sw_f, sw_ph = _band_draw(rng, cfg.speed_wobble_hz)
    # ---- a scenario's changes: its draws replace some of the above (which are still drawn: the seed contract)
    scen = scen or {}
    timing = "segment_speed_factors" in scen
    if timing:
        seg_jitter = np.asarray(scen["segment_speed_factors"], dtype=float)
        t_app = t_app / scen["approach_speed_factor"]
        t_ret = t_ret / scen["retreat_speed_factor"]
        d_press = float(scen["press_duration_s"])
    route = "route_side" in scen

    # ---- progress along the path: quintic segments between the corners, a creep at the X
    s_c = geo.s_corners
    v_x = style["creep_speed_ratio"] * speed
    d_creep = cfg.creep_duration_fraction * d_press
    if timing:
        v_x = min(v_x, scen["max_creep_length_mm"] / d_creep)
    s_x = s_c[3] + e_x
    half = 0.5 * v_x * d_creep
    knots_s = np.array([s_c[0], s_c[1], s_c[2], s_x - half, s_x + half, s_c[4], s_c[5], s_c[6]])
    factors = np.array([1.0, cfg.ramp_up_speed_factor, cfg.top_speed_factor, cfg.top_speed_factor,
                        cfg.ramp_down_speed_factor, 1.0])
    mean_v = speed * factors * seg_jitter  # the six moving segments (the creep is separate)
    lengths = np.diff(knots_s)
    moving = np.array([0, 1, 2, 4, 5, 6])
    durations = np.empty(7)
    durations[moving] = lengths[moving] / mean_v
    durations[3] = d_creep
    kc = style["corner_speed_ratio"]
    corner_v = kc * 0.5 * (mean_v[[0, 1, 3, 4]] + mean_v[[1, 2, 4, 5]])  # the adjacent segments' mean speeds
    knots_v = np.array([0.0, corner_v[0], corner_v[1], v_x, v_x, corner_v[2], corner_v[3], 0.0])
    i_creep, hesitations = 3, []
    if timing and scen["hesitations"]:
        knots_s, knots_v, durations, i_creep, hesitations = _insert_hesitations(
            knots_s, knots_v, durations, i_creep, scen["hesitations"], scen["hesitation_margin_mm"], speed)
    t_c0 = t_hold0 + t_app  # touchdown
    t_s0 = t_c0 + t_load  # sliding starts
    knots_t = t_s0 + np.concatenate(([0.0], np.cumsum(durations)))
    t_s1 = float(knots_t[-1])  # at Point 2
    t_c1 = t_s1 + t_unload  # lift-off
    t_press = 0.5 * (knots_t[i_creep] + knots_t[i_creep + 1]) + e_tp
    t_end = t_c1 + t_ret + t_hold1

    # ---- time bases: logged samples (nominal k / rate; the logger stamps them with jitter) and tracker frames
    fs = cfg.sampling_rate_hz
    n = int(math.floor(t_end * fs)) + 1
    t_nom = np.arange(n) / fs
    jitter = np.clip(rng.normal(0.0, cfg.timestamp_jitter_s, n), -2.5 * cfg.timestamp_jitter_s,
                     2.5 * cfg.timestamp_jitter_s)
    t = t_nom + jitter - jitter[0]
    r = int(round(cfg.tracker_rate_hz / fs))  # tracker frames per logged sample
    t_frames = (np.arange(n * r) + 0.5) / cfg.tracker_rate_hz - 0.5 / fs  # sample k averages frames k*r..k*r+r-1

    # ---- the demonstrator's motion, a function of time: contact point, tip, normal force, platform force
    wan_a = style["lateral_wander_mm"] / 3.0
    taper_s = min(cfg.wobble_taper_s, 0.25 * (t_s1 - t_s0))

    def contact_point(tt: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # speed wobble as a time warp tau(t) = t + w(t) delta(t), |d tau/dt - 1| <~ 2.5 x its RMS < 1
        warp = _taper(tt, t_s0, t_s1, taper_s) * style["speed_wobble"] * _band(tt - t_s0, sw_f, sw_ph, True)
        s_t = _quintic_spline(np.maximum.accumulate(tt + warp), knots_t, knots_s, knots_v)[0]  # (tt sorted)
        arg = 2 * np.pi * s_t[:, None] / wan_l + wan_ph
        # the hand's sideways sub-movements run on "travel time" (distance / the trial's speed): at the trial's
        # speed they have the frequencies of hand_wobble_hz; while the tip sticks (touchdown, a stop at the X,
        # lift-off) static friction holds it sideways too, so it does not move then
        lat = (lat0 + wan_a * np.sin(arg).sum(axis=1)
               + style["hand_wobble_mm"] * _band((s_t - s_c[0]) / speed, hw_f, hw_ph))
        if route:  # two-routes: into the lane over the lead-in and ascent, back to the line after the top
            lat = lat + _route_lateral(geo, s_t, scen["start_lean_mm"], scen["lane_offset_mm"])
        return (*geo.surface(s_t, lat)[:2], s_t)

    def dynamics(tt: np.ndarray) -> dict[str, np.ndarray]:
        p_c, normal, s_t = contact_point(tt)
        h = 1e-3  # [s] central difference for the slip velocity
        vel = (contact_point(tt + h)[0] - contact_point(tt - h)[0]) / (2 * h)
        envelope = np.minimum(_min_jerk((tt - t_c0) / t_load), _min_jerk((t_c1 - tt) / t_unload))
        wobble = np.sin(2 * np.pi * tt[:, None] * wob_f + wob_ph).sum(axis=1) / 3.0
        n_force = envelope * (n0 * (1.0 + style["force_wobble"] * wobble) + dn * _press_bump((tt - t_press) / d_press))
        # tangential force: Coulomb friction along the slip, the tool's push when sticking, a sideways push
        slip = np.linalg.norm(vel, axis=1)
        slip_dir = vel / np.maximum(slip, 1e-9)[:, None]
        sliding = np.tanh(slip / cfg.stick_speed_mm_s)[:, None]
        tangent = np.cross(geo.lat, normal)  # along the path, in the surface
        tangential = (cfg.friction_coefficient * sliding * slip_dir
                      + style["tool_push_ratio"] * (1.0 - sliding) * tangent
                      + style["lateral_push_ratio"] * geo.lat)
        # tip: on the surface, pushed in by the compliance; off contact, min-jerk approach / retreat
        tip = p_c - cfg.contact_compliance_mm_per_n * n_force[:, None] * normal
        approach = p_start + _min_jerk((tt - t_hold0) / t_app)[:, None] * (p_touch - p_start)
        retreat = p_lift + _min_jerk((tt - t_c1) / t_ret)[:, None] * (p_end - p_lift)
        tip = np.where((tt <= t_c0)[:, None], approach, np.where((tt >= t_c1)[:, None], retreat, tip))
        return {"p_c": p_c, "s": s_t, "tip": tip, "n_force": n_force, "wobble": wobble,
                "force_p": n_force[:, None] * (tangential - normal)}  # on the platform, platform frame [N]

    p_touch = contact_point(np.array([t_c0]))[0][0]  # N = 0 at touchdown: no indentation
    p_lift = contact_point(np.array([t_c1]))[0][0]
    p_start = p_touch + h_app * geo.up + off_app[0] * geo.d + off_app[1] * geo.lat
    p_end = p_lift + h_ret * geo.up + off_ret[0] * geo.d + off_ret[1] * geo.lat

    # ---- the instruments
    r_s, r_t = s2p.rotation, t2p.rotation
    # F/T sensor: the logger reads its latest sample at each logging instant
    dyn = dynamics(t_nom)
    force_s = dyn["force_p"] @ r_s  # platform -> sensor axes
    arm_s = (dyn["p_c"] - s2p.translation_mm) @ r_s / 1000.0  # lever arm [m]
    torque_s = np.cross(arm_s, force_s)
    # tracker: per-frame noise; its software differentiates at the frame rate; the logger averages the frames
    tip_frames = dynamics(t_frames)["tip"]
    pos_frames = (tip_frames - t2p.translation_mm) @ r_t
    meas_frames = pos_frames + rng.normal(0.0, cfg.tracker_noise_mm, pos_frames.shape)
    pos_tr = _block_mean(meas_frames, r)
    vel_tr = _block_mean(np.gradient(meas_frames, t_frames, axis=0), r)
    f_meas = force_s + f_bias + rng.normal(0.0, cfg.force_noise_n, force_s.shape)
    t_meas = torque_s + t_bias + rng.normal(0.0, cfg.torque_noise_nm, torque_s.shape)
    tip = _block_mean(tip_frames, r)
    p_c, s, n_force, wobble = dyn["p_c"], dyn["s"], dyn["n_force"], dyn["wobble"]
    values = np.hstack([pos_tr, vel_tr, f_meas, t_meas])

    start = int(np.searchsorted(t_nom, t_c0, side="right"))
    stop = int(np.searchsorted(t_nom, t_c1, side="left"))
    i_press = int(np.argmin(np.abs(t_nom - t_press)))
    truth = {
        "contact_start": start,
        "contact_stop": stop,
        "n_contact": stop - start,
        "touchdown_s": t_c0,
        "slide_start_s": t_s0,
        "slide_end_s": t_s1,
        "liftoff_s": t_c1,
        "press_time_s": t_press,
        "press_index": i_press,
        "press_duration_s": d_press,
        "press_peak_normal_force_n": float(n0 * (1.0 + style["force_wobble"] * np.interp(t_press, t_nom, wobble))
                                           + dn),
        "base_normal_force_n": n0,
        "press_extra_force_n": dn,
        "mean_speed_mm_s": geo.length / (t_s1 - t_s0),
        "lateral_offset_mm": lat0,
        "press_position_error_mm": e_x,
        "force_bias_n": f_bias.tolist(),
        "torque_bias_nm": t_bias.tolist(),
        "max_indentation_mm": float(cfg.contact_compliance_mm_per_n * n_force.max()),
    }
    if timing or route:  # scenario ground truth (the paper's keys above are unchanged)
        # times [s] at Point 1, the ascent's foot, the top edge, the creep's start and end, the top edge, the
        # descent's foot and Point 2 (hesitation knots left out)
        # (each is a knot, so the interpolation is exact; the creep by index, as it may be a full stop)
        corners = [float(np.interp(x, knots_s, knots_t)) for x in s_c[[0, 1, 2, 4, 5, 6]]]
        truth["corner_times_s"] = [*corners[:3], float(knots_t[i_creep]), float(knots_t[i_creep + 1]), *corners[3:]]
    if timing:
        truth.update({
            "segment_speed_factors": [float(x) for x in seg_jitter],
            "approach_speed_factor": float(scen["approach_speed_factor"]),
            "retreat_speed_factor": float(scen["retreat_speed_factor"]),
            "creep_speed_mm_s": float(v_x),
            "n_hesitations": len(hesitations),
            "hesitation_path_s_mm": [h[0] for h in hesitations],
            "hesitation_start_times_s": [float(knots_t[h[3]]) for h in hesitations],
            "hesitation_durations_s": [h[1] for h in hesitations],
            "hesitation_speeds_mm_s": [h[2] for h in hesitations],
        })
    if route:
        truth.update({
            "route": "left" if scen["route_side"] > 0 else "right",
            "route_switched": bool(scen["route_switched"]),
            "lane_offset_mm": float(scen["lane_offset_mm"]),
            "start_lean_mm": float(scen["start_lean_mm"]),
        })
    signals = {
        "position_platform_mm": tip,
        "velocity_platform_mm_s": _block_mean(np.gradient(tip_frames, t_frames, axis=0), r),
        "contact_point_platform_mm": p_c,
        "path_s_mm": s,
        "normal_force_n": n_force,
        "force_sensor_n": force_s,
        "torque_sensor_nm": torque_s,
        "in_contact": (t_nom > t_c0) & (t_nom < t_c1),
    }
    return t, values, {"scalars": truth, "signals": signals}


def _rounded(d: Mapping) -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, float | np.floating):
            out[k] = round(float(v), 4)
        elif isinstance(v, int | np.integer) and not isinstance(v, bool):
            out[k] = int(v)
        elif isinstance(v, list):
            out[k] = [round(float(x), 5) for x in v]
        elif isinstance(v, Mapping):
            out[k] = _rounded(v)
        else:
            out[k] = v
    return out


#: Most demonstrators and trials per demonstrator of a simulated dataset (100,000 trials: minutes, not the days
#: that 10 million users took; the paper has 10 x 3).
MAX_USERS = 1000
MAX_TRIALS = 100


def _check_counts(seed: int, n_users: int, n_trials: int) -> None:
    for name, v, lo, hi in (("seed", seed, 0, None), ("n_users", n_users, 1, MAX_USERS),
                            ("n_trials", n_trials, 1, MAX_TRIALS)):
        if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < lo or (hi is not None and v > hi):
            bound = f"from {lo} to {hi:,}" if hi is not None else f">= {lo}"
            raise ForceLfDError(f"simulate: {name} must be an integer {bound}, got {v!r}")


def simulate_dataset(
    seed: int = 0,
    n_users: int = 10,
    n_trials: int = 3,
    config: SimulationConfig | None = None,
    scenario: str | Scenario | Mapping = "paper",
) -> tuple[list[Demonstration], DatasetMetadata]:
    """Simulate the experiment: ``n_users`` demonstrators x ``n_trials`` trials (a pure function of its inputs).

    Parameters
    ----------
    seed : int
        Root seed; users and trials get independent streams from ``numpy.random.SeedSequence(seed)``.
    n_users, n_trials : int
        Demonstrators (``user`` = 1..n_users) and repetitions each (``trial`` = 1..n_trials).
    config : SimulationConfig, optional
        The simulator's constants (defaults: :class:`SimulationConfig`).
    scenario : str, Scenario or dict
        ``"paper"`` (default: the committed ``data/raw``, bit for bit), ``"timing"`` or ``"two-routes"`` with
        default parameters, a :class:`TimingScenario` / :class:`TwoRoutesScenario` instance, or its
        ``to_dict()`` (see the module docstring).  A scenario's draws come from its own stream, so the users'
        styles and the trials' other parameters are the paper's for the same seed.

    Returns
    -------
    demos : list of Demonstration
        Named ``userUU_trialK``, ``frame="tracker"``, columns ``x y z vx vy vz fx fy fz tx ty tz`` (tracker
        frame mm and mm/s; sensor frame N and N*m), shape (n_samples, 12).  ``meta`` holds, like
        :func:`forcelfd.data.folder.load_demonstrations`, ``sampling_rate_hz``, ``tracker_to_platform`` and
        ``sensor_to_platform``, plus ``ground_truth`` (JSON-ready scalars: ``contact_start``/``contact_stop``
        sample indices of the contact segment, ``stop`` exclusive, ``n_contact``, ``press_time_s``,
        ``press_index``, ... and the user's ``style``) and ``true_signals`` (noise-free arrays: tip position
        [mm] and velocity [mm/s] in the platform frame, as the logger would average them, normal force [N],
        sensor force [N] and torque [N*m], ``in_contact``).
        A scenario adds its per-trial parameters to ``ground_truth`` (``timing``: ``segment_speed_factors``,
        ``press_duration_s`` as drawn, ``hesitation_*``, ``corner_times_s``; ``two-routes``: ``route``
        ``"left"``/``"right"``, ``route_switched``, ``lane_offset_mm``, ``start_lean_mm``, ``corner_times_s``)
        and, for two-routes, ``preferred_route`` to the user's ``style``.
    metadata : DatasetMetadata
        ``simulated=True``, the calibration frames, and under ``extra["simulation"]`` the seed, the config and
        the ground truth of every trial; for a scenario other than ``paper`` also ``scenario`` (its
        ``to_dict()``), and the description names it.

    Raises
    ------
    ForceLfDError
        For bad counts or an unknown scenario (the message lists :data:`SCENARIOS`).
    """
    _check_counts(seed, n_users, n_trials)
    scen = get_scenario(scenario)
    cfg = config or SimulationConfig()
    geo = PlatformGeometry(cfg)
    t2p, s2p = platform_frames(cfg, geo)
    root = np.random.SeedSequence(int(seed))
    dataset_seq, users_seq = root.spawn(2)
    strata = np.random.default_rng(dataset_seq).permutation(n_users)
    paper = isinstance(scen, PaperScenario)
    if not paper:  # the scenario's own stream: the third child of the root (the paper's two are unchanged)
        prefs_seq, scen_users_seq = root.spawn(1)[0].spawn(2)
        prefs = _route_preferences(np.random.default_rng(prefs_seq), n_users)
        scen_trial_seqs = [u.spawn(n_trials) for u in scen_users_seq.spawn(n_users)]
    source = f"simulate:seed={int(seed)}" + ("" if paper else f",scenario={scen.name}")
    demos: list[Demonstration] = []
    truths: dict[str, dict] = {}
    styles: dict[str, dict] = {}
    # the scene, as load_demonstrations gives it for the written folder (forcelfd.data.workspace builds its solids)
    scene = {"config": cfg.to_dict(), **({} if paper else {"scenario": scen.to_dict()})}
    for ui, user_seq in enumerate(users_seq.spawn(n_users)):
        style_seq, *trial_seqs = user_seq.spawn(1 + n_trials)
        style = _user_style(cfg, np.random.default_rng(style_seq), int(strata[ui]), n_users)
        styles[f"user{ui + 1:02d}"] = _rounded(style)
        if type(scen) is TwoRoutesScenario:  # independent-routes: no user prefers a lane
            styles[f"user{ui + 1:02d}"]["preferred_route"] = "left" if prefs[ui] > 0 else "right"
        for ti, trial_seq in enumerate(trial_seqs):
            user, trial = ui + 1, ti + 1
            name = f"user{user:02d}_trial{trial}"
            draws = {} if paper else scen._draw_trial(np.random.default_rng(scen_trial_seqs[ui][ti]), int(prefs[ui]))
            t, values, truth = _simulate_trial(cfg, geo, t2p, s2p, style, np.random.default_rng(trial_seq), draws)
            truths[name] = _rounded(truth["scalars"])
            scalars = {**truths[name], "style": styles[f"user{user:02d}"]}
            demos.append(Demonstration(
                t=t, values=values, columns=_COLUMNS, name=name, user=user, trial=trial,
                source=source, frame="tracker",
                meta={"sampling_rate_hz": cfg.sampling_rate_hz, "tracker_to_platform": t2p,
                      "sensor_to_platform": s2p, "ground_truth": scalars, "true_signals": truth["signals"],
                      "scene": scene},
            ))
    x_mark = geo.surface(np.array([geo.s_corners[3]]), np.zeros(1))[0][0]
    extra = {"simulation": {
        "generator": "forcelfd.simulate.simulate_dataset",
        "seed": int(seed), "n_users": int(n_users), "n_trials": int(n_trials),
        "path_length_mm": round(geo.length, 3),
        "point1_platform_mm": [round(float(v), 3) for v in geo.p1],
        "x_mark_platform_mm": [round(float(v), 3) for v in x_mark],
        "point2_platform_mm": [round(float(v), 3) for v in geo.surface(np.array([geo.length]), np.zeros(1))[0][0]],
        "contact_convention": "contact_start..contact_stop is a Python slice (stop exclusive) of the samples "
                              "strictly between touchdown and lift-off",
        "config": cfg.to_dict(),
        "user_styles": styles,
        "ground_truth": truths,
    }}
    description_scenario = ""
    if not paper:
        extra["simulation"]["scenario"] = scen.to_dict()
        description_scenario = f" Scenario '{scen.name}': {_scenario_summary(scen)}"
    if isinstance(scen, TwoRoutesScenario):
        marks = {side: geo.surface(np.array([geo.s_corners[3]]), np.array([sign * scen.lane_offset_mm]))[0][0]
                 for side, sign in (("left", 1.0), ("right", -1.0))}
        extra["simulation"]["x_marks_platform_mm"] = {k: [round(float(v), 3) for v in m] for k, m in marks.items()}
    md = DatasetMetadata(
        sampling_rate_hz=cfg.sampling_rate_hz,
        tracker_to_platform=t2p,
        sensor_to_platform=s2p,
        trials=tuple({"file": f"{d.name}.csv", "user": d.user, "trial": d.trial} for d in demos),
        simulated=True,
        description=(
            "SIMULATED demonstrations of the task of Manrique-Cordoba et al. (Sensors 2025, 25(11), 3487), "
            "section 2.1 -- not the paper's recordings. A tool tip slides from Point 1 up an obstacle, across "
            "its top (pressing at the X at its middle) and down to Point 2, with an approach from above and a "
            "lift-off. Position/velocity: overhead tracker frame; force/torque: F/T sensor frame under the "
            "platform (z parallel to the platform, across the path). Generated by forcelfd.simulate "
            f"(seed {int(seed)}); see data/raw/README.md."
            + description_scenario
        ),
        extra=extra,
    )
    return demos, md


def write_simulated_dataset(
    out: str | os.PathLike[str],
    seed: int = 0,
    n_users: int = 10,
    n_trials: int = 3,
    overwrite: bool = False,
    *,
    config: SimulationConfig | None = None,
    scenario: str | Scenario | Mapping = "paper",
) -> list[Path]:
    """Simulate (:func:`simulate_dataset`) and write a dataset folder with :func:`forcelfd.data.folder.write_dataset`.

    Parameters
    ----------
    out : path-like
        Destination folder; a non-empty folder is refused unless ``overwrite`` (other files in it, such as a
        README.md, are left alone; CSV files of an earlier, larger dataset are not removed).
    seed, n_users, n_trials, config, scenario
        As :func:`simulate_dataset` (``scenario`` default ``"paper"``: ``data/raw``).
    overwrite : bool
        Allow writing into a non-empty folder.

    Returns
    -------
    list of Path
        The files written (the trial CSVs, then metadata.json).

    Raises
    ------
    ForceLfDError
        If the folder is not empty and ``overwrite`` is false, or an argument is invalid.
    """
    demos, md = simulate_dataset(seed=seed, n_users=n_users, n_trials=n_trials, config=config, scenario=scenario)
    return write_dataset(out, demos, md, decimals=CSV_DECIMALS, overwrite=overwrite)


def scenario_demonstrations(
    name: str | Scenario | Mapping = "paper",
    seed: int = 0,
    n_users: int = 10,
    n_trials: int = 3,
    *,
    config: SimulationConfig | None = None,
    rounded: bool = True,
) -> list[Demonstration]:
    """A scenario's demonstrations in memory, as :func:`forcelfd.load_demonstrations` would read them back.

    Nothing is written.  With the defaults the values equal those of the committed folder (``data/raw`` for
    ``"paper"``, ``data/raw/scenarios/<name>`` otherwise) to the CSV's precision (:data:`CSV_DECIMALS`).  About
    0.3 s for 10 x 3 trials.

    Parameters
    ----------
    name : str, Scenario or dict
        A scenario (see :func:`simulate_dataset`): ``"paper"``, ``"timing"``, ``"two-routes"`` or parameters.
    seed, n_users, n_trials, config
        As :func:`simulate_dataset`.
    rounded : bool
        Round ``t`` and the values to the CSV's decimals (default), so that the data are those a learner gets
        from the files; False keeps full precision.

    Returns
    -------
    list of Demonstration
        As :func:`simulate_dataset`'s (tracker and sensor frames; ``meta`` with the calibration frames,
        ``ground_truth``, ``true_signals`` and ``scene``).

    Raises
    ------
    ForceLfDError
        For an unknown scenario (the message lists :data:`SCENARIOS`) or bad counts.
    """
    demos, _ = simulate_dataset(seed=seed, n_users=n_users, n_trials=n_trials, config=config, scenario=name)
    if not rounded:
        return demos
    return [d.replace(t=_as_written(d.t, CSV_DECIMALS["t"]),
                      values=np.column_stack([_as_written(d.values[:, j], _COLUMN_DECIMALS[j])
                                              for j in range(len(_COLUMNS))]))
            for d in demos]


#: Decimals of each of :data:`_COLUMNS` in the CSV files.
_COLUMN_DECIMALS: tuple[int, ...] = tuple(CSV_DECIMALS[m] for m in ("position", "velocity", "force", "torque")
                                          for _ in range(3))


def _as_written(x: np.ndarray, decimals: int) -> np.ndarray:
    """``x`` as the CSV writer formats it and the reader parses it back (exact decimal rounding)."""
    return np.array([float(f"{v:.{decimals}f}") for v in x])


def load_ground_truth(folder: str | os.PathLike[str]) -> dict[str, dict]:
    """The per-trial ground truth of a simulated dataset folder, keyed by trial name (file stem).

    Raises
    ------
    ForceLfDError
        If the folder's metadata.json has no simulation ground truth (e.g. real recordings).
    """
    md = load_metadata(folder)
    sim = md.extra.get("simulation")
    if not isinstance(sim, Mapping) or not isinstance(sim.get("ground_truth"), Mapping):
        raise ForceLfDError(f"{Path(folder) / 'metadata.json'}: has no simulation ground truth (not simulated?)")
    return {str(k): dict(v) for k, v in sim["ground_truth"].items()}
