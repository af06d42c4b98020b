"""Validated parameters: one frozen pydantic model per stage, one `params.yaml` section each.

These models are the only source of defaults. `load_params` turns any problem with the file into a
`ParamsError` whose message names the file, the dotted key and what was expected.
"""

from pathlib import Path
from typing import Self

import yaml
from pydantic import Field, ValidationError, model_validator

from pipeline.params.base import StrictModel
from pipeline.params.env import EnvParams
from pipeline.params.evaluate import AblateParams, EvaluateParams
from pipeline.params.student import RolloutsParams, StudentParams
from pipeline.params.teacher import TeacherParams, minibatch_problem
from pipeline.params.terrain import LEVEL_NAMES, LevelParams, TerrainParams
from pipeline.errors import PipelineError

__all__ = ["AblateParams", "EnvParams", "EvaluateParams", "TeacherParams", "LEVEL_NAMES", "LevelParams", "Params", "ParamsError", "TerrainParams", "load_params", "validate_params"]


class ParamsError(PipelineError, ValueError):
    """A parameter file that is missing, unparsable or invalid."""

    exit_code = 2


class Params(StrictModel):
    """All parameters of the pipeline, one section per stage."""

    terrain: TerrainParams = Field(default_factory=TerrainParams)
    """Stage `terrain`: curriculum terrain generation."""
    env: EnvParams = Field(default_factory=EnvParams)
    """The simulated task, shared by the stages that train and evaluate."""
    teacher: TeacherParams = Field(default_factory=TeacherParams)
    """Stage `teacher`: PPO with privileged observations."""
    rollouts: RolloutsParams = Field(default_factory=RolloutsParams)
    """Stage `rollouts`: teacher demonstrations on every level."""
    student: StudentParams = Field(default_factory=StudentParams)
    """Stage `student`: proprioceptive student by behaviour cloning and DAgger."""
    evaluate: EvaluateParams = Field(default_factory=EvaluateParams)
    """Stage `evaluate`: teacher and student per level, with Rerun recordings."""
    ablate: AblateParams = Field(default_factory=AblateParams)
    """Stage `ablate`: teacher variants over schedule x entropy coefficient x seed."""

    @model_validator(mode="after")
    def _sections_agree(self) -> Self:
        if self.student.imu and not self.env.observation.imu_in_proprio:
            raise ValueError(
                "student.imu is true but env.observation.imu_in_proprio is false: the student can only see an IMU "
                "that the environment measures (set student.imu: false for the strict setting)"
            )
        robots, robots_key = ((self.env.num_envs, "env.num_envs") if self.teacher.num_envs is None
                              else (self.teacher.num_envs, "teacher.num_envs"))
        problem = minibatch_problem(robots, robots_key, self.teacher.ppo)
        if problem:
            raise ValueError(problem)
        if self.student.finetune.num_envs is not None:
            problem = minibatch_problem(self.student.finetune.num_envs, "student.finetune.num_envs", self.teacher.ppo)
            if problem:
                raise ValueError(problem)
        for group, reader in (("proprio", "the rollouts and the student read it"),
                              ("command", "the student reads the yaw-rate command it follows")):
            if group not in self.env.observation.groups:
                raise ValueError(f"env.observation.groups ({list(self.env.observation.groups)}) must include "
                                 f"{group!r}: {reader}")
        history, steps = self.student.history_steps, self.rollouts.steps_per_level
        if history > steps:
            raise ValueError(f"student.history_steps ({history}) must not exceed rollouts.steps_per_level ({steps}): "
                             "no recorded stream would fill one history window")
        return self


def _dotted(location: tuple) -> str:
    return ".".join(str(part) for part in location) or "<top level>"


def _describe(error: dict) -> str:
    if not error["loc"]:  # a rule across sections names its keys itself
        return error["msg"].removeprefix("Value error, ")
    key = _dotted(error["loc"])
    if error["type"] == "extra_forbidden":
        return f"{key}: unknown key (check the spelling; `quadrl params` lists every valid key)"
    message = error["msg"].removeprefix("Value error, ")
    if error["type"] == "missing" or isinstance(error["input"], dict):
        return f"{key}: {message}"
    return f"{key}: {message} (got {error['input']!r})"


def validate_params(raw: object, source: str = "<params>") -> Params:
    """Validate an already-parsed mapping; raise `ParamsError` naming `source` and every bad key."""
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise ParamsError(f"{source}: expected a mapping of sections at the top level, got {type(raw).__name__}")
    try:
        return Params.model_validate(raw)
    except ValidationError as error:
        lines = [_describe(item) for item in error.errors()]
        raise ParamsError(f"{source}: invalid parameters:\n  " + "\n  ".join(lines)) from None


class _UniqueKeyLoader(yaml.SafeLoader):
    """YAML's safe loader, refusing a key written twice in one mapping (YAML would keep the last silently)."""


def _unique_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen: dict[object, int] = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"key {key!r} is written twice (lines {seen[key]} and {key_node.start_mark.line + 1})",
                key_node.start_mark)
        seen[key] = key_node.start_mark.line + 1
    return loader.construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _unique_mapping)


def load_params(path: Path | str = "params.yaml") -> Params:
    """Read and validate a params file. Missing sections and keys take the model defaults."""
    path = Path(path)
    if not path.is_file():
        raise ParamsError(f"{path}: parameter file not found")
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as error:
        raise ParamsError(f"{path}: not UTF-8 text (byte {error.start}: {error.reason})") from None
    try:
        raw = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as error:
        raise ParamsError(f"{path}: not valid YAML: {error}") from None
    return validate_params(raw, str(path))
