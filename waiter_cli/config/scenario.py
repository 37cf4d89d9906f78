"""The scenario: which world, where the robot and the tray start, and the sensors' noise.

``scenarios/cafe.yaml`` is written once; variants say ``extends: cafe`` and override a
few keys (mappings merge key by key, anything else replaces).
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field, field_validator, model_serializer, model_validator

from waiter_cli.config.base import Strict
from waiter_cli.config.errors import ErrorBudget
from waiter_cli.config.load import Cup, check_load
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
    load: list[Cup] = Field(default_factory=list, description="cups and glasses standing on the tray (config/load.py)")

    @model_validator(mode="after")
    def _load_fits(self):
        check_load(self.load, self.model)
        return self

    @model_serializer(mode="wrap")
    def _unset_height_left_out(self, handler):
        out = handler(self)
        if self.table_height is None and isinstance(out, dict):
            out.pop("table_height", None)  # scenarios without it dump (and fingerprint) as before
        if not self.load and isinstance(out, dict):
            out.pop("load", None)  # an empty tray dumps (and fingerprints) as before
        return out


class DepthNoise(Strict):
    """Axial depth noise sigma(z) = scale * (sigma0 + k * (z - z0)^2) along the ray (the
    Kinect fit of Nguyen et al. 2012), plus optional disparity quantisation of the given
    step (m at 1 m depth, scaling with z^2). ``model: none`` = an exact depth image.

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


class XtionNoise(Strict):
    """A structured-light (PrimeSense: Kinect v1 / Xtion PRO LIVE) depth sensor; see
    :mod:`waiter_cli.sim.xtion` for the model and the published figures behind each default.

    Depth comes from the disparity d = f b / z between the IR camera and the projector
    (``baseline`` b along the optical x axis, projector at +b; ``focal_px`` f of the 640-px
    IR image), measured with noise ``disparity_sigma_px`` and quantised to 1/``subpixel``
    pixel; lateral noise shifts where each pixel samples the scene (``lateral_sigma_px``);
    pixels the projector cannot light (its shadow), pixels whose correlation window spans a
    depth edge and grazing surfaces return no depth, nor do depths outside
    [``min_range``, ``max_range``]. ``scale`` multiplies both noise sigmas (sweeps)."""

    model: Literal["xtion"] = "xtion"
    baseline: float = Field(0.075, gt=0, description="projector - IR camera distance (m), projector at +x")
    focal_px: float = Field(580.0, gt=0, description="IR camera focal length (px at 640 px width)")
    subpixel: int = Field(8, ge=1, description="disparity measured in steps of 1/subpixel px")
    disparity_sigma_px: float = Field(0.07, ge=0, description="disparity noise (px)")
    lateral_sigma_px: float = Field(0.8, ge=0, description="lateral (image-plane) noise at normal incidence (px)")
    edge_jump_px: float = Field(1.0, gt=0, description="disparity step between neighbours that is a depth edge (px)")
    edge_px: int = Field(2, ge=0, description="pixels within this many of a depth edge may drop out")
    edge_dropout: float = Field(0.6, ge=0, le=1, description="probability that such a pixel drops out")
    shadow: bool = Field(True, description="no depth where the projector's pattern does not reach")
    grazing_deg: tuple[float, float] = Field(
        (70.0, 85.0), description="incidence angles (deg) between which the dropout probability ramps 0 -> 1")
    min_range: float = Field(0.5, gt=0, description="nearer = no depth (m)")
    max_range: float = Field(5.0, gt=0, description="farther = no depth (m)")
    scale: float = Field(1.0, ge=0, allow_inf_nan=False, description="factor on both noise sigmas")

    @model_validator(mode="after")
    def _ranges(self):
        if self.min_range >= self.max_range:
            raise ValueError("min_range must be smaller than max_range")
        lo, hi = self.grazing_deg
        if not 0 <= lo < hi <= 90:
            raise ValueError("grazing_deg: expected 0 <= start < end <= 90")
        return self


NOISE_MODELS = {"none": DepthNoise, "axial_quadratic": DepthNoise, "xtion": XtionNoise}


class _NoiseTag(Strict):
    model: Literal["none", "axial_quadratic", "xtion"]


class CameraSetup(Strict):
    width: int = Field(640, ge=16, le=4096)
    height: int = Field(480, ge=12, le=4096)
    hfov: float = Field(1.01229, gt=0, lt=math.pi)
    near: float = Field(0.08, gt=0)
    far: float = Field(5.0, gt=0)
    noise: DepthNoise | XtionNoise = Field(
        default_factory=XtionNoise,
        description="model: xtion (default), axial_quadratic or none; a mapping without `model` is "
        "axial_quadratic if it names any of its parameters (YAML before xtion), else xtion")

    @field_validator("noise", mode="wrap")
    @classmethod
    def _choose_model(cls, v, handler):
        """A choice by ``model``, validated by that model's class (errors name its fields
        directly: ``noise.scale``, not ``noise.xtion.scale``)."""
        if not isinstance(v, dict):
            return handler(v)
        tag = v.get("model")
        if tag is None:
            tag = "axial_quadratic" if set(v) & {"sigma0", "k", "z0", "quantisation"} else "xtion"
        else:
            _NoiseTag.model_validate({"model": tag})
        own = NOISE_MODELS[tag]
        # a variant that switches model (``extends:`` merges mappings key by key) inherits the
        # base's other-model keys: those are dropped, any other unknown key stays an error
        foreign = {f for m in NOISE_MODELS.values() if m is not own for f in m.model_fields} - set(own.model_fields)
        return own.model_validate({**{k: x for k, x in v.items() if k not in foreign}, "model": tag})

    @model_validator(mode="after")
    def _clip(self):
        if self.near >= self.far:
            raise ValueError("near must be smaller than far")
        return self


