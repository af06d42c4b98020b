"""Parameters of the `terrain` stage: the four curriculum levels and their generation."""

from typing import Self

from pydantic import Field, model_validator

from pipeline.params.base import StrictModel

LEVEL_NAMES = ("flat", "gentle_slopes", "steep_slopes", "hills_rough")
"""Curriculum levels, easiest first. The same names are used in params, files and reports."""


class LevelParams(StrictModel):
    """Shape of one curriculum level. All components are summed into one heightfield."""

    slope_deg_min: float = Field(0.0, ge=0.0, le=30.0)
    """Smallest ramp angle, degrees. Ramps alternate up and down along the walking direction (+x)."""
    slope_deg_max: float = Field(0.0, ge=0.0, le=30.0)
    """Largest ramp angle, degrees (each ramp draws its angle uniformly in [min, max])."""
    ramp_length_min: float = Field(3.0, gt=0.0)
    """Shortest ramp, metres along x."""
    ramp_length_max: float = Field(6.0, gt=0.0)
    """Longest ramp, metres along x."""
    roughness: float = Field(0.0, ge=0.0, le=0.2)
    """Amplitude of the random bumps, metres: heights are uniform in [-roughness, +roughness]."""
    roughness_cell: float = Field(0.3, gt=0.0)
    """Horizontal spacing of the random bumps, metres (noise is drawn on this grid and interpolated)."""
    hill_amplitude: float = Field(0.0, ge=0.0, le=2.0)
    """Peak height of the rolling hills above their mean, metres."""
    hill_wavelength: float = Field(6.0, gt=0.0)
    """Wavelength of the rolling hills, metres."""

    @model_validator(mode="after")
    def _ranges_are_ordered(self) -> Self:
        if self.slope_deg_min > self.slope_deg_max:
            raise ValueError(f"slope_deg_min ({self.slope_deg_min}) must be <= slope_deg_max ({self.slope_deg_max})")
        if self.ramp_length_min > self.ramp_length_max:
            raise ValueError(
                f"ramp_length_min ({self.ramp_length_min}) must be <= ramp_length_max ({self.ramp_length_max})"
            )
        return self


class Levels(StrictModel):
    """The four curriculum levels of the seed document, easiest first."""

    flat: LevelParams = LevelParams()
    """Level 1: flat ground."""
    gentle_slopes: LevelParams = LevelParams(slope_deg_min=3.0, slope_deg_max=7.0, roughness=0.01)
    """Level 2: mild inclines and declines."""
    steep_slopes: LevelParams = LevelParams(slope_deg_min=9.0, slope_deg_max=14.0, roughness=0.015)
    """Level 3: steep inclines and declines."""
    hills_rough: LevelParams = LevelParams(hill_amplitude=0.3, hill_wavelength=6.0, roughness=0.03)
    """Level 4: rolling hills with irregular bumps."""

    def items(self) -> list[tuple[str, LevelParams]]:
        """(name, params) pairs in curriculum order."""
        return [(name, getattr(self, name)) for name in LEVEL_NAMES]


class TrainLevels(StrictModel):
    """Levels of the training terrains that differ from `levels`. A level given here replaces that whole level (its
    keys left out take their `LevelParams` defaults, as in `levels`) on the training terrains only; the evaluation
    terrains keep `levels`, so a policy trained on harder ground is still judged on the same ground."""

    flat: LevelParams | None = None
    """Level 1 of the training terrains; None: `levels.flat`."""
    gentle_slopes: LevelParams | None = None
    """Level 2 of the training terrains; None: `levels.gentle_slopes`."""
    steep_slopes: LevelParams | None = None
    """Level 3 of the training terrains; None: `levels.steep_slopes`."""
    hills_rough: LevelParams | None = None
    """Level 4 of the training terrains; None: `levels.hills_rough`."""

    def given(self) -> dict[str, LevelParams]:
        """The levels given, by name."""
        return {name: getattr(self, name) for name in LEVEL_NAMES if getattr(self, name) is not None}


class TerrainParams(StrictModel):
    """Curriculum terrain generation (stage `terrain`)."""

    seed: int = Field(0, ge=0)
    """Seed of the training terrains."""
    eval_seed: int = Field(1, ge=0)
    """Seed of the separately generated evaluation terrains (must differ from `seed`)."""
    length: float = Field(50.0, ge=4.0, le=500.0)
    """Extent along the walking direction (+x), metres. 50 m keeps a robot at 2 m/s on its level for 20 s."""
    width: float = Field(12.0, ge=2.0, le=100.0)
    """Extent across the walking direction (y), metres (a robot that drifts off the side falls)."""
    resolution: float = Field(0.1, ge=0.02, le=0.5)
    """Grid spacing of the heightfield, metres."""
    spawn_pad: float = Field(2.0, ge=1.0)
    """Length of the flat pad at the start (x = -length/2) where robots spawn, metres."""
    levels: Levels = Levels()
    """Shape of each curriculum level."""
    train_levels: TrainLevels = TrainLevels()
    """Levels of the training terrains only (default: none, both splits use `levels`)."""

    def training_levels(self) -> Levels:
        """The levels of the training terrains: `levels` with `train_levels` in place."""
        return self.levels.model_copy(update=self.train_levels.given())

    @model_validator(mode="after")
    def _consistent(self) -> Self:
        if self.seed == self.eval_seed:
            raise ValueError(f"eval_seed must differ from seed (both are {self.seed})")
        if self.spawn_pad >= self.length / 2:
            raise ValueError(f"spawn_pad ({self.spawn_pad}) must be shorter than half the length ({self.length / 2})")
        return self
