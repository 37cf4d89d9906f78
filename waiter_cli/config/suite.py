"""The suite file: a list of campaigns run into one results root, each with optional
``trials``, ``profile`` and ``expect`` overrides.

```yaml
name: smoke
description: a few trials of every campaign, for pull requests
campaigns:
  - perception                      # a name in campaigns/ or a path (relative to this file)
  - campaign: manipulation
    trials: 4                       # instead of the campaign's own count
    profile: thesis                 # as --profile: results go to manipulation-thesis/
    expect: ["pass_rate >= 0.5"]    # instead of the campaign's own expect: ([] drops them)
```
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import Field, field_validator

from waiter_cli.config.base import Strict
from waiter_cli.config.campaign import Expectation, parse_expectations
from waiter_cli.config.loader import Lines, read_yaml, validate


class SuiteEntry(Strict):
    campaign: str = Field(description="a campaign name in campaigns/, or a path (relative to the suite file)")
    trials: int | None = Field(None, ge=1, description="overrides the campaign's trials")
    profile: str | None = Field(None, description="overrides the campaign's profile (as --profile)")
    expect: list[Expectation] | None = Field(None, description="replaces the campaign's expect: list")


class Suite(Strict):
    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    description: str = ""
    campaigns: list[SuiteEntry] = Field(min_length=1)

    @field_validator("campaigns", mode="before")
    @classmethod
    def _names(cls, v: Any):
        """A bare name is an entry with no overrides."""
        if isinstance(v, list):
            return [{"campaign": e} if isinstance(e, str) else e for e in v]
        return v


def load_suite_file(path: Path) -> tuple[Suite, Lines]:
    """Read and validate a suite file; expectations are parsed here, so a mistake in one is
    ``suite.yaml:LINE: campaigns[i].expect[j]: expected ...`` (a UserError, exit 2)."""
    data, lines = read_yaml(path)
    entries = data.get("campaigns")
    if isinstance(entries, list):
        entries = list(entries)
        for i, e in enumerate(entries):
            if isinstance(e, dict) and e.get("expect") is not None:
                def where(j, i=i):
                    key = ("campaigns", i, "expect") if j is None else ("campaigns", i, "expect", j)
                    field = f"campaigns[{i}].expect" + ("" if j is None else f"[{j}]")
                    return f"{path}:{lines.get(key, lines.get(('campaigns', i), ''))}: {field}"

                entries[i] = {**e, "expect": parse_expectations(e["expect"], where)}
        data = {**data, "campaigns": entries}
    return validate(Suite, data, path, lines), lines
