"""Calibration and actuation errors of a real Phoebe (issue 26): draw them, apply them.

``draw(budget, rng)`` draws every source of the scenario's ``errors:`` block
(:mod:`waiter_cli.config.errors`) in one fixed order (camera 6, PTU 2, arms 14, wheels 3,
LiDAR 1, grippers 2 standard normals), then scales each source, so a source's values never
depend on which others are on. ``apply(sim, cal)`` makes the simulated robot the *true* one:

- camera mount: the Xtion renders from ``xtion_optical_frame @ T_err`` (``SimWorld.camera_pose``);
- PTU: true angle = command + zero offset - backlash / 2 x (direction of the last move); the
  encoder reads the command (true - offset + backlash term), what ``Phoebe.ptu_angles`` returns;
- arms: true joint = encoder + zero offset (``set_arm_positions`` adds it, ``arm_positions``
  takes it off);
- grippers: each finger's true position = command + the gripper's error (opening and closing);
- wheels: the encoders' angles as a robot with true radii r (1 + e_l), r (1 + e_r) and track
  s (1 + e_t) reports them to odometry that assumes the nominal r and s;
- LiDAR: beams leave at the nominal angles + the mount's yaw (``SimWorld.lidar_pose``).

The software (kinematics, perception, planning, odometry, localisation) keeps the URDF. The
drawn values go into the trial's row (``columns``), the truth is for scoring only.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

SIDES = ("right", "left")


@dataclass
class Calibration:
    cam_rpy: np.ndarray            # rad (roll, pitch, yaw) of the mount error, optical frame
    cam_xyz: np.ndarray            # m
    ptu_offset: np.ndarray         # rad (pan, tilt)
    ptu_backlash: float            # rad, dead band of each axis
    arm_offset: dict[str, np.ndarray]  # side -> 7 rad
    wheel_radius: np.ndarray       # relative (left, right)
    track: float                   # relative
    lidar_yaw: float               # rad
    finger: dict[str, float]       # side -> m
    ptu_dir: list = field(default_factory=lambda: [1.0, 1.0])   # last direction of each PTU axis
    ptu_cmd: list = field(default_factory=lambda: [None, None])  # last command of each axis

    # ------------------------------------------------------------- the true robot
    @functools.cached_property
    def _cam_error(self) -> np.ndarray:
        """The camera mount's error as a transform (drawn once per trial, so built once)."""
        return _pose(self.cam_rpy, self.cam_xyz)

    @functools.cached_property
    def _lidar_error(self) -> np.ndarray:
        return _pose((0.0, 0.0, self.lidar_yaw), (0.0, 0.0, 0.0))

    def camera_true(self, T_link: np.ndarray) -> np.ndarray:
        """The camera's true pose from its URDF link pose."""
        return T_link @ self._cam_error

    def lidar_true(self, T_link: np.ndarray) -> np.ndarray:
        return T_link @ self._lidar_error

    def ptu_true(self, pan: float, tilt: float) -> tuple[float, float]:
        """Commanded -> true angles (updates the backlash's direction)."""
        out = []
        for i, c in enumerate((pan, tilt)):
            last = self.ptu_cmd[i]
            if last is not None and c != last:
                self.ptu_dir[i] = 1.0 if c > last else -1.0
            self.ptu_cmd[i] = c
            out.append(c + self.ptu_offset[i] - self.ptu_dir[i] * self.ptu_backlash / 2)
        return out[0], out[1]

    def ptu_encoder(self, pan: float, tilt: float) -> tuple[float, float]:
        """True -> what the encoders read."""
        return tuple(float(a - self.ptu_offset[i] + self.ptu_dir[i] * self.ptu_backlash / 2)
                     for i, a in enumerate((pan, tilt)))

    def wheel_encoder(self, left: float, right: float) -> tuple[float, float]:
        """The simulated wheels' angles as the odometry of the true robot sees them."""
        lt, rt = left / (1.0 + self.wheel_radius[0]), right / (1.0 + self.wheel_radius[1])
        mid, half = (lt + rt) / 2, (rt - lt) / 2 / (1.0 + self.track)
        return float(mid - half), float(mid + half)

    # ------------------------------------------------------------------ the row
    def columns(self) -> dict[str, float]:
        """The drawn values, ``err_*`` columns of the trial's row (deg, mm, %)."""
        d, r = math.degrees, lambda v: round(float(v), 4)
        m = {f"err_cam_{a}_deg": r(d(v)) for a, v in zip(("roll", "pitch", "yaw"), self.cam_rpy)}
        m.update({f"err_cam_{a}_mm": r(1000 * v) for a, v in zip("xyz", self.cam_xyz)})
        m.update({"err_pan_deg": r(d(self.ptu_offset[0])), "err_tilt_deg": r(d(self.ptu_offset[1])),
                  "err_ptu_backlash_deg": r(d(self.ptu_backlash))})
        for side in SIDES:
            m.update({f"err_{side}_j{j + 1}_deg": r(d(v)) for j, v in enumerate(self.arm_offset[side])})
        m.update({"err_wheel_left_pct": r(100 * self.wheel_radius[0]), "err_wheel_right_pct":
                  r(100 * self.wheel_radius[1]), "err_track_pct": r(100 * self.track),
                  "err_lidar_yaw_deg": r(d(self.lidar_yaw))})
        m.update({f"err_{side}_finger_mm": r(1000 * self.finger[side]) for side in SIDES})
        return m