class RangeNoise(Strict):
    """Range errors of the scanner. ``hokuyo`` (default): the thesis's Hokuyo (Table 4, accuracy
    +-40 mm, read as a 95 % bound: per-beam Gaussian sigma 0.02 m), no return where nothing is
    within range (+inf) and an invalid beam (NaN, REP 117) where the beam meets the surface more
    than ``max_incidence_deg`` from its normal (grazing hits) or its noisy range leaves
    [range_min, range_max]. ``gaussian``: the same noise, every hit returned, clipped to the range."""

    model: Literal["none", "gaussian", "hokuyo"] = "hokuyo"
    sigma: float = Field(0.02, ge=0, description="m; Table 4's +-40 mm accuracy as a 2-sigma bound")
    max_incidence_deg: float = Field(80.0, gt=0, le=90, description="hokuyo: hits at a larger angle from the "
                                     "surface normal return nothing (NaN)")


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
    """Each wheel's measured rotation is scaled by (1 + e), e ~ N(0, slip_sigma) per step (slip),
    and its travel by (1 + b), b ~ N(0, radius_sigma) drawn once per trial and wheel (a systematic
    wheel-radius error: tyre wear and load; uncalibrated radii are known to a few tenths of a per
    cent, Borenstein and Feng 1996)."""

    slip_sigma: float = Field(0.01, ge=0)
    radius_sigma: float = Field(0.005, ge=0, description="relative sigma of each wheel's radius error per trial")


class Sensors(Strict):
    camera: CameraSetup = CameraSetup()
    lidar: LidarSetup = LidarSetup()
    odometry: OdometryNoise = OdometryNoise()


class Physics(Strict):
    timestep: float = Field(1.0 / 240.0, gt=0, le=0.05)
    settle_s: float = Field(0.5, ge=0, description="simulated time to let the scene settle before a trial")


class GuestPoint(Strict):
    x: float
    y: float


class Guest(Strict):
    """One person: where they start, the route they walk (looped) and how fast they like to walk."""

    start: GuestPoint
    route: list[GuestPoint] = Field(min_length=1, description="waypoints walked in order, then again from the first")
    speed: float = Field(1.0, gt=0, le=2.0, description="preferred walking speed (m/s)")


class Guests(Strict):
    """People walking in the world (``sim/guests.py``): cylinders of ``radius`` and ``height``
    moved kinematically by a social force model (Helbing & Molnar 1995), reacting to each
    other, the robot and the furniture. ``people`` are given; ``count`` more are drawn per trial
    (the ``guests`` random stream): a start and ``waypoints`` route points on the free floor,
    straight legs clear of the furniture, at least ``clearance`` from the robot's start and
    goal, and a preferred speed uniform in ``speed``."""

    model: Literal["social_force"] = "social_force"
    count: int = Field(0, ge=0, le=30, description="random guests added to `people`")
    people: list[Guest] = Field(default_factory=list)
    radius: float = Field(0.25, gt=0.05, le=0.6)
    height: float = Field(1.7, gt=0.2, le=2.5)
    speed: tuple[float, float] = Field((0.8, 1.3), description="random guests' preferred speed range (m/s)")
    waypoints: int = Field(4, ge=1, le=20, description="route length of a random guest")
    clearance: float = Field(1.5, ge=0, description="random starts and waypoints keep this far from the robot's "
                             "start and goal (m)")

    @model_validator(mode="after")
    def _speeds(self):
        lo, hi = self.speed
        if not 0 < lo <= hi <= 2.0:
            raise ValueError("speed: expected 0 < min <= max <= 2.0 m/s")
        return self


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
    errors: ErrorBudget = Field(default_factory=ErrorBudget, description=(
        "calibration and actuation errors of the real robot (config/errors.py), applied when the profile says"))
    guests: Guests | None = Field(None, description="people walking in the world (none by default)")
    table_heights: dict[str, float] = Field(default_factory=dict, description=(
        "surface heights (m) of named world tables in this scenario instead of their table types' (e.g. the "
        "thesis's Gazebo tables, scenarios/cafe_thesis_gazebo.yaml); tray.table_height, if set, wins for the "
        "tray's table"))

    @field_validator("table_heights")
    @classmethod
    def _heights_in_range(cls, v):
        for name, h in v.items():
            if not 0.2 < h <= 1.5:
                raise ValueError(f"{name}: expected a surface height in (0.2, 1.5] m, got {h}")
        return v

    @model_serializer(mode="wrap")
    def _no_guests_left_out(self, handler):
        out = handler(self)
        if self.guests is None and isinstance(out, dict):
            out.pop("guests", None)  # scenarios without guests dump (and fingerprint) as before
        if not self.table_heights and isinstance(out, dict):
            out.pop("table_heights", None)  # likewise scenarios that keep their tables
        return out
