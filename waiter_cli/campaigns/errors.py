"""Which profiles apply the scenario's calibration errors (issue 26), and the ``ideal`` profile.

``ideal`` is a kind's default profile on the perfect robot of the URDF (no ``errors:`` drawn),
kept as the baseline: its rows are the rows before the errors existed. ``thesis`` is what Gazebo
had: no calibration errors either. Every other profile (``default``, ``safe``, ``fast``) applies
the scenario's ``errors:`` block (``config/errors.py``) and may turn on what copes with it.
A kind's ``make_params`` calls ``with_errors`` first: the profile it builds from and the
``errors`` parameter (a campaign's own ``params.errors`` wins).
"""

from __future__ import annotations

from typing import Any

IDEAL = "ideal"
WITHOUT_ERRORS = ("ideal", "thesis")


def with_errors(profile: str, overrides: dict[str, Any], default: str = "default",
                off: dict[str, Any] | None = None) -> tuple[str, dict[str, Any]]:
    """(the profile to build from, the overrides with ``errors`` set by the profile); without
    errors, ``off`` (what copes with them, e.g. the pre-grasp look) is merged under the overrides."""
    from waiter_cli.config.loader import deep_merge

    on = profile not in WITHOUT_ERRORS
    base = {"errors": on, **({} if on else (off or {}))}
    return (default if profile == IDEAL else profile), deep_merge(base, overrides or {})


def profiles(names) -> tuple[str, ...]:
    """A kind's profiles with ``ideal`` added (after its default)."""
    names = tuple(names)
    return names[:1] + (IDEAL,) + names[1:]
