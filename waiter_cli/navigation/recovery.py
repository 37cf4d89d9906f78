"""The navigator's recovery behaviour (move_base / nav2 style), a mixin of
:class:`.navigator.Navigator`: stop, back up straight while the footprint behind stays free
on the costmap, reset the obstacle layers beyond ``recovery_keep_m``, rotate once in place
if the footprint is free all round. The caller then replans with a wider inflation."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .costmap import Costmap
from .dwa import angle_diff


_AHEAD_X = 0.1  # m: the footprint is widest at x = 0.045 (+ 1 cm padding, + a cell's half diagonal)


def _without_ahead(cm: Costmap, est) -> Costmap:
    """``cm`` with the costs of the cells ahead of ``_AHEAD_X`` (robot frame) set free."""
    H, W = cm.costs.shape
    res = cm.resolution
    xs = cm.origin[0] + (np.arange(W) + 0.5) * res - est[0]
    ys = cm.origin[1] + (np.arange(H) + 0.5) * res - est[1]
    ahead = math.cos(est[2]) * xs[None, :] + math.sin(est[2]) * ys[:, None] > _AHEAD_X
    return dataclasses.replace(cm, costs=np.where(ahead, np.uint8(0), cm.costs))


class RecoveryMixin:
    def _step_sensing(self, v: float, w: float, goal) -> np.ndarray:
        """One control period with a fixed command, then sensing and costmap updates."""
        self._actuate(v, w, 1.0 / self.p.controller_hz)
        self._cycle += 1
        e = self._sense(self._cycle, goal)
        self._update_costmaps(self._cycle, e)
        self.est_log.append(e)
        return e

    def free_behind(self, est, cm: Costmap | None = None) -> float:
        """How far the robot can reverse straight from ``est`` with its (padded) footprint
        free on the local costmap, up to ``backup_m + backup_margin`` (the LiDAR and the
        camera look forward: behind the robot the costmap holds what was seen before).

        Cells ahead of the footprint's widest point (robot frame x > ``_AHEAD_X``) are left
        out: reversing straight moves every such point forwards in the robot frame, away from
        the outline, so they can only be touched already (LiDAR noise smearing the obstacle
        the robot stopped in front of onto the padded outline), never hit."""
        p = self.p
        cm = _without_ahead(cm if cm is not None else self.local_costmap(est), est)
        step = 0.5 * cm.resolution
        ds = np.arange(0.0, p.backup_m + p.backup_margin + 1e-9, step)
        c, s = math.cos(est[2]), math.sin(est[2])
        poses = np.stack([est[0] - ds * c, est[1] - ds * s, np.full_like(ds, est[2])], -1)
        legal, _ = self.dwa.evaluate(poses, cm)
        bad = np.flatnonzero(~legal)
        return float(ds[-1] if len(bad) == 0 else (ds[bad[0] - 1] if bad[0] > 0 else 0.0))

    def _backup(self, goal) -> float:
        """Back-up recovery: reverse slowly by up to ``backup_m`` while the footprint behind
        stays ``backup_margin`` clear (re-checked every period). Returns the distance."""
        p = self.p
        start = self.last_pose.copy()
        target = min(p.backup_m, self.free_behind(start) - p.backup_margin)
        if target < 0.03:
            self.log("back-up: no room behind")
            return 0.0
        travelled = 0.0
        while travelled < target - 0.005 and self.t <= p.timeout_s and self._contact_t < p.abort_contact_s:
            est = self.last_pose
            if self.free_behind(est) - p.backup_margin < min(0.02, target - travelled):
                break
            # slow down for the last centimetres (the command ramps at acc_x)
            v = min(p.backup_speed, max(0.03, 2.0 * (target - travelled)))
            est = self._step_sensing(-v, 0.0, goal)
            travelled = float(np.hypot(*(est[:2] - start[:2])))
        self.stop(0.3)
        e = self._sense(self._cycle, goal)
        travelled = float(np.hypot(*(e[:2] - start[:2])))
        self.backed_up_m += travelled
        self.log(f"back-up: reversed {travelled:.3f} m (room {target:.3f} m)")
        return travelled

    def _recover(self, goal) -> bool:
        """move_base-style recovery: stop, back up (if the rear is free), conservative reset of
        the obstacle layers beyond ``recovery_keep_m``, then an in-place rotation (one turn,
        the camera re-sees the surroundings) if the footprint stays free while turning.
        Returns True if the robot moved (backed up or rotated)."""
        self.stop(0.3)
        est = self._sense(self._cycle, goal)
        backed = self._backup(goal)
        est = self.last_pose
        H, W = self.static.shape
        rr, cc = np.mgrid[0:H, 0:W]
        res = self.static.resolution
        x = self.static.origin[0] + (cc + 0.5) * res
        y = self.static.origin[1] + (rr + 0.5) * res
        far = np.hypot(x - est[0], y - est[1]) > self.p.recovery_keep_m
        self.lidar_layer.obstacles &= ~far
        self.cam_layer &= ~far
        cm = self.local_costmap(est)
        poses = np.array([[est[0], est[1], est[2] + a] for a in np.linspace(0, 2 * np.pi, 48)])
        legal, _ = self.dwa.evaluate(poses, cm)
        if not legal.all():
            self.log("rotate recovery: footprint not free")
            return backed > 0.0
        turned, last = 0.0, est[2]
        while turned < 2 * np.pi - 0.1 and self.t <= self.p.timeout_s:
            e = self._step_sensing(0.0, min(self.p.max_rot, 1.0), None)
            turned += abs(float(angle_diff(e[2], last)))
            last = e[2]
        self.stop(0.3)
        self._sense(self._cycle, goal)
        self.log("rotate recovery: one turn")
        return True
