"""What the student reads: which `proprio` fields, where they lie in the observation, over how many steps.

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

GROUP = "proprio"
"""The observation group the student reads from (what a real Go2 measures)."""
IMU_FLAG = "imu_in_proprio"
"""The `ObservationParams` flag the table's IMU rows depend on; `student.imu: false` leaves those rows out."""


class StudentSpecError(PipelineError, ValueError):
    """The student's input does not fit the environment, or an exported file disagrees with it."""


def _group_fields(layout: ObservationLayout) -> list[tuple[Field, range]]:
    """The layout's `proprio` fields, each with its element indices within the group."""
    start = layout.group_slice(GROUP).start
    return [(f, range(layout.slices[f.key].start - start, layout.slices[f.key].stop - start))
            for f in layout.fields if f.group == GROUP]


@dataclass(frozen=True)
class StudentSpec:
    """The student's input: named `proprio` fields, their element indices and the history length."""

    names: tuple[str, ...]
    """The fields the student reads, in input order (table names, e.g. `joint_pos`)."""
    sizes: tuple[int, ...]
    """Each field's width."""
    indices: tuple[int, ...]
    """Indices of the fields' elements within the `proprio` group, in input order."""
    history_steps: int
    """Control steps of history the student sees."""
    proprio: slice
    """Where the `proprio` group lies in the full observation."""

    def __post_init__(self) -> None:
        if len(self.names) != len(self.sizes) or sum(self.sizes) != len(self.indices) or self.history_steps < 1:
            raise ValueError(f"inconsistent student spec {self}")

    @classmethod
    def build(cls, params: StudentParams, layout: ObservationLayout) -> "StudentSpec":
        """The student of `params` in `layout`: every `proprio` field of the layout, the IMU rows of the
        observation table only with `student.imu`."""
        if params.imu:
            imu_rows = [f for f in TABLE if f.group == GROUP and f.only_if == IMU_FLAG]
            missing = [f.name for f in imu_rows if f.key not in layout.slices]
            if missing:
                raise StudentSpecError(
                    f"the environment's proprio group lacks {missing} (set env.observation.{IMU_FLAG}: true)"
                )
        chosen = [(f, r) for f, r in _group_fields(layout) if params.imu or f.only_if != IMU_FLAG]
        return cls._of(chosen, params.history_steps, layout)

    @classmethod
    def from_indices(cls, indices: Iterable[int], history_steps: int, layout: ObservationLayout,
                     source: Path) -> "StudentSpec":
        """The spec of an exported student (`indices` into the `proprio` group, as `source` stores them); refused
        unless the indices are whole fields of `layout`'s group, in layout order."""
        indices = [int(i) for i in indices]
        chosen = [(f, r) for f, r in _group_fields(layout) if r.start in indices]
        if [i for _, r in chosen for i in r] != indices:
            raise StudentSpecError(
                f"{source}: the student's features {indices} are not whole fields of this environment's proprio "
                f"group {[f'{f.name}[{r.start}:{r.stop}]' for f, r in _group_fields(layout)]} (exported for "
                "another observation layout?)"
            )
        return cls._of(chosen, history_steps, layout)

    @classmethod
    def _of(cls, chosen: list[tuple[Field, range]], history_steps: int, layout: ObservationLayout) -> "StudentSpec":
        return cls(tuple(f.name for f, _ in chosen), tuple(f.size for f, _ in chosen),
                   tuple(i for _, r in chosen for i in r), int(history_steps), layout.group_slice(GROUP))

    @property
    def input_dim(self) -> int:
        """Elements the student reads per step."""
        return len(self.indices)

    @cached_property
    def features(self) -> np.ndarray:
        """`indices` as a read-only index array."""
        features = np.asarray(self.indices, dtype=np.intp)
        features.flags.writeable = False
        return features

    def select(self, proprio: np.ndarray) -> np.ndarray:
        """The student's elements of `proprio` values (..., group width) -> (..., input_dim)."""
        return proprio[..., self.features]

    def select_observation(self, obs: np.ndarray) -> np.ndarray:
        """The student's elements of full observations (N, observation size) -> (N, input_dim)."""
        return self.select(obs[:, self.proprio])

    def check_file(self, path: Path, *, history_steps: int | None = None, input_dim: int | None = None) -> None:
        """Refuse the exported file `path` when the history length or the input width it stores (None: the file
        stores none) is not this spec's."""
        problems = [f"{key} {stored}, the student's {mine}" for key, stored, mine in (
            ("history_steps", history_steps, self.history_steps), ("input width", input_dim, self.input_dim),
        ) if stored is not None and int(stored) != mine]
        if problems:
            raise StudentSpecError(f"{path}: disagrees with the student's spec ({'; '.join(problems)}); "
                                   "re-export it (`quadrl student`)")
