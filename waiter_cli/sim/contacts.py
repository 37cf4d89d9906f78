"""Contact queries for collision detection in campaigns (reads the last step's contacts).

``robot_contacts`` lists what the robot touches, named: the robot's link, the other body's
name (from ``bodies_by_name``; the robot itself is "robot", unknown ids "body<N>"), the
other link index (-1 = base; for tables 0 = column, 1 = top), the contact point on the
other body and the normal force. The wheels and casters always touch the floor: pass
``ignore=("floor",)`` to leave the floor out.

``collisions`` is the navigator's rule: the robot touching anything but the floor and the
held bodies (e.g. the tray in the grippers), or a held body touching anything but the robot
and the other held bodies (a tray against a table or a wall, or on the floor: it fell).
A held body's contacts are labelled ``HELD-OTHER`` (e.g. ``tray-table_1``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p


@dataclass(frozen=True)
class Contact:
    robot_link: str
    other: str
    other_link: int
    position: tuple[float, float, float]
    normal_force: float
    distance: float = 0.0
    held: str = ""  # a held body's contact: its name ("robot_link" is then "")

    @property
    def label(self) -> str:
        """The name a collision is reported with: ``other``, or ``HELD-OTHER``."""
        return f"{self.held}-{self.other}" if self.held else self.other


def _link_names(robot) -> dict[int, str]:
    return {idx: name for name, idx in robot.links.items()}


def _names(robot, bodies_by_name: dict[str, int]) -> dict[int, str]:
    names = {bid: name for name, bid in bodies_by_name.items()}
    names[robot.body] = "robot"
    return names


def robot_contacts(client: int, robot, bodies_by_name: dict[str, int], ignore=(),
                   min_force: float = 0.0, ignore_robot_links=()) -> list[Contact]:
    """Contacts of ``robot`` (a Phoebe) with anything not named in ``ignore``.

    Self-contacts (robot against robot) are reported with ``other`` = "robot".
    ``ignore_robot_links``: robot link names whose contacts are dropped (e.g. the fingers
    while grasping the tray).
    """
    names = _names(robot, bodies_by_name)
    ignored = set(ignore)
    skip_links = set(ignore_robot_links)
    links = _link_names(robot)
    out: list[Contact] = []
    for cp in p.getContactPoints(bodyA=robot.body, physicsClientId=client):
        other_id, link_a, link_b = cp[2], cp[3], cp[4]
        other = names.get(other_id, f"body{other_id}")
        if other in ignored or cp[9] < min_force:
            continue
        link_name = links.get(link_a, str(link_a))
        if link_name in skip_links:
            continue
        out.append(Contact(link_name, other, int(link_b), tuple(float(v) for v in cp[6]),
                           float(cp[9]), float(cp[8])))
    return out


def held_bodies(held, bodies_by_name: dict[str, int]) -> dict[str, int]:
    """``held`` (names from ``bodies_by_name`` or body ids) as {name: body id}; an id not
    in ``bodies_by_name`` is named "body<N>"."""
    names = {bid: name for name, bid in bodies_by_name.items()}
    out = {}
    for h in held:
        bid = bodies_by_name[h] if isinstance(h, str) else int(h)
        out[names.get(bid, f"body{bid}")] = bid
    return out


def held_contacts(client: int, robot, bodies_by_name: dict[str, int], held: dict[str, int],
                  min_force: float = 0.0) -> list[Contact]:
    """Contacts of the ``held`` bodies ({name: id}) with anything but the robot and each other
    (the floor included: a held body on the floor fell)."""
    names = _names(robot, bodies_by_name)
    skip = {robot.body, *held.values()}
    out: list[Contact] = []
    for name, bid in held.items():
        for cp in p.getContactPoints(bodyA=bid, physicsClientId=client):
            if cp[2] in skip or cp[9] < min_force:
                continue
            out.append(Contact("", names.get(cp[2], f"body{cp[2]}"), int(cp[4]), tuple(float(v) for v in cp[6]),
                               float(cp[9]), float(cp[8]), held=name))
    return out


def collisions(client: int, robot, bodies_by_name: dict[str, int], held: dict[str, int] | None = None
               ) -> list[Contact]:
    """The contacts that are collisions while driving (see the module docstring); ``held``:
    {name: id} as from ``held_bodies``. With no held bodies: the robot's contacts but the floor's."""
    held = held or {}
    out = robot_contacts(client, robot, bodies_by_name, ignore=("floor", *held))
    return (out + held_contacts(client, robot, bodies_by_name, held)) if held else out


def body_contacts(client: int, a: int, b: int) -> list[dict]:
    """Contact points between bodies ``a`` and ``b``: link indices, point on b, normal on b
    (pointing towards a), distance and normal force."""
    out = []
    for cp in p.getContactPoints(bodyA=a, bodyB=b, physicsClientId=client):
        out.append({"link_a": int(cp[3]), "link_b": int(cp[4]), "position": np.asarray(cp[6]),
                    "normal": np.asarray(cp[7]), "distance": float(cp[8]), "normal_force": float(cp[9])})
    return out


def touching(client: int, a: int, b: int, max_distance: float = 0.0) -> bool:
    """True if ``a`` and ``b`` are within ``max_distance`` (closest points, no step needed)."""
    return len(p.getClosestPoints(a, b, max_distance, physicsClientId=client)) > 0
