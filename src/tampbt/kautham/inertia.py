"""Mass properties for the simulator. Kautham is kinematic: its models often have links
without an ``<inertial>`` (pybullet then gives them 1 kg and 1 kg m^2 each, so a Robotiq
linkage's fingers barely move), and movable objects whose centre of mass is not in their
body (the IOC lab's can: at its frame, 6.5 cm from its geometry, so it tips over). This
fills in what the simulation needs, from the collision shapes, and says what it did."""

from __future__ import annotations

from pathlib import Path
from xml.etree.ElementTree import Element, SubElement

import defusedxml.ElementTree as SafeET

from tampbt.geometry.pose import Pose

DENSITY = 500.0  # kg/m^3 of a link's box of shapes (about half full of a plastic)
MASS_RANGE = (0.01, 5.0)  # kg


def fill_inertials(urdf: Path, *, movable: bool) -> list[str]:
    """Give every link of the converted ``urdf`` that has collision shapes and no
    ``<inertial>`` one (centre of mass at its shapes' box centre, the box's inertia at
    :data:`DENSITY`), but a robot's root link; for a ``movable`` object, move a centre of mass that lies outside
    its shapes' box to the box's centre (mass and inertia kept). Rewrites the file when
    anything changed; returns one line per change (for the import report)."""
    boxes = _link_boxes(urdf)
    tree = SafeET.parse(urdf)
    root = tree.getroot()
    notes: list[str] = []
    children = {c.get("link") for joint in root.findall("joint") for c in joint.findall("child")}
    for link in root.findall("link"):
        name = link.get("name", "")
        is_root = name not in children
        box = boxes.get(name)
        if box is None:
            continue
        low, high = box
        centre = [(a + b) / 2 for a, b in zip(low, high, strict=True)]
        inertial = link.find("inertial")
        if inertial is None and (movable or not is_root):
            # a robot's root link stays as it is: it never moves (fixed, or carried by
            # the mobile base), and an offset inertial frame there shifts pybullet's IK
            _add_inertial(link, centre, low, high)
            notes.append(f"link {name!r} has no <inertial>: {_mass(low, high):.3g} kg at its "
                         "shapes' centre, for the simulation")
            continue
        if movable and is_root and inertial is not None:
            origin = inertial.find("origin")
            xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None
                                      else "0 0 0").split()]
            if any(not lo - 1e-3 <= v <= hi + 1e-3
                   for v, lo, hi in zip(xyz, low, high, strict=True)):
                if origin is None:
                    origin = SubElement(inertial, "origin")
                origin.set("xyz", " ".join(f"{v:.6g}" for v in centre))
                notes.append(f"link {name!r}: its centre of mass ({' '.join(f'{v:g}' for v in xyz)}) "
                             "is outside its shapes: moved to their centre "
                             f"({' '.join(f'{v:.3g}' for v in centre)}), or it would tip over")
    if notes:
        tree.write(urdf, encoding="unicode", xml_declaration=True)
    return notes


def _mass(low: list[float], high: list[float]) -> float:
    volume = 1.0
    for a, b in zip(low, high, strict=True):
        volume *= max(b - a, 1e-3)
    return min(MASS_RANGE[1], max(MASS_RANGE[0], DENSITY * volume))


def _add_inertial(link: Element, centre: list[float], low: list[float],
                  high: list[float]) -> None:
    mass = _mass(low, high)
    x, y, z = (max(b - a, 1e-3) for a, b in zip(low, high, strict=True))
    inertial = Element("inertial")
    SubElement(inertial, "origin", {"xyz": " ".join(f"{v:.6g}" for v in centre),
                                    "rpy": "0 0 0"})
    SubElement(inertial, "mass", {"value": f"{mass:.6g}"})
    SubElement(inertial, "inertia", {
        "ixx": f"{mass * (y * y + z * z) / 12:.6g}", "ixy": "0", "ixz": "0",
        "iyy": f"{mass * (x * x + z * z) / 12:.6g}", "iyz": "0",
        "izz": f"{mass * (x * x + y * y) / 12:.6g}"})
    link.insert(0, inertial)


def _link_boxes(urdf: Path) -> dict[str, tuple[list[float], list[float]]]:
    """Each link's collision shapes' box in its own frame, at zero joint positions (links
    without collision shapes are left out)."""
    from tampbt.geometry.bullet import connect, pybullet, quiet_fds

    root = SafeET.parse(urdf).getroot()
    with_shapes = {link.get("name", "") for link in root.findall("link")
                   if link.find("collision") is not None}
    p = pybullet()
    client = connect()
    try:
        with quiet_fds():
            body = p.loadURDF(str(urdf), useFixedBase=True, physicsClientId=client)
        frames: dict[str, tuple[int, Pose]] = {}
        base_name = p.getBodyInfo(body, physicsClientId=client)[0].decode()
        com = Pose(*p.getBasePositionAndOrientation(body, physicsClientId=client))
        info = p.getDynamicsInfo(body, -1, physicsClientId=client)
        frames[base_name] = (-1, com @ Pose(info[3], info[4]).inverse())
        for j in range(p.getNumJoints(body, physicsClientId=client)):
            name = p.getJointInfo(body, j, physicsClientId=client)[12].decode()
            state = p.getLinkState(body, j, computeForwardKinematics=True,
                                   physicsClientId=client)
            frames[name] = (j, Pose(state[4], state[5]))
        boxes = {}
        for name, (index, frame) in frames.items():
            if name not in with_shapes:
                continue
            low, high = p.getAABB(body, index, physicsClientId=client)
            inverse = frame.inverse()
            corners = [inverse.transform_point((x, y, z)) for x in (low[0], high[0])
                       for y in (low[1], high[1]) for z in (low[2], high[2])]
            boxes[name] = ([min(c[i] for c in corners) for i in range(3)],
                           [max(c[i] for c in corners) for i in range(3)])
        return boxes
    finally:
        p.disconnect(physicsClientId=client)
