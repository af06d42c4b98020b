"""The robot's left-right mirror symmetry as signed permutations of the policy's inputs and outputs.

The Go2 is symmetric about the x-z plane of its base (`tests/test_robot.py` checks the model), and the
environment's rules are too (the course runs along world x, its centre line at y = 0). Reflecting the world in
the x-z plane turns every state into a mirrored state: left and right legs trade places; the y component of
every vector (velocity, gravity, force, a terrain sample's offset) changes sign; so do the x and z components
of every angular quantity (a pseudovector: roll and yaw rate), the yaw-rate command, the heading's sine and
the hip (abduction) joints, whose axes are x. Thigh and calf joints turn about y and keep their sign.

A policy that respects the symmetry acts on the mirrored observation with the mirrored action
(`M_a pi(M_o o) = pi(o)`). `observation_mirror(layout)` gives `M_o` for an observation layout and
`ACTION_MIRROR` gives `M_a`, each a `SignedPermutation`: `mirrored[..., i] = sign[i] * values[..., source[i]]`.
Every observation field needs a rule here; a field without one is an error, not silently left unmirrored.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pipeline import robot
from pipeline.env.observations import ObservationLayout
from pipeline.env.sensing import BODY_GRID_COLUMNS, BODY_GRID_ROWS, FOOT_RING

MIRROR_LEG = {"FL": "FR", "FR": "FL", "RL": "RR", "RR": "RL"}
"""Each leg's twin across the sagittal plane."""
VECTOR_SIGNS = (1.0, -1.0, 1.0)
"""A polar vector's (x, y, z) under the reflection y -> -y."""
PSEUDOVECTOR_SIGNS = (-1.0, 1.0, -1.0)
"""An angular quantity's (x, y, z) under the same reflection."""


@dataclass(frozen=True)
class SignedPermutation:
    """`apply(values)[..., i] = sign[i] * values[..., source[i]]` (numpy arrays or torch tensors)."""

    source: np.ndarray
    """(D,) int: the input index each output reads."""
    sign: np.ndarray
    """(D,) float, each +1 or -1."""

    def __post_init__(self) -> None:
        size = len(self.source)
        if sorted(self.source.tolist()) != list(range(size)) or self.sign.shape != (size,):
            raise ValueError(f"not a signed permutation of {size} elements: source {self.source.tolist()}, "
                             f"sign shape {self.sign.shape}")
        if not np.all(np.abs(self.sign) == 1.0):
            raise ValueError(f"signs must be +1 or -1, got {self.sign.tolist()}")

    @property
    def size(self) -> int:
        return len(self.source)

    def apply(self, values):
        if values.shape[-1] != self.size:
            raise ValueError(f"expected values with {self.size} columns, got shape {tuple(values.shape)}")
        if isinstance(values, np.ndarray):
            return values[..., self.source] * self.sign
        import torch  # only when mirroring tensors: the environment itself does not need torch

        source = torch.as_tensor(self.source, device=values.device)
        return values[..., source] * torch.as_tensor(self.sign, dtype=values.dtype, device=values.device)

    @staticmethod
    def concatenate(parts: list["SignedPermutation"]) -> "SignedPermutation":
        """The block-diagonal map of `parts`, side by side."""
        offsets = np.cumsum([0] + [part.size for part in parts[:-1]])
        return SignedPermutation(np.concatenate([part.source + offset for part, offset in zip(parts, offsets)]),
                                 np.concatenate([part.sign for part in parts]))


def _identity(size: int) -> SignedPermutation:
    return SignedPermutation(np.arange(size), np.ones(size))


def _signs(*signs: float) -> SignedPermutation:
    return SignedPermutation(np.arange(len(signs)), np.asarray(signs, dtype=float))


