"""A variant of phoebe.urdf whose arms (and fingers) are rigid at given joint values.

For campaigns that never move the arms (navigation), PyBullet then integrates 4 joints
instead of 22: a physics step costs ~0.15 ms instead of ~0.5 ms. Every joint and link keeps
its name and index (the arm joints become ``fixed`` with the joint angle folded into their
origin), so the rest of the sim layer is unchanged.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from waiter_cli.paths import robot_models_dir


def _origin(joint: ET.Element) -> np.ndarray:
    o = joint.find("origin")
    xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
    rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()  # URDF rpy: fixed axes x, y, z
    T[:3, 3] = xyz
    return T


def frozen_urdf_text(joint_values: dict[str, float], source: Path | None = None) -> str:
    """The URDF text with each named revolute/prismatic joint fixed at its value."""
    tree = ET.parse(source or robot_models_dir() / "phoebe.urdf")
    seen = set()
    for joint in tree.getroot().iter("joint"):
        name = joint.get("name")
        if name not in joint_values:
            continue
        kind = joint.get("type")
        if kind not in ("revolute", "prismatic", "continuous"):
            raise ValueError(f"{name}: cannot freeze a {kind} joint")
        axis_el = joint.find("axis")
        axis = np.array([float(v) for v in (axis_el.get("xyz") if axis_el is not None else "1 0 0").split()])
        axis /= np.linalg.norm(axis)
        q = float(joint_values[name])
        M = np.eye(4)
        if kind == "prismatic":
            M[:3, 3] = axis * q
        else:
            M[:3, :3] = Rotation.from_rotvec(axis * q).as_matrix()
        T = _origin(joint) @ M
        o = joint.find("origin")
        if o is None:
            o = ET.SubElement(joint, "origin")
        o.set("xyz", " ".join(repr(float(v)) for v in T[:3, 3]))
        o.set("rpy", " ".join(repr(float(v)) for v in Rotation.from_matrix(T[:3, :3]).as_euler("xyz")))
        joint.set("type", "fixed")
        for tag in ("axis", "limit", "mimic", "dynamics", "safety_controller"):
            for el in joint.findall(tag):
                joint.remove(el)
        seen.add(name)
    missing = set(joint_values) - seen
    if missing:
        raise KeyError(f"no such joints in the URDF: {sorted(missing)}")
    return ET.tostring(tree.getroot(), encoding="unicode")


def frozen_urdf(joint_values: dict[str, float]) -> Path:
    """Path of the frozen variant (written once per distinct set of values, atomically)."""
    text = frozen_urdf_text(joint_values)
    digest = hashlib.sha256(text.encode()).hexdigest()[:12]
    path = Path(tempfile.gettempdir()) / f"waiter_phoebe_frozen_{digest}.urdf"
    if not path.exists():
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".urdf")
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    return path