def _pose(rpy, xyz) -> np.ndarray:
    import pybullet as p

    from waiter_cli.sim.camera import pose_matrix

    return pose_matrix(xyz, p.getQuaternionFromEuler([float(a) for a in rpy]))


def draw(budget, rng: np.random.Generator) -> Calibration:
    """One trial's errors from the scenario's ``errors`` block (fixed draw order, see above)."""
    z = rng.standard_normal(28)
    f = budget.factor
    rad = math.radians
    cam, ptu, arm, wh = budget.camera_mount, budget.ptu, budget.arm_zero, budget.wheels
    return Calibration(
        cam_rpy=z[0:3] * rad(cam.rot_deg) * f("camera_mount"),
        cam_xyz=z[3:6] * cam.xyz_mm / 1000 * f("camera_mount"),
        ptu_offset=z[6:8] * rad(ptu.offset_deg) * f("ptu"),
        ptu_backlash=rad(ptu.backlash_deg) * f("ptu"),
        arm_offset={"right": z[8:15] * rad(budget.arm_zero.offset_deg) * f("arm_zero"),
                    "left": z[15:22] * rad(arm.offset_deg) * f("arm_zero")},
        wheel_radius=z[22:24] * wh.radius_pct / 100 * f("wheels"),
        track=float(z[24] * wh.track_pct / 100 * f("wheels")),
        lidar_yaw=float(z[25] * rad(budget.lidar_mount.yaw_deg) * f("lidar_mount")),
        finger={"right": float(z[26] * budget.gripper.finger_mm / 1000 * f("gripper")),
                "left": float(z[27] * budget.gripper.finger_mm / 1000 * f("gripper"))},
    )


def apply(sim, cal: Calibration) -> Calibration:
    """Make ``sim``'s robot the true one (after ``build_world``): the PTU is put back at its
    commanded angles, now through the errors."""
    sim.calibration = cal
    robot = sim.robot
    pan, tilt = robot.ptu_angles()
    robot.calibration = cal
    robot.set_ptu(pan, tilt, reset=True)
    return cal


def apply_trial_errors(ctx, sim, on: bool, budget=None) -> dict[str, float]:
    """A kind's one hook: with ``on`` (the profile's ``errors``), draw the scenario's errors (or
    ``budget``'s: a campaign's own block, e.g. a sweep's) from the trial's ``calibration`` stream,
    apply them, and return the row's ``err_*`` columns."""
    if not on:
        return {}
    return apply(sim, draw(budget or sim.scenario.errors, ctx.rng("calibration"))).columns()
