"""Build a scenario's world in a PyBullet client: floor, walls, furniture, Phoebe and the tray.

``build_world`` follows one fixed order (so a reader knows where things happen, and the
random draws never move): physics settings -> floor -> walls -> objects in file order ->
robot at its start pose + jitter -> tray on its table + jitter -> settle. With an ``rng``
it always draws six uniforms in [-1, 1): robot (x, y, yaw) then tray (x, y, yaw), scaled by
the scenario's jitter bounds, so turning one jitter on does not move the other.

Everything static has mass 0. A table is one multibody: base = foot, link 0 = column,
link 1 = top (so contacts tell which part was touched). The ``SimWorld`` ground-truth
helpers (``tray_pose``, ``handle_points_world``, ``handles_in_base``, ``table_pose``) are
for scoring only; a pipeline under test must use the sensors.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, field

import numpy as np
import pybullet as p

from waiter_cli.config.trays import TrayModel, tray_catalogue
from waiter_cli.config.scenario import Jitter, Scenario
from waiter_cli.config.world import Box, Cylinder, Table, World
from waiter_cli.sim.camera import pose_matrix
from waiter_cli.sim.lidar import mark_robot
from waiter_cli.sim.robot import Phoebe

FLOOR_THICKNESS = 0.1
FLOOR_MARGIN = 1.0
FLOOR_RGBA = (0.78, 0.78, 0.76, 1.0)
TRAY_DROP = 0.0005  # the tray starts this far above its table and settles onto it


def _yaw_quat(yaw: float):
    return p.getQuaternionFromEuler([0.0, 0.0, yaw])


def _box_shapes(client: int, half, rgba):
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(half), physicsClientId=client)
    vis = p.createVisualShape(p.GEOM_BOX, halfExtents=list(half), rgbaColor=list(rgba), physicsClientId=client)
    return col, vis


def _cylinder_shapes(client: int, radius: float, height: float, rgba):
    col = p.createCollisionShape(p.GEOM_CYLINDER, radius=radius, height=height, physicsClientId=client)
    vis = p.createVisualShape(p.GEOM_CYLINDER, radius=radius, length=height, rgbaColor=list(rgba),
                              physicsClientId=client)
    return col, vis


def _static_body(client: int, shapes, position, yaw: float = 0.0) -> int:
    col, vis = shapes
    return p.createMultiBody(0.0, col, vis, basePosition=list(position), baseOrientation=_yaw_quat(yaw),
                             physicsClientId=client)


def _table(client: int, obj: Table, world: World) -> int:
    tt = world.table_types[obj.type]
    foot_h = tt.foot[2]
    col_h = tt.height - tt.top_thickness - foot_h
    foot = _box_shapes(client, (tt.foot[0] / 2, tt.foot[1] / 2, foot_h / 2), tt.color)
    column = _box_shapes(client, (tt.column[0] / 2, tt.column[1] / 2, col_h / 2), tt.color)
    if tt.top == "round":
        top = _cylinder_shapes(client, tt.top_size[0] / 2, tt.top_thickness, tt.color)
    else:
        top = _box_shapes(client, (tt.top_size[0] / 2, tt.top_size[1] / 2, tt.top_thickness / 2), tt.color)
    # link positions are relative to the base (foot centre)
    col_z = foot_h / 2 + col_h / 2
    top_z = tt.height - tt.top_thickness / 2 - foot_h / 2
    return p.createMultiBody(
        0.0, foot[0], foot[1],
        basePosition=[obj.pose.x, obj.pose.y, obj.pose.z + foot_h / 2], baseOrientation=_yaw_quat(obj.pose.yaw),
        linkMasses=[0.0, 0.0], linkCollisionShapeIndices=[column[0], top[0]],
        linkVisualShapeIndices=[column[1], top[1]], linkPositions=[[0, 0, col_z], [0, 0, top_z]],
        linkOrientations=[[0, 0, 0, 1]] * 2, linkInertialFramePositions=[[0, 0, 0]] * 2,
        linkInertialFrameOrientations=[[0, 0, 0, 1]] * 2, linkParentIndices=[0, 0],
        linkJointTypes=[p.JOINT_FIXED] * 2, linkJointAxis=[[0, 0, 1]] * 2, physicsClientId=client)


def _build_static(client: int, world: World) -> dict[str, int]:
    bodies: dict[str, int] = {}
    (x0, x1), (y0, y1) = world.interior.x, world.interior.y
    t = world.walls.thickness if world.walls else 0.0
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    half = ((x1 - x0) / 2 + t + FLOOR_MARGIN, (y1 - y0) / 2 + t + FLOOR_MARGIN, FLOOR_THICKNESS / 2)
    bodies["floor"] = _static_body(client, _box_shapes(client, half, FLOOR_RGBA), (cx, cy, -FLOOR_THICKNESS / 2))
    if world.walls is not None:
        h, rgba = world.walls.height, world.walls.color
        lx, ly = (x1 - x0) / 2 + t, (y1 - y0) / 2   # x walls span the corners
        walls = {"wall_north": ((cx, y1 + t / 2, h / 2), (lx, t / 2, h / 2)),
                 "wall_south": ((cx, y0 - t / 2, h / 2), (lx, t / 2, h / 2)),
                 "wall_east": ((x1 + t / 2, cy, h / 2), (t / 2, ly, h / 2)),
                 "wall_west": ((x0 - t / 2, cy, h / 2), (t / 2, ly, h / 2))}
        for name, (pos, hext) in walls.items():
            bodies[name] = _static_body(client, _box_shapes(client, hext, rgba), pos)
    for obj in world.objects:
        if isinstance(obj, Table):
            bodies[obj.name] = _table(client, obj, world)
        elif isinstance(obj, Box):
            shapes = _box_shapes(client, [s / 2 for s in obj.size], obj.color)
            bodies[obj.name] = _static_body(client, shapes, (obj.pose.x, obj.pose.y, obj.pose.z), obj.pose.yaw)
        elif isinstance(obj, Cylinder):
            shapes = _cylinder_shapes(client, obj.radius, obj.height, obj.color)
            bodies[obj.name] = _static_body(client, shapes, (obj.pose.x, obj.pose.y, obj.pose.z), obj.pose.yaw)
    return bodies


def draw_jitter(rng: np.random.Generator | None, jitter: Jitter) -> tuple[float, float, float]:
    """(dx, dy, dyaw) uniform within the bounds; three draws whenever an rng is given."""
    if rng is None:
        if jitter.xy > 0 or jitter.yaw_deg > 0:
            raise ValueError("build_world: the scenario has jitter, an rng is needed")
        return 0.0, 0.0, 0.0
    u = rng.uniform(-1.0, 1.0, 3)
    return float(u[0] * jitter.xy), float(u[1] * jitter.xy), float(u[2] * math.radians(jitter.yaw_deg))


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


# simulated seconds stepped by every SimWorld of this process (the runner's ``sim_time_s``
# of kinds that do not report their own; reset per trial by ``runner.worker.run_one``)
SIMULATED = [0.0]


@dataclass
class SimWorld:
    client: int
    scenario: Scenario
    world: World
    bodies: dict[str, int]              # object name -> body id (floor, wall_*, tables, tray; not the robot)
    robot: Phoebe
    robot_start: tuple[float, float, float]   # start pose with jitter (x, y, yaw)
    tray_id: int | None = None
    tray_model: TrayModel | None = None      # the tray's catalogue entry
    tray_start: tuple[float, float, float] | None = None   # placed pose with jitter (before settling)
    names: dict[int, str] = field(default_factory=dict)     # body id -> name (robot included)
    # mechanisms that act at every physics step whoever steps (e.g. the gripper's finger
    # linkage, ``arm_exec.Executor.prepare_grippers``): name -> callable run before each step
    pre_step: dict = field(default_factory=dict)
    # observers called after each physics step (read-only, e.g. ``sim.recorder.Recorder``)
    post_step: dict = field(default_factory=dict)
    stage: str = ""   # what the trial is doing now (a pick stage), for recordings
    node: str = ""    # the behaviour tree's running leaf (integration), for recordings
    load: list = field(default_factory=list)  # the tray's cups (config.load.Cup; bodies cup_0, cup_1, ...)
    calibration: object = None  # sim.calibration.Calibration: the true robot's errors (None: the URDF's)
    dt: float = 0.0  # the physics time step of the step() running now (read once per call, for its hooks)

    # ---------------------------------------------------------------- stepping
    def step(self, n: int = 1) -> None:
        hooks, after = tuple(self.pre_step.values()), tuple(self.post_step.values())
        self.dt = p.getPhysicsEngineParameters(physicsClientId=self.client)["fixedTimeStep"]  # ~1.5 us
        for _ in range(int(n)):
            for h in hooks:
                h()
            p.stepSimulation(physicsClientId=self.client)
            for h in after:
                h()
        SIMULATED[0] += int(n) * self.dt

    def step_seconds(self, seconds: float) -> int:
        n = int(round(seconds / self.scenario.physics.timestep))
        self.step(n)
        return n

    @property
    def time_step(self) -> float:
        return self.scenario.physics.timestep

    @contextlib.contextmanager
    def preserved(self):
        """Restore the whole simulation state on exit (for tentative motions)."""
        sid = p.saveState(physicsClientId=self.client)
        try:
            yield
        finally:
            p.restoreState(stateId=sid, physicsClientId=self.client)
            p.removeState(sid, physicsClientId=self.client)

    # ------------------------------------------------ sensors of this scenario
    def make_camera(self, with_rgb: bool = False):
        from waiter_cli.sim.camera import DepthCamera

        return DepthCamera(self.client, self.scenario.sensors.camera, with_rgb)

    def make_lidar(self):
        from waiter_cli.sim.lidar import Lidar

        return Lidar(self.client, self.scenario.sensors.lidar, self.robot.body)

    def make_odometry(self, rng: np.random.Generator | None):
        """Wheel odometry started at the robot's actual pose and wheel angles."""
        from waiter_cli.sim.odometry import WheelOdometry
        from waiter_cli.sim.robot import WHEEL_RADIUS, WHEEL_SEPARATION

        return WheelOdometry.from_noise(self.scenario.sensors.odometry, rng, start=self.robot.base_pose(),
                                        wheel_angles=self.robot.wheel_angles(), radius=WHEEL_RADIUS,
                                        separation=WHEEL_SEPARATION)

    def camera_pose(self) -> np.ndarray:
        """Ground-truth 4x4 world pose of xtion_optical_frame (for rendering, not for pipelines)."""
        T = self.robot.link_pose("xtion_optical_frame")
        return T if self.calibration is None else self.calibration.camera_true(T)

    def lidar_pose(self) -> np.ndarray:
        T = self.robot.link_pose("hokuyo_link")
        return T if self.calibration is None else self.calibration.lidar_true(T)

    # ----------------------------------------------------- ground truth (scoring)
    def body_pose(self, body: int) -> np.ndarray:
        """4x4 world pose of a body's base LINK frame (not its centre of mass)."""
        pos, quat = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        T_com = pose_matrix(pos, quat)
        info = p.getDynamicsInfo(body, -1, physicsClientId=self.client)
        T_link_com = pose_matrix(info[3], info[4])
        return T_com @ np.linalg.inv(T_link_com)

    def robot_link_matrix(self, name: str) -> np.ndarray:
        return self.robot.link_pose(name)

    def base_matrix(self) -> np.ndarray:
        """Ground-truth 4x4 world pose of base_footprint."""
        return self.robot.link_pose("base_footprint")

    def tray_pose(self) -> np.ndarray:
        """4x4 world pose of the tray frame (centre of the bottom face)."""
        if self.tray_id is None:
            raise ValueError("this scenario has no tray")
        return self.body_pose(self.tray_id)

    def handle_points_world(self) -> dict[str, np.ndarray]:
        """The catalogue's handle reference points ({plus_x, minus_x}) at the tray's actual pose."""
        T = self.tray_pose()
        return {k: T[:3, :3] @ np.asarray(v, dtype=float) + T[:3, 3] for k, v in self.tray_model.handles.items()}

    def grasp_points_world(self) -> dict[str, np.ndarray]:
        T = self.tray_pose()
        return {k: T[:3, :3] @ np.asarray(v, dtype=float) + T[:3, 3] for k, v in self.tray_model.grasp.items()}

    def _left_right(self, pts: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        T_base = self.base_matrix()
        Rt, t = T_base[:3, :3].T, T_base[:3, 3]
        a, b = (Rt @ (pts[k] - t) for k in ("plus_x", "minus_x"))
        return {"left": a, "right": b} if a[1] >= b[1] else {"left": b, "right": a}

    def handles_in_base(self) -> dict[str, np.ndarray]:
        """Handle points in the robot's ground-truth base_footprint frame; left = larger y."""
        return self._left_right(self.handle_points_world())

    def grasps_in_base(self) -> dict[str, np.ndarray]:
        return self._left_right(self.grasp_points_world())

    def table_pose(self, name: str) -> np.ndarray:
        """4x4 world pose at the centre of the top surface of a table or box (yaw from the world)."""
        obj = self.world.object(name)
        T = np.eye(4)
        c, s = math.cos(obj.pose.yaw), math.sin(obj.pose.yaw)
        T[:2, :2] = [[c, -s], [s, c]]
        T[:3, 3] = (obj.pose.x, obj.pose.y, self.world.surface_height(name))
        return T

    def tray_on_table_height(self) -> float:
        """Expected z of the tray frame when it rests on its table."""
        return self.world.surface_height(self.scenario.tray.table)


def build_world(client: int, scenario: Scenario, world: World, rng: np.random.Generator | None = None,
                settle: bool = True) -> SimWorld:
    """Create the scene of ``scenario`` in ``client`` (an empty, configured client)."""
    p.setPhysicsEngineParameter(fixedTimeStep=scenario.physics.timestep, physicsClientId=client)
    if scenario.extra_objects:  # objects the scenario adds to its world, built like the world's own
        world = world.model_copy(update={"objects": list(world.objects) + list(scenario.extra_objects)})
    bodies = _build_static(client, world)

    rj = draw_jitter(rng, scenario.robot.start_jitter)
    tj = draw_jitter(rng, scenario.tray.jitter if scenario.tray else Jitter())
    st = scenario.robot.start
    start = (st.x + rj[0], st.y + rj[1], _wrap(st.yaw + rj[2]))
    robot = Phoebe.load(client, start, frozen_arms=scenario.robot.arms == "frozen")
    mark_robot(client, robot.body)
    robot.set_ptu(scenario.robot.ptu.pan, scenario.robot.ptu.tilt, reset=True)

    sim = SimWorld(client, scenario, world, bodies, robot, start)
    if scenario.tray is not None:
        info = tray_catalogue()[scenario.tray.model]
        tp = scenario.tray.pose
        tray_start = (tp.x + tj[0], tp.y + tj[1], _wrap(tp.yaw + tj[2]))
        z = world.surface_height(scenario.tray.table) + TRAY_DROP
        tray_id = p.loadURDF(str(info.urdf_path), [tray_start[0], tray_start[1], z],
                             _yaw_quat(tray_start[2]), physicsClientId=client)
        bodies["tray"] = tray_id
        sim.tray_id, sim.tray_model, sim.tray_start = tray_id, info, tray_start
        if scenario.tray.load:  # cups on the tray (sim/cups.py), settled with the scene
            from waiter_cli.sim.cups import add_cups

            add_cups(sim)
    sim.names = {bid: name for name, bid in bodies.items()}
    sim.names[robot.body] = "robot"
    from waiter_cli.sim.recorder import active

    if active() is not None:  # the trial's motion is recorded from here (waiter replay)
        active().attach(sim)
    if settle and scenario.physics.settle_s > 0:
        sim.step_seconds(scenario.physics.settle_s)
    return sim
