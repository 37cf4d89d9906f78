"""waiter: thesis test campaigns of a dual-arm robotic waiter, rebuilt in PyBullet."""

__version__ = "0.1.0"
