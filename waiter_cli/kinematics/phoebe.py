"""Forward kinematics of Phoebe (pure Pinocchio, no PyBullet).

All poses are 4x4 homogeneous matrices expressed in ``base_footprint`` (x forward,
y left, z up). The model is ``robot_models/phoebe.urdf`` loaded with a fixed base.

Mirror convention
-----------------
The thesis commands the left arm with ``mirror_right_to_left(q_right)`` =
``[-r1, r2, -r3, r4, -r5, r6, -r7]``. The URDF's left chain is the right chain reflected
in the arm-local x axis (see the URDF header), so for every arm link::

    T_left(mirror_right_to_left(q)) = S @ T_right(q) @ M

with ``S = diag(1, -1, 1, 1)`` (reflection of the base across its xz-plane, y -> -y) and
``M = diag(-1, 1, 1, 1)`` (the matching reflection of the link's own x axis). ``S R M``
is again a proper rotation: the mirrored frame's y and z axes are the reflections of
the original ones and its x axis is the negated reflection (for the end effector:
approach direction z and finger-slide-perpendicular y mirror, the finger closing axis
x flips so the frame stays right-handed). ``mirror_pose`` implements exactly this.
"""

from __future__ import annotations

import contextlib
import functools

from pathlib import Path

import numpy as np
import pinocchio as pin

from waiter_cli.paths import robot_models_dir

