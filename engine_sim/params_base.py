"""The base of every parameter class: unknown keys are errors, not silently ignored values."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class StrictModel(BaseModel):
    """A pydantic model that rejects keys it does not define (``extra='forbid'``)."""

    model_config = ConfigDict(extra="forbid")
