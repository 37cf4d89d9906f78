"""The campaign file: which kind of test, on which scenario, how many trials, which seed."""

from __future__ import annotations

from typing import Any

from pydantic import Field

from waiter_cli.config.base import Strict


class Campaign(Strict):
    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$", description="also the results folder name")
    kind: str
    description: str = ""
    scenario: str | dict[str, Any] = Field(
        "cafe", description="a scenario name from scenarios/, a path, or an inline scenario mapping")
    trials: int = Field(ge=1)
    seed: int = Field(0, ge=0)
    profile: str | None = Field(None, description="the kind's named parameter set, e.g. thesis or default")
    params: dict[str, Any] = Field(default_factory=dict, description="kind-specific parameters")
    trial_timeout_s: float = Field(900.0, gt=0)
    keep_artifacts: int = Field(3, ge=0, description="trials (from 0) whose clouds/paths are kept for plots")
