"""The scenario's ``errors:`` block: how a real Phoebe differs from its URDF (issue 26).

Each source is drawn once per trial from the trial's ``calibration`` random stream (its own
SeedSequence stream, so the other noise sources draw what they drew before) and applied to the
simulated robot by :mod:`waiter_cli.sim.calibration`: the *true* robot differs, the software
keeps the nominal URDF and reads its sensors. Magnitudes are 1-sigma Gaussians (backlash: a
fixed dead band) from datasheets and calibration studies; see docs/fidelity.md, "Calibration
errors". ``scale`` (the block's) multiplies every source, each source's ``scale`` its own, and
``only`` keeps one source (the others drawn, then zeroed, so a source's values never depend on
which others are on): ``sweep_error_budget`` sweeps whole blocks ``{name, only, scale}``.

Whether a campaign applies the block is its profile's (``params.errors``: on in ``default``,
off in ``ideal`` and ``thesis``).
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from waiter_cli.config.base import Strict

SOURCES = ("camera_mount", "ptu", "arm_zero", "wheels", "lidar_mount", "gripper")


class _Source(Strict):
    scale: float = Field(1.0, ge=0, le=20, allow_inf_nan=False, description="factor on this source's magnitudes")


class CameraMount(_Source):
    """The Xtion's mount on the PTU bracket (its extrinsic): rotation and offset."""

    rot_deg: float = Field(0.4, ge=0, le=10, description="sigma of roll, pitch and yaw each (deg)")
    xyz_mm: float = Field(2.0, ge=0, le=50, description="sigma of x, y and z each (mm)")


class PTUErrors(_Source):
    """PTU-D46: the home (zero) offset of pan and tilt, and the gear backlash."""

    offset_deg: float = Field(0.15, ge=0, le=10, description="sigma of each axis' zero offset (deg)")
    backlash_deg: float = Field(0.05, ge=0, le=5, description="dead band of each axis (deg): the true angle "
                                "lags the command by half of it against the last direction of motion")


class ArmZero(_Source):
    """Each Cyton joint's zero offset (servo horn / encoder zero): true = encoder + offset."""

    offset_deg: float = Field(0.3, ge=0, le=10, description="sigma of each of the 14 joints' offset (deg)")


class Wheels(_Source):
    """The wheels' true radii and track against the nominal ones the odometry uses."""

    radius_pct: float = Field(0.3, ge=0, le=10, description="sigma of each wheel's radius error (%)")
    track_pct: float = Field(1.0, ge=0, le=10, description="sigma of the effective track (wheel separation) "
                             "error (%)")


class LidarMount(_Source):
    """The Hokuyo's mount yaw."""

    yaw_deg: float = Field(0.5, ge=0, le=10, description="sigma of the mount's yaw (deg)")


class GripperErrors(_Source):
    """Each gripper's finger position error (its opening's zero)."""

    finger_mm: float = Field(0.3, ge=0, le=5, description="sigma of each gripper's finger position error (mm)")


class ErrorBudget(Strict):
    name: str = Field("", description="a label (a sweep variant's folder name)")
    scale: float = Field(1.0, ge=0, le=20, allow_inf_nan=False, description="factor on every source")
    only: Literal["camera_mount", "ptu", "arm_zero", "wheels", "lidar_mount", "gripper"] | None = Field(
        None, description="apply this source alone (the error budget sweep)")
    camera_mount: CameraMount = CameraMount()
    ptu: PTUErrors = PTUErrors()
    arm_zero: ArmZero = ArmZero()
    wheels: Wheels = Wheels()
    lidar_mount: LidarMount = LidarMount()
    gripper: GripperErrors = GripperErrors()

    def factor(self, source: str) -> float:
        """The scale this source is drawn with: 0 when another source is ``only``."""
        if self.only is not None and self.only != source:
            return 0.0
        return self.scale * getattr(self, source).scale
