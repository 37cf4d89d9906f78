"""waiter: thesis test campaigns of a dual-arm robotic waiter, rebuilt in PyBullet.

Python API (imported lazily, so ``waiter --help`` stays instant)::

    from waiter_cli import run_campaign, run_sweep, load_results, load_campaign
"""

from waiter_cli.version import __version__

__all__ = ["load_campaign", "load_results", "run_campaign", "run_sweep", "__version__"]


def __getattr__(name: str):
    if name in ("load_campaign", "load_results", "run_campaign", "run_sweep"):
        from waiter_cli import api

        return getattr(api, name)
    raise AttributeError(f"module 'waiter_cli' has no attribute {name!r}")
