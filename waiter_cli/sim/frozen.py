"""A variant of phoebe.urdf whose arms (and fingers) are rigid at given joint values.

For campaigns that never move the arms (navigation): the arm and finger joints become
``fixed`` with the joint angle folded into their origin, and then every fixed-joint child
is merged into its nearest moving ancestor (the base, the PTU tilt link): its visuals and
collisions move into that link with their fixed pose, its inertia is added to the link's
(parallel-axis theorem, one combined centre of mass). The casters stay links of their own,
so they keep their low friction (a URDF link has one set of contact parameters). PyBullet
then simulates 6 links (wheels, casters, pan, tilt) instead of 32: a physics step costs
~0.06 ms instead of ~0.15 ms with all links kept and ~0.5 ms with moving arms.

PyBullet's own ``URDF_MERGE_FIXED_LINKS`` is not used: it put the merged base's centre of
mass 28 cm too low and 4.5 cm too far forward (ahead of the wheel axle instead of behind
it), so the base rocked onto the front caster and the wheels slipped (goals missed by
1-2 cm and up to 0.14 rad instead of 3 mm / 0.01 rad).

:func:`merged_frames` gives the fixed pose of every merged link in the link it was merged
into, so the sim layer still answers link poses by URDF name.
"""

from __future__ import annotations

import copy
import functools
import hashlib
import os
import tempfile
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from waiter_cli.paths import robot_models_dir

KEEP_LINKS = ("front_caster_link", "rear_caster_link")  # links never merged (own contact parameters)


def urdf_origin(el: ET.Element) -> np.ndarray:
    """The 4x4 transform of ``el``'s ``<origin xyz rpy>`` child (a joint, a collision, an
    inertial; identity when it has none)."""
    o = el.find("origin")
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
        _set_origin(joint, urdf_origin(joint) @ M)
        joint.set("type", "fixed")
        for tag in ("axis", "limit", "mimic", "dynamics", "safety_controller"):
            for el in joint.findall(tag):
                joint.remove(el)
        seen.add(name)
    missing = set(joint_values) - seen
    if missing:
        raise KeyError(f"no such joints in the URDF: {sorted(missing)}")
    return ET.tostring(tree.getroot(), encoding="unicode")


def _tree(root: ET.Element):
    parent: dict[str, tuple[str, ET.Element]] = {}
    for joint in root.iter("joint"):
        parent[joint.find("child").get("link")] = (joint.find("parent").get("link"), joint)
    return parent


def merged_frames(urdf_text: str, keep=KEEP_LINKS) -> dict[str, tuple[str, np.ndarray]]:
    """For every link: (the link it is merged into, its fixed 4x4 pose in that link). Links
    are merged up through fixed joints into the root, the child of the nearest moving joint
    or a ``keep`` link (those map to themselves with identity)."""
    root = ET.fromstring(urdf_text)
    parent = _tree(root)
    out: dict[str, tuple[str, np.ndarray]] = {}
    for link in root.iter("link"):
        name, T = link.get("name"), np.eye(4)
        while name in parent and parent[name][1].get("type") == "fixed" and name not in keep:
            up, joint = parent[name]
            T = urdf_origin(joint) @ T
            name = up
        out[link.get("name")] = (name, T)
    return out


def _set_origin(el: ET.Element, T: np.ndarray) -> None:
    o = el.find("origin")
    if o is None:
        o = ET.Element("origin")
        el.insert(0, o)
    o.set("xyz", " ".join(repr(float(v)) for v in T[:3, 3]))
    o.set("rpy", " ".join(repr(float(v)) for v in _rpy(T)))


