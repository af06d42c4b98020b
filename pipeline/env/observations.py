"""Observation groups and their documented layout, all derived from the one table in `observation_table`.

`proprio` is what a real Go2 measures, `command` what its operator asks for, `privileged` what only the
simulator knows. The policy input is the concatenation of the groups named in `env.observation.groups`, each group laid out as the table says.
"""

import numpy as np

from pipeline.env.observation_table import GROUPS, TABLE, Field, Sources
from pipeline.env.randomization import PhysicalParameters
from pipeline.env.sensing import Measurements
from pipeline.params.env import NoiseParams, ObservationParams

__all__ = [
    "Field", "ObservationLayout", "Sources", "group_fields", "noise_scales", "privileged", "proprio",
    "proprio_noise_scales", "read",
]


def group_fields(params: ObservationParams, group: str | None = None) -> list[Field]:
    """The fields of `group` (every group if None) that exist under `params`, in layout order."""
    if group is not None and group not in GROUPS:
        raise KeyError(f"unknown observation group {group!r} (groups: {list(GROUPS)})")
    return [f.resolve(params) for f in TABLE if group in (None, f.group) and f.present(params)]


def read(fields: list[Field], sources: Sources) -> np.ndarray:
    """The noise-free values of `fields`, side by side, (N, sum of their sizes) float64."""
    return np.concatenate([f.read(sources) for f in fields], axis=1)


def noise_scales(fields: list[Field], noise: NoiseParams) -> np.ndarray:
    """Per-element noise std of `fields` (zero where a field declares no noise)."""
    return np.concatenate([np.full(f.size, getattr(noise, f.noise)) if f.noise else np.zeros(f.size) for f in fields])


class ObservationLayout:
    """Named slices of the policy input for the selected groups."""

    def __init__(self, params: ObservationParams) -> None:
        self.groups = params.groups
        self._members = {group: group_fields(params, group) for group in params.groups}
        self.fields = [f for group in params.groups for f in self._members[group]]
        self.slices: dict[str, slice] = {}
        start = 0
        for field in self.fields:
            self.slices[field.key] = slice(start, start + field.size)
            start += field.size
        self.size = start

    def _group(self, group: str) -> list[Field]:
        if group not in self._members:
            raise KeyError(f"observation group {group!r} is not in this layout (groups: {list(self.groups)})")
        return self._members[group]

    def group_slice(self, group: str) -> slice:
        """The contiguous slice of one group."""
        members = self._group(group)
        return slice(self.slices[members[0].key].start, self.slices[members[-1].key].stop)

    def values(self, group: str, sources: Sources) -> np.ndarray:
        """The noise-free values of one group, (N, its width) float64."""
        return read(self._group(group), sources)

    def as_dict(self) -> list[dict]:
        """The layout as plain data (for manifests and docs)."""
        return [
            {"key": f.key, "start": self.slices[f.key].start, "size": f.size, "unit": f.unit,
             "description": f.description}
            for f in self.fields
        ]


def proprio_noise_scales(params: ObservationParams) -> np.ndarray:
    """Per-element noise std of `proprio` under `params` (zero on the previous action)."""
    return noise_scales(group_fields(params, "proprio"), params.noise)


def proprio(m: Measurements, last_action: np.ndarray, imu: bool) -> np.ndarray:
    """The noise-free proprioceptive group, (N, 42 or 36) (for tools and tests; the core reads its layout)."""
    return read(group_fields(ObservationParams(imu_in_proprio=imu), "proprio"), Sources(m, last_action=last_action))


def privileged(m: Measurements, physics: PhysicalParameters) -> np.ndarray:
    """The privileged group, (N, 86) (for tools and tests; the core reads its layout)."""
    return read(group_fields(ObservationParams(), "privileged"), Sources(m, physics=physics))
