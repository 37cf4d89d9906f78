"""A fresh PyBullet client per use: DIRECT by default, deterministic settings, always disconnected.

Every PyBullet call in ``waiter_cli.sim`` passes ``physicsClientId`` explicitly; there is no
module-level client, so several clients can live in one process (e.g. a planning client).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import pybullet as p

GRAVITY = -9.81


def connect(gui: bool = False, timestep: float = 1.0 / 240.0) -> int:
    """Connect a new client and configure it; the caller disconnects (prefer ``open_client``)."""
    client = p.connect(p.GUI if gui else p.DIRECT)
    if client < 0:
        raise RuntimeError("pybullet: could not connect a physics client")
    configure(client, timestep)
    if gui:
        p.configureDebugVisualizer(p.COV_ENABLE_GUI, 0, physicsClientId=client)
    return client


def configure(client: int, timestep: float = 1.0 / 240.0) -> None:
    """Gravity, fixed time step and settings that make runs repeat bit for bit."""
    p.resetSimulation(physicsClientId=client)
    p.setGravity(0.0, 0.0, GRAVITY, physicsClientId=client)
    p.setRealTimeSimulation(0, physicsClientId=client)
    p.setPhysicsEngineParameter(fixedTimeStep=timestep, numSubSteps=0, numSolverIterations=50,
                                deterministicOverlappingPairs=1, enableFileCaching=0,
                                physicsClientId=client)


@contextlib.contextmanager
def open_client(gui: bool = False, timestep: float = 1.0 / 240.0) -> Iterator[int]:
    """``with open_client() as client:`` a configured client id, disconnected at exit."""
    client = connect(gui, timestep)
    try:
        yield client
    finally:
        if p.isConnected(physicsClientId=client):
            p.disconnect(physicsClientId=client)