def _per_foot(inner: SignedPermutation) -> SignedPermutation:
    """A (4, k) field in foot order FL FR RL RR, each foot's k values mapped by `inner`, feet swapped."""
    legs = robot.LEGS
    source = np.concatenate([legs.index(MIRROR_LEG[leg]) * inner.size + inner.source for leg in legs])
    return SignedPermutation(source, np.tile(inner.sign, len(legs)))


def _points_reflected(points: np.ndarray) -> SignedPermutation:
    """Horizontal sample points (P, 2) onto their reflections (x, -y), which must be among them."""
    source = []
    for x, y in points:
        match = np.flatnonzero(np.all(np.isclose(points, (x, -y), atol=1e-9), axis=1))
        if len(match) != 1:
            raise ValueError(f"sample point ({x:g}, {y:g}) has no reflection (x, -y) among {points.tolist()}")
        source.append(int(match[0]))
    return SignedPermutation(np.array(source), np.ones(len(points)))


def _joints() -> SignedPermutation:
    """12 joint values in actuator order: legs swapped, hips negated."""
    names = robot.ACTUATOR_NAMES
    source, sign = [], []
    for name in names:
        leg, part = name.split("_")
        source.append(names.index(f"{MIRROR_LEG[leg]}_{part}"))
        sign.append(-1.0 if part == "hip" else 1.0)
    return SignedPermutation(np.array(source), np.array(sign))


def _body_grid() -> SignedPermutation:
    """The base's terrain grid, rows along x and columns `BODY_GRID_COLUMNS` across: columns reversed."""
    columns = np.asarray(BODY_GRID_COLUMNS)
    if not np.allclose(columns, -columns[::-1]):
        raise ValueError(f"the body grid's columns {columns.tolist()} are not symmetric about y = 0")
    within_row = np.arange(len(columns))[::-1]
    source = np.concatenate([row * len(columns) + within_row for row in range(BODY_GRID_ROWS)])
    return SignedPermutation(source, np.ones(len(source)))


ACTION_MIRROR = _joints()
"""The 12 actions (joint targets about the home pose, actuator order) under the reflection."""

FIELD_RULES: dict[str, Callable[[], SignedPermutation]] = {
    "proprio.joint_pos": _joints,
    "proprio.joint_vel": _joints,
    "proprio.last_action": _joints,
    "proprio.imu_gravity": lambda: _signs(*VECTOR_SIGNS),
    "proprio.imu_gyro": lambda: _signs(*PSEUDOVECTOR_SIGNS),
    "command.yaw_rate": lambda: _signs(-1.0),
    "privileged.base_lin_vel": lambda: _signs(*VECTOR_SIGNS),
    "privileged.base_ang_vel": lambda: _signs(*PSEUDOVECTOR_SIGNS),
    "privileged.gravity": lambda: _signs(*VECTOR_SIGNS),
    "privileged.heading": lambda: _signs(1.0, -1.0),
    "privileged.base_height": lambda: _identity(1),
    "privileged.course_offset": lambda: _signs(-1.0),
    "privileged.foot_contact": lambda: _per_foot(_identity(1)),
    "privileged.foot_force": lambda: _per_foot(_signs(*VECTOR_SIGNS)),
    "privileged.foot_terrain": lambda: _per_foot(_points_reflected(FOOT_RING)),
    "privileged.body_terrain": _body_grid,
    "privileged.physics": lambda: _identity(3),
}
"""Observation field key -> its map under the reflection (the field's own columns)."""


def observation_mirror(layout: ObservationLayout) -> SignedPermutation:
    """`M_o` for every column of `layout`, field by field (`FIELD_RULES`)."""
    parts = []
    for field in layout.fields:
        if field.key not in FIELD_RULES:
            raise KeyError(f"observation field {field.key!r} has no mirror rule: add one to FIELD_RULES in "
                           "pipeline/env/mirror.py")
        part = FIELD_RULES[field.key]()
        if part.size != field.size:
            raise ValueError(f"mirror rule of {field.key!r} covers {part.size} values, the field has {field.size}")
        parts.append(part)
    return SignedPermutation.concatenate(parts)
