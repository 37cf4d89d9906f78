"""The one strict pydantic base every YAML model and parameter set derives from."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class Strict(BaseModel):
    """Unknown keys are errors (a typo in YAML is reported, never ignored)."""

    model_config = ConfigDict(extra="forbid")