def _rpy(T: np.ndarray) -> np.ndarray:
    """URDF rpy (fixed axes x, y, z) of a rotation; at pitch +-90 deg scipy warns and folds
    the yaw into the roll, which is still the same rotation."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return Rotation.from_matrix(T[:3, :3]).as_euler("xyz")


def _inertial(link: ET.Element) -> tuple[float, np.ndarray, np.ndarray] | None:
    """(mass, 4x4 inertial frame in the link, 3x3 inertia about the COM in that frame)."""
    el = link.find("inertial")
    if el is None:
        return None
    i = el.find("inertia")
    g = {k: float(i.get(k, 0.0)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    inertia = np.array([[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]], [g["ixz"], g["iyz"], g["izz"]]])
    return float(el.find("mass").get("value")), urdf_origin(el), inertia


def merge_fixed_links(urdf_text: str, keep=KEEP_LINKS) -> str:
    """The URDF with every fixed-joint child (except ``keep``) merged into the link it is
    fixed to (see the module docstring)."""
    root = ET.fromstring(urdf_text)
    frames = merged_frames(urdf_text, keep)
    links = {l.get("name"): l for l in root.findall("link")}
    survivors = [n for n, (into, _) in frames.items() if into == n]
    new_links = {}
    for name in survivors:
        out = ET.Element("link", {"name": name})
        mass, first, second = 0.0, np.zeros(3), np.zeros((3, 3))
        parts = []
        for member, (into, T) in frames.items():
            if into != name:
                continue
            src = links[member]
            for tag in ("visual", "collision"):
                for el in src.findall(tag):
                    el = copy.deepcopy(el)
                    _set_origin(el, T @ urdf_origin(el))
                    out.append(el)
            if member == name and src.find("contact") is not None:
                out.append(copy.deepcopy(src.find("contact")))
            inert = _inertial(src)
            if inert is not None and inert[0] > 0:
                m, Ti, I = inert
                Tc = T @ Ti
                parts.append((m, Tc[:3, 3], Tc[:3, :3] @ I @ Tc[:3, :3].T))
                mass += m
                first += m * Tc[:3, 3]
        if parts:
            com = first / mass
            for m, c, I in parts:  # parallel-axis theorem about the combined centre of mass
                d = c - com
                second += I + m * (d @ d * np.eye(3) - np.outer(d, d))
            el = ET.Element("inertial")
            ET.SubElement(el, "origin", {"xyz": " ".join(repr(float(v)) for v in com), "rpy": "0 0 0"})
            ET.SubElement(el, "mass", {"value": repr(mass)})
            ET.SubElement(el, "inertia", {k: repr(float(second[a, b])) for k, (a, b) in
                                          {"ixx": (0, 0), "ixy": (0, 1), "ixz": (0, 2), "iyy": (1, 1),
                                           "iyz": (1, 2), "izz": (2, 2)}.items()})
            out.insert(0, el)
        new_links[name] = out
    for l in root.findall("link"):
        root.remove(l)
    joints = root.findall("joint")
    for j in joints:
        root.remove(j)
    for name in survivors:
        root.append(new_links[name])
    for j in joints:
        child = j.find("child").get("link")
        if frames[child][0] != child:
            continue  # merged away
        up = j.find("parent").get("link")
        into, T_up = frames[up]
        j.find("parent").set("link", into)
        _set_origin(j, T_up @ urdf_origin(j))
        root.append(j)
    return ET.tostring(root, encoding="unicode")


@functools.lru_cache(maxsize=8)
def merged_frames_of(path: str) -> dict[str, tuple[str, np.ndarray]]:
    """:func:`merged_frames` of the unmerged frozen URDF behind a merged file written by
    :func:`frozen_urdf` (kept next to it as ``*.full.urdf``)."""
    return merged_frames(Path(path).with_suffix(".full.urdf").read_text())


@functools.lru_cache(maxsize=8)
def _frozen_texts(items: tuple) -> tuple[str, str]:
    """(frozen, frozen and merged) URDF texts, made once per process and set of values."""
    full = frozen_urdf_text(dict(items))
    return full, merge_fixed_links(full)


def _write_once(path: Path, text: str) -> None:
    if not path.exists():
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".urdf")
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)


def frozen_urdf(joint_values: dict[str, float]) -> Path:
    """Path of the frozen, merged variant (written once per distinct text, atomically; the
    unmerged frozen text is kept next to it for :func:`merged_frames_of`)."""
    full, merged = _frozen_texts(tuple(sorted((k, float(v)) for k, v in joint_values.items())))
    digest = hashlib.sha256(merged.encode()).hexdigest()[:12]
    path = Path(tempfile.gettempdir()) / f"waiter_phoebe_frozen_{digest}.urdf"
    _write_once(path.with_suffix(".full.urdf"), full)
    _write_once(path, merged)
    return path
