"""Counterfactual terrain perception for the teacher: what does its skill on the hard levels owe to seeing the
ground?

The teacher's privileged group holds two terrain fields: `foot_terrain` (the ground at 9 points within 0.1 m
of each foot, relative to the foot) and `body_terrain` (the base's height above an 18-point grid under and
ahead of it). The student sees neither. `PerceptionFilter` rewrites them, before the policy acts, as they would
read on a horizontal plane through the ground under the base ("flat": no slope, no step, nothing ahead), or
rewrites only the grid ("feet_only": the ground at the feet is seen, nothing beyond it). The physics, the
rewards and every other field are untouched. A teacher that falls as often as the student once blinded says
that the student's falls there are a matter of information, not of imitation.
"""

import numpy as np

from pipeline.env.observations import ObservationLayout
from pipeline.env.sensing import Measurements
from pipeline.env.vec_env import Go2VecEnv
from pipeline.evaluation.episodes import EpisodeRecorder

PERCEPTIONS = ("true", "flat", "feet_only")
"""`true`: unchanged; `flat`: both terrain fields as a level plane at the ground under the base would give
them; `feet_only`: only the body grid so."""
FOOT_FIELD, GRID_FIELD = "privileged.foot_terrain", "privileged.body_terrain"


class PerceptionError(ValueError):
    """A perception the filter does not know, or a layout without the terrain fields."""


def flat_terrain_fields(m: Measurements, ring_points: int, grid_points: int) -> tuple[np.ndarray, np.ndarray]:
    """(N, 4 * ring_points) foot and (N, grid_points) grid fields on a level plane at the ground under each
    base: the plane's height minus each foot's height, and the base's height above the plane."""
    ground = m.base_pos[:, 2] - m.base_height
    foot = np.repeat(ground[:, None] - m.foot_pos[:, :, 2], ring_points, axis=1)
    grid = np.repeat(m.base_height[:, None], grid_points, axis=1)
    return foot, grid


class PerceptionFilter(EpisodeRecorder):
    """An episode recorder that rewrites the terrain fields of the observations the policy is about to act on
    (in place), from the environment's measurements of the same instant. Keeps the episode summaries."""

    def __init__(self, layout: ObservationLayout, perception: str) -> None:
        if perception not in PERCEPTIONS:
            raise PerceptionError(f"perception {perception!r}: expected one of {list(PERCEPTIONS)}")
        missing = [key for key in (FOOT_FIELD, GRID_FIELD) if key not in layout.slices]
        if missing:
            raise PerceptionError(f"the observation layout has no {missing} (groups: {list(layout.groups)}); "
                                  "only a policy that sees the privileged group can be blinded")
        self.foot, self.grid = layout.slices[FOOT_FIELD], layout.slices[GRID_FIELD]
        self.perception = perception
        self.core = None

    def attach(self, env: Go2VecEnv) -> None:
        self.core = env.core

    def before_step(self, obs: np.ndarray) -> None:
        if self.perception == "true":
            return
        m = self.core.measurements
        true_foot = m.foot_terrain.reshape(len(obs), -1)
        if not (np.allclose(obs[:, self.foot], true_foot) and np.allclose(obs[:, self.grid], m.body_terrain)):
            raise PerceptionError("the observations' terrain fields are not the measurements' of this instant")
        foot, grid = flat_terrain_fields(m, true_foot.shape[1] // 4, m.body_terrain.shape[1])
        if self.perception == "flat":
            obs[:, self.foot] = foot
        obs[:, self.grid] = grid
