"""Base class shared by every parameter model."""

from pydantic import BaseModel, ConfigDict


class StrictModel(BaseModel):
    """Frozen, closed parameter model: unknown keys are errors, values cannot be mutated after load."""

    model_config = ConfigDict(frozen=True, extra="forbid", use_attribute_docstrings=True)