ARM_JOINT_SUFFIXES = (
    "shoulder_roll", "shoulder_pitch", "shoulder_yaw", "elbow_pitch",
    "elbow_yaw", "wrist_pitch", "wrist_roll",
)
ARM_JOINTS: dict[str, list[str]] = {
    side: [f"{side}_arm_{s}_joint" for s in ARM_JOINT_SUFFIXES] for side in ("right", "left")
}
# Signs of the thesis mirror rule, joint by joint (roll/yaw negated, pitch kept).
MIRROR_SIGNS = np.array([-1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
# Named arm poses of the thesis (right arm); the left arm uses the mirror.
HOME_RIGHT = np.zeros(7)
DOWN_RIGHT = np.array([1.50, -1.57, 0.0, 0.0, 0.0, 0.0, 0.0])

_S = np.diag([1.0, -1.0, 1.0, 1.0])  # base reflection y -> -y
_M = np.diag([-1.0, 1.0, 1.0, 1.0])  # link-local x reflection


_MODEL = ["phoebe"]  # the robot model of this process's trial (``use_model``)


def urdf_path() -> Path:
    """``robot_models/<model>.urdf`` of the running trial's scenario (``robot.model``; default phoebe)."""
    return robot_models_dir() / f"{_MODEL[0]}.urdf"


@contextlib.contextmanager
def use_model(name: str):
    """Within the block the simulated robot, the planning scene and the arm models are
    ``robot_models/<name>.urdf`` (e.g. ``phoebe_thesis``: the thesis's literal left chain)."""
    old, _MODEL[0] = _MODEL[0], name
    try:
        yield
    finally:
        _MODEL[0] = old


def mirror_right_to_left(q_right) -> np.ndarray:
    """Thesis mirror rule: [-r1, r2, -r3, r4, -r5, r6, -r7] (also maps left -> right)."""
    q = np.asarray(q_right, dtype=float)
    if q.shape != (7,):
        raise ValueError(f"expected 7 arm joint values, got shape {q.shape}")
    return MIRROR_SIGNS * q


def mirror_pose(T) -> np.ndarray:
    """The pose the mirrored arm reaches: reflect ``T`` across the base xz-plane (y = 0).

    Position: (x, y, z) -> (x, -y, z). Rotation: R -> S R M (proper rotation, det +1),
    see the module docstring. Involution: ``mirror_pose(mirror_pose(T)) == T``.
    """
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4):
        raise ValueError("mirror_pose expects a 4x4 homogeneous matrix")
    return _S @ T @ _M


class PhoebeKinematics:
    """Pinocchio model of Phoebe with FK helpers (fixed base = base_footprint)."""

    ARM_JOINTS = ARM_JOINTS
    BASE_FRAME = "base_footprint"

    def __init__(self, urdf: str | Path | None = None):
        self.urdf = Path(urdf) if urdf is not None else urdf_path()
        self.model = pin.buildModelFromUrdf(str(self.urdf))
        self.data = self.model.createData()
        self._joint_ids = {
            self.model.names[i]: i for i in range(1, self.model.njoints)
        }

    # ------------------------------------------------------------------ helpers
    @property
    def joint_names(self) -> list[str]:
        return list(self._joint_ids)

    def joint_limits(self, name: str) -> tuple[float, float]:
        j = self.model.joints[self._joint_ids[name]]
        return (float(self.model.lowerPositionLimit[j.idx_q]),
                float(self.model.upperPositionLimit[j.idx_q]))

    def q_vector(self, joints: dict[str, float] | None = None) -> np.ndarray:
        """Pinocchio configuration with the given joint values, all others at 0.

        Continuous joints (the wheels) are stored by Pinocchio as (cos, sin).
        """
        q = pin.neutral(self.model)
        for name, val in (joints or {}).items():
            jid = self._joint_ids.get(name)
            if jid is None:
                raise KeyError(f"unknown joint {name!r}")
            j = self.model.joints[jid]
            if j.nq == 1:
                q[j.idx_q] = float(val)
            elif j.nq == 2:
                q[j.idx_q:j.idx_q + 2] = (np.cos(val), np.sin(val))
            else:  # pragma: no cover - the model has no such joints
                raise ValueError(f"joint {name!r} has nq={j.nq}")
        return q

    def arm_joints(self, side: str, q7) -> dict[str, float]:
        q7 = np.asarray(q7, dtype=float)
        if q7.shape != (7,):
            raise ValueError(f"expected 7 arm joint values, got shape {q7.shape}")
        return dict(zip(self.ARM_JOINTS[side], q7.tolist()))

    # ---------------------------------------------------------------------- FK
    def fk(self, frame_name: str, joints: dict[str, float] | None = None) -> np.ndarray:
        """4x4 pose of a URDF link/frame in base_footprint; unlisted joints are 0."""
        if not self.model.existFrame(frame_name):
            raise KeyError(f"unknown frame {frame_name!r}")
        fid = self.model.getFrameId(frame_name)
        q = self.q_vector(joints)
        pin.framesForwardKinematics(self.model, self.data, q)
        return np.array(self.data.oMf[fid].homogeneous)

    def arm_fk(self, side: str, q7) -> np.ndarray:
        """Pose of ``{side}_arm_ee_link`` (virtual end effector) for the 7 arm joints."""
        return self.fk(f"{side}_arm_ee_link", self.arm_joints(side, q7))

    def camera_pose(self, pan: float, tilt: float) -> np.ndarray:
        """Pose of ``xtion_optical_frame`` (z forward, x right, y down)."""
        return self.fk("xtion_optical_frame", {"ptu_pan_joint": pan, "ptu_tilt_joint": tilt})

    def aim_ptu(self, point_base, iterations: int = 6) -> tuple[float, float]:
        """(pan, tilt) that put ``point_base`` (base frame) on the camera's optical axis,
        within the PTU's limits (fixed-point iterations on the optical-frame bearing)."""
        pan, tilt = 0.0, -0.7
        (p_lo, p_hi), (t_lo, t_hi) = self.joint_limits("ptu_pan_joint"), self.joint_limits("ptu_tilt_joint")
        target = np.append(np.asarray(point_base, dtype=float), 1.0)
        for _ in range(iterations):
            d = np.linalg.inv(self.camera_pose(pan, tilt)) @ target  # x right, y down, z forward
            pan = float(np.clip(pan - np.arctan2(d[0], d[2]), p_lo, p_hi))
            tilt = float(np.clip(tilt - np.arctan2(d[1], d[2]), t_lo, t_hi))
        return pan, tilt


def shared_kinematics() -> PhoebeKinematics:
    """One Pinocchio model of the robot model's URDF per process (loading it costs ~0.1 s)."""
    return _shared(str(urdf_path()))


@functools.cache
def _shared(path: str) -> PhoebeKinematics:
    return PhoebeKinematics(path)
