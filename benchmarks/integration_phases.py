"""Where one integration trial's CPU goes: per behaviour-tree node and per cost centre.

    python benchmarks/integration_phases.py [--campaign integration] [--trial 0] [--profile default]
                                            [--set carry.solver_iterations=50 ...] [--cprofile 25]

Runs trial ``--trial`` of the campaign in this process (the campaign's seed, so the same trial
as ``waiter run trial``) and measures CPU time (``time.process_time``: the figure that does not
depend on what else the machine runs) and simulated time:

* per BT node: the value of ``SimWorld.node`` that the recorder uses (``""``: building the world
  and reading the map before the first leaf; the last leaf keeps the scoring after the tree);
* per cost centre, exclusive (a centre called inside another is counted in the inner one):
  ``physics`` (stepSimulation of the trial's client), ``render`` (getCameraImage), ``lidar``
  (rayTestBatch), ``contacts`` (contact queries on the trial's client), ``scene`` (every call
  on another client: the planning scene's collision checks), ``costmap``
  (``SensingMixin._update_costmaps``), ``ik`` (``ArmModel._solve``), ``ompl`` (the pick's
  ``plan`` minus its scene checks and IK), ``python`` (the rest: the node's CPU minus its
  centres).

Simulated time per node: the trial client's physics steps times its fixed time step at each step
(tracked from ``setPhysicsEngineParameter``). ``--cprofile N`` also prints cProfile's top N
functions by internal time (cProfile's own overhead inflates the trial ~1.5-2x; the table above
is measured with light wrappers, ~2 us per wrapped call).
"""

from __future__ import annotations

import argparse
import collections
import cProfile
import io
import pstats
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from integration import _set as set_override  # noqa: E402  (the --set rule of benchmarks/integration.py)

CENTRES = ("physics", "render", "lidar", "contacts", "scene", "costmap", "ik", "ompl", "python")
PB_CALLS = {"stepSimulation": "physics", "getCameraImage": "render", "rayTestBatch": "lidar",
            "getContactPoints": "contacts", "getClosestPoints": "contacts", "performCollisionDetection": "contacts",
            "resetJointStatesMultiDof": "contacts", "resetJointState": "contacts",
            "resetBasePositionAndOrientation": "contacts"}


class Meter:
    """Exclusive CPU per (node, centre), simulated seconds per node."""

    def __init__(self):
        self.cpu = collections.defaultdict(float)       # (node, centre) -> s
        self.node_cpu = collections.defaultdict(float)  # node -> s
        self.sim = collections.defaultdict(float)       # node -> simulated s
        self.calls = collections.defaultdict(int)
        self.node, self.client = "", None
        self._since = time.process_time()
        self._stack: list[list[float]] = []  # [child seconds] per open centre
        self.dt: dict[int, float] = {}

    def set_node(self, sim, value: str) -> None:
        now = time.process_time()
        self.node_cpu[self.node] += now - self._since
        self._since, self.node = now, value
        self.client = sim.client

    def wrap(self, fn, centre_of):
        meter = self

        def timed(*a, **kw):
            centre = centre_of(kw)
            meter._stack.append([0.0])
            t0 = time.process_time()
            try:
                return fn(*a, **kw)
            finally:
                el = time.process_time() - t0
                child = meter._stack.pop()[0]
                meter.cpu[(meter.node, centre)] += el - child
                meter.calls[centre] += 1
                if meter._stack:
                    meter._stack[-1][0] += el
        return timed

    def finish(self) -> None:
        self.set_node(type("S", (), {"client": self.client})(), self.node)


