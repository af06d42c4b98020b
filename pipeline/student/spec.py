"""What the student reads: which `proprio` and `command` fields, where they lie in the observation, over how
many steps.

A `StudentSpec` is built once from the params and the observation layout (`StudentSpec.build`), travels with
the network as `network.spec` to everything that feeds it (the drivers, the fine-tuning view, the export),
and is rebuilt from the exported files when the student is loaded (`StudentSpec.from_indices`).
"""

from collections.abc import Iterable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from pipeline.env.observation_table import TABLE, Field
from pipeline.env.observations import ObservationLayout
from pipeline.errors import PipelineError
from pipeline.params.student import StudentParams

SOURCE_GROUPS = ("proprio", "command")
"""The groups the student reads, side by side in this order (its *source*): what a real Go2 measures and the
yaw-rate command its operator gives. The spec's indices point into this source."""
COMMAND_GROUP = "command"
"""The group every student reads whole: without the command it could not know where to turn."""
IMU_FLAG = "imu_in_proprio"
"""The `ObservationParams` flag the table's IMU rows depend on; `student.imu: false` leaves those rows out."""


def _read_only(array: np.ndarray) -> np.ndarray:
    array.flags.writeable = False
    return array


class StudentSpecError(PipelineError, ValueError):
    """The student's input does not fit the environment, or an exported file disagrees with it."""


def _source_fields(layout: ObservationLayout) -> list[tuple[Field, range]]:
    """The layout's fields of the source groups, each with its element indices within the source."""
    missing = [group for group in SOURCE_GROUPS if group not in layout.groups]
    if missing:
        raise StudentSpecError(f"the observation has no {missing} group (groups: {list(layout.groups)}); the "
                               f"student reads {list(SOURCE_GROUPS)}: add them to env.observation.groups")
    fields, offset = [], 0
    for group in SOURCE_GROUPS:
        start = layout.group_slice(group).start
        members = [f for f in layout.fields if f.group == group]
        fields += [(f, range(layout.slices[f.key].start - start + offset, layout.slices[f.key].stop - start + offset))
                   for f in members]
        offset += sum(f.size for f in members)
    return fields


@dataclass(frozen=True)
class StudentSpec:
    """The student's input: named fields of the source groups, their element indices and the history length."""

    names: tuple[str, ...]
    """The fields the student reads, in input order (layout keys, e.g. `proprio.joint_pos`)."""
    sizes: tuple[int, ...]
    """Each field's width."""
    indices: tuple[int, ...]
    """Indices of the fields' elements within the source (`proprio` then `command`), in input order."""
    history_steps: int
    """Control steps of history the student sees."""
    sources: tuple[slice, ...]
    """Where each source group lies in the full observation, in `SOURCE_GROUPS` order."""

    def __post_init__(self) -> None:
        if len(self.names) != len(self.sizes) or sum(self.sizes) != len(self.indices) or self.history_steps < 1:
            raise ValueError(f"inconsistent student spec {self}")

    @classmethod
    def build(cls, params: StudentParams, layout: ObservationLayout) -> "StudentSpec":
        """The student of `params` in `layout`: every `proprio` and `command` field of the layout, the IMU rows
        of the observation table only with `student.imu`."""
        fields = _source_fields(layout)
        if params.imu:
            imu_rows = [f for f in TABLE if f.group == "proprio" and f.only_if == IMU_FLAG]
            missing = [f.name for f in imu_rows if f.key not in layout.slices]
            if missing:
                raise StudentSpecError(
                    f"the environment's proprio group lacks {missing} (set env.observation.{IMU_FLAG}: true)"
                )
        chosen = [(f, r) for f, r in fields if params.imu or f.only_if != IMU_FLAG]
        return cls._of(chosen, params.history_steps, layout)

    @classmethod
    def from_indices(cls, indices: Iterable[int], history_steps: int, layout: ObservationLayout,
                     source: Path) -> "StudentSpec":
        """The spec of an exported student (`indices` into the source groups, as `source` stores them); refused
        unless the indices are whole fields of `layout`'s source groups, in layout order, with the command."""
        indices = [int(i) for i in indices]
        fields = _source_fields(layout)
        chosen = [(f, r) for f, r in fields if r.start in indices]
        if [i for _, r in chosen for i in r] != indices:
            raise StudentSpecError(
                f"{source}: the student's features {indices} are not whole fields of this environment's "
                f"{' + '.join(SOURCE_GROUPS)} groups {[f'{f.key}[{r.start}:{r.stop}]' for f, r in fields]} "
                "(exported for another observation layout?)"
            )
        if not any(f.group == COMMAND_GROUP for f, _ in chosen):
            raise StudentSpecError(f"{source}: the student reads no {COMMAND_GROUP!r} field (exported before the "
                                   "yaw-rate command existed?); retrain it (`quadrl student`)")
        return cls._of(chosen, history_steps, layout)

    @classmethod
    def _of(cls, chosen: list[tuple[Field, range]], history_steps: int, layout: ObservationLayout) -> "StudentSpec":
        return cls(tuple(f.key for f, _ in chosen), tuple(f.size for f, _ in chosen),
                   tuple(i for _, r in chosen for i in r), int(history_steps),
                   tuple(layout.group_slice(group) for group in SOURCE_GROUPS))

    @property
    def input_dim(self) -> int:
        """Elements the student reads per step."""
        return len(self.indices)

    def input_layout(self) -> dict:
        """What the student reads, as stored in its exported files: its fields (names and sizes, in input order)
        and the history length; one step's input is the fields side by side, the oldest step first."""
        return {"fields": [{"name": n, "size": k} for n, k in zip(self.names, self.sizes, strict=True)],
                "history_steps": self.history_steps}

    @cached_property
    def features(self) -> np.ndarray:
        """`indices` as a read-only index array."""
        return _read_only(np.asarray(self.indices, dtype=np.intp))

    @cached_property
    def observation_features(self) -> np.ndarray:
        """`indices` mapped into the full observation, read-only."""
        source = np.concatenate([np.arange(s.start, s.stop) for s in self.sources])
        return _read_only(source[self.features])

    def select(self, proprio: np.ndarray, command: np.ndarray) -> np.ndarray:
        """The student's elements of the `proprio` and `command` values (..., each group's width) ->
        (..., input_dim)."""
        return np.concatenate([proprio, command], axis=-1)[..., self.features]

    def select_observation(self, obs: np.ndarray) -> np.ndarray:
        """The student's elements of full observations (N, observation size) -> (N, input_dim)."""
        return obs[:, self.observation_features]

    def check_file(self, path: Path, *, history_steps: int | None = None, input_dim: int | None = None) -> None:
        """Refuse the exported file `path` when the history length or the input width it stores (None: the file
        stores none) is not this spec's."""
        problems = [f"{key} {stored}, the student's {mine}" for key, stored, mine in (
            ("history_steps", history_steps, self.history_steps), ("input width", input_dim, self.input_dim),
        ) if stored is not None and int(stored) != mine]
        if problems:
            raise StudentSpecError(f"{path}: disagrees with the student's spec ({'; '.join(problems)}); "
                                   "re-export it (`quadrl student`)")
