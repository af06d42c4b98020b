"""Invariants of the observation table (pipeline/env/observation_table.py) and what is derived from it:
sizes of every field's value, the layout, the noise scales, and clear errors for bad groups or rows.

No simulation: the values are read from synthetic measurements of N robots, so the module takes well under
a second.
"""

import dataclasses

import numpy as np
import pytest

from pipeline.env.observation_table import GROUPS, TABLE, Field, Sources
from pipeline.env.observations import (
    ObservationLayout,
    group_fields,
    noise_scales,
    privileged,
    proprio,
    proprio_noise_scales,
    read,
)
from pipeline.env.randomization import PhysicalParameters
from pipeline.env.sensing import Measurements
from pipeline.params.env import NoiseParams, ObservationParams

N = 5
SHAPES = {  # per robot, as Measurements documents them
    "base_pos": (3,), "rotation": (3, 3), "base_lin_vel": (3,), "base_ang_vel": (3,), "projected_gravity": (3,),
    "heading": (2,), "base_height": (), "joint_pos": (12,), "joint_vel": (12,), "joint_torque": (12,),
    "gyro": (3,), "foot_pos": (4, 3), "foot_height": (4,), "foot_contact": (4,), "foot_force": (4, 3),
    "foot_terrain": (4, 9), "body_terrain": (18,), "body_contact": (),
}
BOOLEAN = {"foot_contact", "body_contact"}
NOISE = {"joint_pos": "joint_pos", "joint_vel": "joint_vel", "last_action": None, "imu_gravity": "gravity",
         "imu_gyro": "gyro"}
"""Written out here, independently of the table: which sensor noise each proprio field carries."""
PARAMS = [ObservationParams(), ObservationParams(imu_in_proprio=False, terrain_reach=1.5)]


@pytest.fixture(scope="module")
def sources() -> Sources:
    """Random measurements, physics and last action of N robots."""
    rng = np.random.default_rng(0)
    assert set(SHAPES) == {f.name for f in dataclasses.fields(Measurements)}
    values = {
        name: (rng.random((N, *shape)) > 0.5) if name in BOOLEAN else rng.normal(size=(N, *shape))
        for name, shape in SHAPES.items()
    }
    physics = PhysicalParameters(rng.random(N), rng.random(N), rng.random(N))
    return Sources(Measurements(**values), physics=physics, last_action=rng.uniform(-1, 1, (N, 12)),
                   command=rng.uniform(-1, 1, N))


def test_table_rows_are_unique_and_grouped_in_order():
    assert len({f.key for f in TABLE}) == len(TABLE)
    assert [f.group for f in TABLE] == sorted((f.group for f in TABLE), key=GROUPS.index)


@pytest.mark.parametrize("params", PARAMS)
def test_every_field_reads_its_declared_size_as_float64(sources, params):
    for field in group_fields(params):
        value = field.read(sources)
        assert value.shape == (N, field.size), field.key
        assert value.dtype == np.float64, field.key
        assert isinstance(field.description, str) and len(field.description) > 10 and field.unit.strip()


@pytest.mark.parametrize("params", PARAMS)
def test_layout_size_is_the_sum_of_the_field_sizes_and_groups_read_their_width(sources, params):
    layout = ObservationLayout(params)
    assert layout.size == sum(f.size for f in layout.fields) == sum(f.size for f in group_fields(params))
    for group in GROUPS:
        width = layout.group_slice(group).stop - layout.group_slice(group).start
        assert layout.values(group, sources).shape == (N, width)
    assert [entry["key"] for entry in layout.as_dict()] == list(layout.slices)
    assert ("proprio.imu_gyro" in layout.slices) == params.imu_in_proprio
    description = next(f.description for f in layout.fields if f.name == "body_terrain")
    assert f"..{params.terrain_reach:g}," in description


@pytest.mark.parametrize("params", PARAMS)
def test_group_functions_equal_the_table_read(sources, params):
    m = sources.measurements
    np.testing.assert_array_equal(
        proprio(m, sources.last_action, params.imu_in_proprio), read(group_fields(params, "proprio"), sources)
    )
    np.testing.assert_array_equal(privileged(m, sources.physics), read(group_fields(params, "privileged"), sources))


@pytest.mark.parametrize("params", PARAMS)
def test_noise_vector_matches_proprio_and_each_declared_noise_reaches_its_field(params):
    fields = group_fields(params, "proprio")
    layout = ObservationLayout(params.model_copy(update={"groups": ("proprio",)}))
    assert proprio_noise_scales(params).shape == (sum(f.size for f in fields),) == (layout.size,)
    zero = NoiseParams(**{name: 0.0 for name in NoiseParams.model_fields})
    assert not np.any(noise_scales(fields, zero))
    for name in NoiseParams.model_fields:
        scales = noise_scales(fields, zero.model_copy(update={name: 0.5}))
        for field in fields:
            expected = 0.5 if field.noise == name else 0.0
            np.testing.assert_array_equal(scales[layout.slices[field.key]], expected, err_msg=field.key)
    assert {f.name: f.noise for f in fields} == {f.name: NOISE[f.name] for f in fields}
    assert all(f.noise is None for group in ("command", "privileged") for f in group_fields(params, group))


def test_bad_group_names_are_refused_by_name():
    with pytest.raises(KeyError, match="privilegd"):
        group_fields(ObservationParams(), "privilegd")
    with pytest.raises(KeyError, match="privileged"):
        ObservationLayout(ObservationParams(groups=("proprio",))).values("privileged", None)
    row = TABLE[0]
    with pytest.raises(ValueError, match="propiro"):
        dataclasses.replace(row, group="propiro")
    with pytest.raises(ValueError, match="gyr"):
        dataclasses.replace(row, noise="gyr")
    with pytest.raises(ValueError, match="privileged"):  # the privileged group is exact
        dataclasses.replace(TABLE[-1], noise="gyro")
    with pytest.raises(ValueError, match="imu_on"):
        Field("proprio", "x", 1, "1", "a field with an unknown condition", lambda s: s, only_if="imu_on")
