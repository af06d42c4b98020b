"""Every random stream of the pipeline, by name: the one place where a seed is derived.

A stream's seed is the value of one params key (its root) plus the stream's offset, plus `stride` x an
index (a DAgger round, a curriculum level). Streams with the same root are kept apart by their offsets, so
changing one stage's seed moves only that stage's streams, and no stage reads another stage's seed key.
Sub-streams (`root=None`) refine a seed that a caller already derived, such as one level of a collection.
"""

from dataclasses import dataclass

from pipeline.params import Params


@dataclass(frozen=True)
class Stream:
    """How one named stream derives its seed."""

    root: str | None
    """Dotted params key the seed starts from (None: a sub-stream of a seed the caller passes)."""
    offset: int = 0
    stride: int = 0
    """Added once per index (0: the stream takes no index)."""
    purpose: str = ""


STREAMS: dict[str, Stream] = {
    "teacher.training": Stream("teacher.seed", 0, 0, "the teacher's robots, domain randomization and PPO"),
    "teacher.evaluation": Stream("teacher.seed", 10_000, 1, "the teacher stage's own evaluation, level k: + k"),
    "rollouts.collection": Stream("rollouts.seed", 0, 0, "the teacher's recorded rollouts"),
    "student.training": Stream("student.seed", 0, 0, "the student's initial weights, batches and PPO"),
    "student.dagger": Stream("student.seed", 0, 7919, "DAgger round r's robots: + 7919 r"),
    "student.finetune_env": Stream("student.seed", 104_729, 0, "the robots of the PPO fine-tuning"),
    "student.selection": Stream("student.seed", 50_000, 1, "candidate selection episodes, level k: + k"),
    "student.evaluation": Stream("student.seed", 20_000, 1, "the student stage's comparison, level k: + k"),
    "ablate.evaluation": Stream("ablate.eval_seed", 0, 1, "every ablation variant's evaluation, level k: + k"),
    "ablate.value_error": Stream("ablate.eval_seed", 500, 1, "every variant's value-error episodes, level k: + k"),
    "ablate.perturbed": Stream("ablate.eval_seed", 1_000, 1, "every variant's perturbed episodes, level k: + k"),
    "report.bootstrap": Stream("ablate.bootstrap_seed", 0, 10, "the claims' bootstrap, comparison i: + 10 i"),
    "evaluate.episodes": Stream("evaluate.seed", 0, 1, "the evaluate stage's episodes, level k: + k"),
    "collection.level": Stream(None, 0, 1000, "one level of a collection (rollouts, DAgger): + 1000 k"),
}
"""Stream name -> how its seed is derived. Names are `<stage>.<purpose>`."""


def _stream(name: str) -> Stream:
    if name not in STREAMS:
        raise KeyError(f"unknown random stream {name!r}; streams: {sorted(STREAMS)}")
    return STREAMS[name]


def _indexed(stream: Stream, name: str, index: int) -> int:
    if index and not stream.stride:
        raise ValueError(f"random stream {name!r} takes no index (got {index})")
    return stream.offset + stream.stride * index


def root_value(params: Params, key: str) -> int:
    """The integer at dotted `key` of `params`."""
    value: object = params
    for part in key.split("."):
        value = getattr(value, part)
    if not isinstance(value, int):
        raise TypeError(f"{key} is not an integer seed (got {value!r})")
    return value


def seed_for(params: Params, name: str, index: int = 0) -> int:
    """The seed of stream `name` (with `index`, for streams that take one) under `params`."""
    stream = _stream(name)
    if stream.root is None:
        raise ValueError(f"random stream {name!r} is a sub-stream: use derive(seed, {name!r}, index)")
    return root_value(params, stream.root) + _indexed(stream, name, index)


def derive(seed: int, name: str, index: int = 0) -> int:
    """Sub-stream `name` of an already derived `seed`."""
    stream = _stream(name)
    if stream.root is not None:
        raise ValueError(f"random stream {name!r} derives from {stream.root}: use seed_for(params, {name!r})")
    return seed + _indexed(stream, name, index)
