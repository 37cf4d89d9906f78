"""LookAtTheTray + DetectHandles, shared by the campaigns that start from perception.

``look_and_locate`` points the PTU, captures k readings (each the fusion of
``readings.frames`` depth frames of the still camera) with seeded noise, expresses
each cloud in base_footprint through the robot's own kinematics (Pinocchio, from the
measured PTU angles, not from ground truth), runs the handle pipeline and averages the k
estimates (found or not: the perception campaign scores both). ``perceive`` is the skill:
the same, or ``Failure("perception", ...)`` when the handles are not found.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from waiter_cli.skills import Failure


@dataclass
class Sensed:
    estimate: object  # perception.pipeline.HandleResult (averaged when k > 1)
    readings: list = field(default_factory=list)  # the k HandleResults
    points: np.ndarray | None = None  # the last cloud, in base_footprint
    timings: dict[str, float] = field(default_factory=dict)  # look_s, render_s, ..., <stage>_s


def look_and_locate(ctx, sim, camera_setup, pipeline, pan: float, tilt: float, settle_s: float) -> Sensed:
    from waiter_cli.kinematics.phoebe import shared_kinematics
    from waiter_cli.perception.fusion import fuse_depth
    from waiter_cli.perception.pipeline import average_readings, locate_handles
    from waiter_cli.sim.camera import DepthCamera, camera_pose_world, to_frame

    t0 = time.perf_counter()
    sim.robot.set_ptu(pan, tilt)
    sim.step_seconds(settle_s)
    t = {"look_s": time.perf_counter() - t0, "render_s": 0.0, "convert_s": 0.0, "transform_s": 0.0}
    kin = shared_kinematics()
    cam = DepthCamera(sim.client, camera_setup)
    cam_rng, ransac_rng = ctx.rng("camera"), ctx.rng("ransac")
    readings, points = [], None
    rd = pipeline.readings
    for _ in range(rd.k):
        frames = cam.capture_frames(camera_pose_world(sim), cam_rng, rd.frames, points=rd.frames == 1)
        t["render_s"] += sum(f.render_s for f in frames)
        t["convert_s"] += sum(f.convert_s for f in frames)
        t1 = time.perf_counter()
        if rd.frames == 1:
            cloud = frames[0].points
        else:
            cloud, _ = cam.cloud(fuse_depth([f.depth for f in frames], rd.min_valid))
        T_base_cam = kin.camera_pose(*sim.robot.ptu_angles())
        points = to_frame(cloud, T_base_cam)
        t["transform_s"] += time.perf_counter() - t1
        readings.append(locate_handles(points, pipeline, ransac_rng, T_base_cam[:3, 3]))
    est = average_readings(readings) if len(readings) > 1 else readings[0]
    for stage in est.timings_s:
        t[f"{stage}_s"] = sum(r.timings_s.get(stage, 0.0) for r in readings)
    return Sensed(est, readings, points, t)


def perceive(ctx, sim, camera_setup, pipeline, pan: float, tilt: float, settle_s: float) -> Sensed | Failure:
    """``look_and_locate``, or ``Failure("perception", "handles not found (<why>)")``."""
    sensed = look_and_locate(ctx, sim, camera_setup, pipeline, pan, tilt, settle_s)
    if not sensed.estimate.found:
        return Failure("perception", f"handles not found ({sensed.estimate.reason})")
    return sensed
