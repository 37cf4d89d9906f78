"""The scenario: which world, where the robot and the tray start, and the sensors' noise.

``scenarios/cafe.yaml`` is written once; variants say ``extends: cafe`` and override a
few keys (mappings merge key by key, anything else replaces).
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field, model_serializer, model_validator

from waiter_cli.config.base import Strict
from waiter_cli.config.world import WorldObject


class Pose2D(Strict):
    x: float
    y: float
    yaw: float = 0.0


class Jitter(Strict):
    """Uniform random offsets drawn per trial: x, y in [-xy, xy] m, yaw in [-yaw_deg, yaw_deg]."""

    xy: float = Field(0.0, ge=0)
    yaw_deg: float = Field(0.0, ge=0)


class PTU(Strict):
    pan: float = 0.0
    tilt: float = 0.0


class RobotSetup(Strict):
    model: str = "phoebe"
    start: Pose2D = Pose2D(x=2.0, y=5.38, yaw=math.pi / 2)
    start_jitter: Jitter = Jitter()
    ptu: PTU = PTU()
    arms: Literal["active", "frozen"] = Field(
        "active", description="frozen: arms rigid in their folded pose (links merged, ~8x cheaper physics; for campaigns "
        "that never move them, e.g. navigation)")


class TraySetup(Strict):
    model: str = "tray1"
    table: str = Field("tray_table", description="name of the world table or box the tray stands on")
    pose: Pose2D = Pose2D(x=2.0, y=5.95, yaw=0.0)
    jitter: Jitter = Jitter()
    table_height: float | None = Field(None, gt=0.2, le=1.5, description=(
        "surface height (m) of the tray's table in this scenario instead of its table type's: a variant of the "
        "table for workspace studies (the robot's map has the same table)"))

    @model_serializer(mode="wrap")
    def _unset_height_left_out(self, handler):
        out = handler(self)
        if self.table_height is None and isinstance(out, dict):
            out.pop("table_height", None)  # scenarios without it dump (and fingerprint) as before
        return out


class DepthNoise(Strict):
    """Axial depth noise sigma(z) = scale * (sigma0 + k * (z - z0)^2) along the ray (Kinect/Xtion
    class), plus optional disparity quantisation of the given step (m at 1 m depth, scaling with z^2).

    ``scale`` multiplies the whole sigma (for sweeps: ``scenario.sensors.camera.noise.scale``);
    at its default 1.0 it is left out of dumps, so campaign.yaml and the fingerprint of every
    scenario that does not set it are as before (and the rows: x * 1.0 is x)."""

    model: Literal["none", "axial_quadratic"] = "axial_quadratic"
    sigma0: float = Field(0.0012, ge=0)
    k: float = Field(0.0019, ge=0)
    z0: float = 0.4
    quantisation: float = Field(0.0, ge=0)
    scale: float = Field(1.0, ge=0, allow_inf_nan=False, description="factor on sigma (sigma0 and k together)")

    @model_serializer(mode="wrap")
    def _unit_scale_left_out(self, handler):
        out = handler(self)
        if self.scale == 1.0 and isinstance(out, dict):
            out.pop("scale", None)
        return out


class CameraSetup(Strict):
    width: int = Field(640, ge=16, le=4096)
    height: int = Field(480, ge=12, le=4096)
    hfov: float = Field(1.01229, gt=0, lt=math.pi)
    near: float = Field(0.08, gt=0)
    far: float = Field(5.0, gt=0)
    noise: DepthNoise = DepthNoise()

    @model_validator(mode="after")
    def _clip(self):
        if self.near >= self.far:
            raise ValueError("near must be smaller than far")
        return self


class RangeNoise(Strict):
    model: Literal["none", "gaussian"] = "gaussian"
    sigma: float = Field(0.01, ge=0, description="m; the datasheet's +-40 mm accuracy is about 3-4 sigma")


class LidarSetup(Strict):
    beams: int = Field(1081, ge=3)
    fov_deg: float = Field(270.0, gt=0, le=360)
    range_min: float = Field(0.05, gt=0)
    range_max: float = Field(30.0, gt=0)
    period_s: float = Field(0.025, gt=0)
    noise: RangeNoise = RangeNoise()

    @model_validator(mode="after")
    def _ranges(self):
        if self.range_min >= self.range_max:
            raise ValueError("range_min must be smaller than range_max")
        return self


class OdometryNoise(Strict):
    """Each wheel's measured rotation is scaled by (1 + e), e ~ N(0, slip_sigma) per step."""

    slip_sigma: float = Field(0.01, ge=0)


class Sensors(Strict):
    camera: CameraSetup = CameraSetup()
    lidar: LidarSetup = LidarSetup()
    odometry: OdometryNoise = OdometryNoise()


class Physics(Strict):
    timestep: float = Field(1.0 / 240.0, gt=0, le=0.05)
    settle_s: float = Field(0.5, ge=0, description="simulated time to let the scene settle before a trial")


class Scenario(Strict):
    name: str
    description: str = ""
    extends: str | None = None
    world: str = "cafe"
    robot: RobotSetup = RobotSetup()
    tray: TraySetup | None = TraySetup()
    sensors: Sensors = Sensors()
    physics: Physics = Physics()
    extra_objects: list[WorldObject] = Field(default_factory=list, description=(
        "objects this scenario adds to its world (e.g. an obstacle that is not in the map)"))
