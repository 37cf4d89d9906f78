"""The navigation skill: ``drive`` returns the :class:`NavResult` of a drive that reached its
goal without a collision, else a ``Failure(stage, reason)`` (:mod:`waiter_cli.skills`).

``nav_failure`` is the one verdict rule for a drive (the navigation campaigns use it too):
any collision fails it with stage ``collision`` (a drive that went on after a contact
also names what stopped it), a goal not reached fails with the result's stage and reason.
"""

from __future__ import annotations

from waiter_cli.skills import Failure

from .navparams import NavParams, NavResult


def nav_failure(res: NavResult) -> Failure | None:
    """The Failure of a drive, or None if it reached its goal without a collision."""
    if res.collisions:
        return Failure("collision", f"{res.collisions} contact(s) with {','.join(res.collided_with)}" + (
            f"; then {res.stage}: {res.reason}" if not res.reached and res.stage != "collision" else ""))
    if not res.reached:
        return Failure(res.stage, res.reason)
    return None


def drive(sim, grid, params: NavParams, rngs: dict, start_guess, goal, held=()) -> NavResult | Failure:
    """Navigate ``sim``'s robot from ``start_guess`` to ``goal`` (x, y, yaw) on the map ``grid``
    with a :class:`.navigator.Navigator` (``rngs``, ``held``: as there). The client's physics
    settings are restored when it returns."""
    from .navigator import Navigator

    res = Navigator(sim, grid, params, rngs, start_guess, held=held).go_to(goal)
    return nav_failure(res) or res
