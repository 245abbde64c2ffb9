"""The solid geometry of the simulated workspace: the platform, the obstacle and (lane scenarios) the divider.

One description of what a tool tip may not enter, shared by the geometric obstacle check of a reference
(:func:`forcelfd.metrics.obstacle.obstacle_scores`, no physics) and the physics scene
(:mod:`forcelfd.playback`).  All in the platform frame (z up, the platform the plane ``z = 0``), in mm.

* The platform and obstacle: the solid below the surface ``z = h(u)`` of the simulator's profile
  (:class:`forcelfd.data.simulate.PlatformGeometry`: a prism across the path, rounded edges), where ``u`` is the
  distance along the path's direction from Point 1.
* The divider (``two-routes`` and ``independent-routes``): a box on the obstacle's top between the two lanes --
  ``|lateral| < lane_offset_mm / 2``, ``u`` between the top's edges, up to ``DIVIDER_HEIGHT_MM`` above the top.

A dataset written by the simulator carries its configuration and scenario in ``metadata.json``, and each of its
loaded trials in ``meta["scene"]``; :func:`workspace_of` rebuilds the workspace from either (``None`` for a
dataset that is not simulated, such as one's own recordings or LASA: no geometry is known there).  Workspaces
are cached by their scene.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["DIVIDER_HEIGHT_MM", "Workspace", "workspace_of"]

#: Height of the divider ridge above the obstacle's top [mm].
DIVIDER_HEIGHT_MM = 10.0


@dataclass(frozen=True)
class Workspace:
    """The solids of a simulated dataset's workspace (platform frame, mm).

    Parameters
    ----------
    config : dict, optional
        The simulator's configuration (``SimulationConfig.to_dict()``; default: the simulator's defaults).
    lane_offset_mm : float, optional
        Lane scenarios: the distance of each lane from the straight line; the divider is then present, of
        half-width ``lane_offset_mm / 2``.  ``None``: no divider.
    """

    config: Mapping | None = None
    lane_offset_mm: float | None = None

    @cached_property
    def geometry(self):
        """The simulator's :class:`~forcelfd.data.simulate.PlatformGeometry` of this configuration."""
        from .simulate import PlatformGeometry, SimulationConfig

        cfg = SimulationConfig.from_dict(dict(self.config)) if self.config else SimulationConfig()
        return PlatformGeometry(cfg)

    def _local(self, xyz: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        g = self.geometry
        rel = np.asarray(xyz, dtype=float) - g.p1
        return rel @ g.d, rel @ g.lat, rel[:, 2]

    def surface_height(self, xy: np.ndarray) -> np.ndarray:
        """Height [mm] of the platform-and-obstacle surface (the divider not included) at points ``xy`` (n, 2)."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        g = self.geometry
        return g.height((xy - g.p1[:2]) @ g.d[:2])

    @property
    def divider_box(self) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]] | None:
        """``((u0, u1), (lateral0, lateral1), (z0, z1))`` of the divider [mm], or ``None``."""
        if self.lane_offset_mm is None:
            return None
        g = self.geometry
        half = abs(float(self.lane_offset_mm)) / 2
        return ((float(g.u_corners[2]), float(g.u_corners[4])), (-half, half), (0.0, g.h + DIVIDER_HEIGHT_MM))

    def penetration(self, xyz: np.ndarray) -> np.ndarray:
        """Depth [mm] of each point ``xyz`` (n, 3) inside a solid, 0 outside.

        Below the surface: the vertical depth times the cosine of the local slope (the distance to the
        surface's tangent plane).  Inside the divider: the distance to its nearest face.  The larger of the two.
        """
        xyz = np.atleast_2d(np.asarray(xyz, dtype=float))
        g = self.geometry
        u, lat, z = self._local(xyz)
        depth = np.maximum(g.height(u) - z, 0.0) / np.sqrt(1.0 + g.slope(u) ** 2)
        box = self.divider_box
        if box is not None:
            (u0, u1), (v0, v1), (_, z1) = box
            inside = np.minimum.reduce([u - u0, u1 - u, lat - v0, v1 - lat, z1 - z])
            depth = np.maximum(depth, np.maximum(inside, 0.0))
        return depth

    def in_divider(self, xyz: np.ndarray) -> np.ndarray:
        """True for the points ``xyz`` (n, 3) inside the divider (all False without one)."""
        xyz = np.atleast_2d(np.asarray(xyz, dtype=float))
        box = self.divider_box
        if box is None:
            return np.zeros(len(xyz), dtype=bool)
        (u0, u1), (v0, v1), (_, z1) = box
        u, lat, z = self._local(xyz)
        return (u > u0) & (u < u1) & (lat > v0) & (lat < v1) & (z < z1)


def workspace_of(scene: Mapping | None) -> Workspace | None:
    """The workspace of a simulated dataset from a trial's ``meta["scene"]`` or its ``metadata.json``'s
    ``"simulation"`` entry (both have ``config`` and, for a scenario, ``scenario``); ``None`` when not simulated
    or no configuration is recorded."""
    if not isinstance(scene, Mapping) or not isinstance(scene.get("config"), Mapping):
        return None
    scen = scene.get("scenario")
    key = json.dumps([scene["config"], scen if isinstance(scen, Mapping) else None], sort_keys=True, default=str)
    return _cached_workspace(key)


@functools.lru_cache(maxsize=16)
def _cached_workspace(key: str) -> Workspace:
    config, scen = json.loads(key)
    lane = None
    if isinstance(scen, Mapping) and scen.get("name") in ("two-routes", "independent-routes"):
        from .simulate import get_scenario

        lane = float(get_scenario(scen).lane_offset_mm)
    return Workspace(config=config, lane_offset_mm=lane)
