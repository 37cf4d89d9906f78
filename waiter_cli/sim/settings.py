"""Temporary physics parameters of a client, restored on exit.

``with PhysicsSettings(client, solver_iterations=10) as ps: ps.set_time_step(1 / 30)``: on
entry the client's fixed time step and solver iterations are saved (and the solver
iterations set if given); inside, ``set_time_step`` changes the step; on exit, also on an
exception, both are what they were on entry. Used by the navigator while it drives.
"""

from __future__ import annotations

import pybullet as p

SAVED = ("fixedTimeStep", "numSolverIterations")  # the parameters saved and restored


def physics_parameters(client: int) -> dict:
    """The client's fixed time step and solver iterations (``getPhysicsEngineParameters``)."""
    prm = p.getPhysicsEngineParameters(physicsClientId=client)
    return {k: prm[k] for k in SAVED}


class PhysicsSettings:
    def __init__(self, client: int, solver_iterations: int | None = None):
        """``solver_iterations``: set on entry (None or 0: the client's own)."""
        self.client = client
        self.solver_iterations = solver_iterations
        self.time_step: float | None = None  # the step in use (inside the context)
        self._saved: dict | None = None

    def __enter__(self) -> PhysicsSettings:
        if self._saved is not None:
            raise RuntimeError("PhysicsSettings is already entered")
        self._saved = physics_parameters(self.client)
        self.time_step = self._saved["fixedTimeStep"]
        if self.solver_iterations:
            p.setPhysicsEngineParameter(numSolverIterations=int(self.solver_iterations), physicsClientId=self.client)
        return self

    def set_time_step(self, dt: float) -> None:
        """Run the physics at ``dt`` (only inside the context; no call if unchanged)."""
        if self._saved is None:
            raise RuntimeError("PhysicsSettings.set_time_step outside its with-block")
        if dt != self.time_step:
            p.setPhysicsEngineParameter(fixedTimeStep=float(dt), physicsClientId=self.client)
            self.time_step = dt

    def __exit__(self, *exc) -> None:
        saved, self._saved, self.time_step = self._saved, None, None
        if saved is None or not p.isConnected(physicsClientId=self.client):
            return
        now = physics_parameters(self.client)
        changed = {k: v for k, v in saved.items() if now[k] != v}
        if changed:
            p.setPhysicsEngineParameter(**changed, physicsClientId=self.client)