def install(meter: Meter) -> None:
    import pybullet

    from waiter_cli.manipulation import kinematics, pick
    from waiter_cli.navigation import sensing
    from waiter_cli.sim.world import SimWorld

    def pb_centre(name):
        own = PB_CALLS[name]

        def centre_of(kw):
            cid = kw.get("physicsClientId", 0)
            return own if (own in ("render", "lidar") or cid == meter.client) else "scene"
        return centre_of

    for name in PB_CALLS:
        setattr(pybullet, name, meter.wrap(getattr(pybullet, name), pb_centre(name)))
    step = pybullet.stepSimulation

    def stepped(*a, **kw):
        cid = kw.get("physicsClientId", 0)
        if cid == meter.client:
            meter.sim[meter.node] += meter.dt.get(cid, 1 / 240)
        return step(*a, **kw)
    pybullet.stepSimulation = stepped
    setp = pybullet.setPhysicsEngineParameter

    def set_params(*a, **kw):
        if "fixedTimeStep" in kw:
            meter.dt[kw.get("physicsClientId", 0)] = float(kw["fixedTimeStep"])
        return setp(*a, **kw)
    pybullet.setPhysicsEngineParameter = set_params
    sensing.SensingMixin._update_costmaps = meter.wrap(sensing.SensingMixin._update_costmaps, lambda kw: "costmap")
    kinematics.ArmModel._solve = meter.wrap(kinematics.ArmModel._solve, lambda kw: "ik")
    pick.plan = meter.wrap(pick.plan, lambda kw: "ompl")

    def get_node(self):
        return self.__dict__.get("_node", "")

    def set_node(self, value):
        self.__dict__["_node"] = value
        meter.set_node(self, value)
    SimWorld.node = property(get_node, set_node)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--campaign", default="integration")
    ap.add_argument("--trial", type=int, default=0)
    ap.add_argument("--profile", default=None)
    ap.add_argument("--set", action="append", default=[], help="params override, e.g. carry.solver_iterations=50")
    ap.add_argument("--cprofile", type=int, default=0, help="also print cProfile's top N functions")
    a = ap.parse_args()
    from waiter_cli.campaigns.base import TrialContext
    from waiter_cli.campaigns.loading import load_campaign
    from waiter_cli.campaigns.registry import get_kind
    from waiter_cli.runner.worker import make_row, quiet_fds

    ref = a.campaign
    if a.set:  # a copy of the campaign with the overrides (scenarios are found by name)
        import tempfile
        from pathlib import Path

        import yaml

        from waiter_cli.campaigns.loading import find_file

        camp = yaml.safe_load(Path(find_file(a.campaign, "campaigns", "campaign")).read_text())
        for item in a.set:
            set_override(camp.setdefault("params", {}), item)
        ref = str(Path(tempfile.mkdtemp(prefix="phases_")) / f"{camp['name']}.yaml")
        Path(ref).write_text(yaml.safe_dump(camp, sort_keys=False))
    resolved = load_campaign(ref, trials=a.trial + 1, profile=a.profile)
    kind = get_kind(resolved.campaign.kind)
    meter = Meter()
    install(meter)
    prof = cProfile.Profile() if a.cprofile else None
    with quiet_fds():
        c0 = time.process_time()
        meter._since = c0
        if prof:
            prof.enable()
        result = kind.run_trial(TrialContext(a.trial, resolved.campaign.seed, resolved))
        if prof:
            prof.disable()
        cpu = time.process_time() - c0
    meter.finish()
    row = make_row(a.trial, resolved.campaign.seed, result, 0.0)
    nodes = list(meter.node_cpu)
    print(f"{'node':<24} {'sim_s':>7} {'cpu_s':>7} {'sim/cpu':>7} " + " ".join(f"{c:>8}" for c in CENTRES))
    tot = collections.defaultdict(float)
    for n in nodes + ["(all)"]:
        if n == "(all)":
            ncpu, nsim = cpu, sum(meter.sim.values())
            cs = dict(tot)
        else:
            ncpu, nsim = meter.node_cpu[n], meter.sim[n]
            cs = {c: meter.cpu.get((n, c), 0.0) for c in CENTRES[:-1]}
            cs["python"] = ncpu - sum(cs.values())
            for c, v in cs.items():
                tot[c] += v
        print(f"{n or '(build)':<24} {nsim:7.1f} {ncpu:7.2f} {nsim / ncpu if ncpu else 0:7.2f} "
              + " ".join(f"{cs.get(c, 0.0):8.2f}" for c in CENTRES))
    print("calls: " + ", ".join(f"{c} {meter.calls[c]}" for c in CENTRES[:-1]))

    print(f"trial {a.trial}: {row['status']} {row.get('failure_stage', '')} {row.get('failure_reason', '')}; "
          f"sim_time_s {row.get('sim_time_s')} trial_cpu_s {cpu:.2f} (sim/cpu {float(row.get('sim_time_s') or 0) / cpu:.2f}); "
          f"tilt {row.get('carry_max_tilt_deg')} deg, slip {row.get('tray_slip_mm')} mm, "
          f"place {row.get('place_error_mm')} mm, collisions {row.get('collisions')}")
    if prof:
        s = io.StringIO()
        pstats.Stats(prof, stream=s).sort_stats("tottime").print_stats(a.cprofile)
        print(s.getvalue())


if __name__ == "__main__":
    main()
