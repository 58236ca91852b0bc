"""Robots shipped by example-robot-data, located through package metadata.

example-robot-data 6.0.0 installs no Python module, only data under
``<site-packages>/cmeel.prefix/share/example-robot-data/robots/``. We find that directory from the
distribution's recorded files (``importlib.metadata``), never from a hard-coded path, so it works
in any virtual environment or prefix.
"""

from __future__ import annotations

import functools
import importlib.metadata
from dataclasses import dataclass, field
from pathlib import Path

from .errors import ModelFileError, UnknownNameError

__all__ = ["RobotSpec", "ROBOTS", "robot_names", "robot_spec", "example_robot_data_share"]


@dataclass(frozen=True)
class RobotSpec:
    """Where a robot's files live inside example-robot-data and how to load it.

    Attributes:
        name: registry name (``ur5``, ``panda``, ...).
        urdf: URDF path relative to the ``robots/`` directory.
        srdf: SRDF path relative to ``robots/`` (self-collision pairs), or ``None``.
        locked_joints: joints removed from the configuration vector, fixed at the given value
            ([rad] or [m]); e.g. the Panda's gripper fingers, which a motion planner for the arm
            should not treat as degrees of freedom.
        description: one line for listings; says when an SRDF is borrowed from a sibling model.
    """

    name: str
    urdf: str
    srdf: str | None
    description: str
    locked_joints: dict[str, float] = field(default_factory=dict)


# UR3 and UR10 ship no arm-only SRDF; all UR arms share link names and kinematic structure,
# so the UR5 SRDF's disabled pairs (adjacent or never-colliding links) apply to them too.
ROBOTS: dict[str, RobotSpec] = {
    spec.name: spec
    for spec in (
        RobotSpec("ur3", "ur_description/urdf/ur3_robot.urdf", "ur_description/srdf/ur5.srdf",
                  "Universal Robots UR3, 6 revolute DOF (SRDF borrowed from UR5: same link names)"),
        RobotSpec("ur5", "ur_description/urdf/ur5_robot.urdf", "ur_description/srdf/ur5.srdf",
                  "Universal Robots UR5, 6 revolute DOF"),
        RobotSpec("ur10", "ur_description/urdf/ur10_robot.urdf", "ur_description/srdf/ur5.srdf",
                  "Universal Robots UR10, 6 revolute DOF (SRDF borrowed from UR5: same link names)"),
        RobotSpec("panda", "panda_description/urdf/panda.urdf", "panda_description/srdf/panda.srdf",
                  "Franka Emika Panda, 7 revolute DOF (gripper fingers locked closed)",
                  {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}),
    )
}


def robot_names() -> list[str]:
    """Names accepted by :meth:`CollisionWorld.from_robot`."""
    return sorted(ROBOTS)


@functools.lru_cache(maxsize=1)
def example_robot_data_share() -> Path:
    """The ``share`` directory to pass as Pinocchio package dir (``package://example-robot-data/...``)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as exc:
        raise ModelFileError("example-robot-data is not installed; expected distribution",
                             "example-robot-data") from exc
    for f in dist.files or ():
        parts = Path(str(f)).parts
        if "example-robot-data" in parts and "robots" in parts:
            full = Path(str(dist.locate_file(f)))
            i = full.parts.index("example-robot-data")
            return Path(*full.parts[:i])
    raise ModelFileError("no robots/ directory recorded in the example-robot-data distribution", dist.locate_file(""))


def robot_spec(name: str) -> RobotSpec:
    """The registry entry for ``name``; unknown names raise with the list of known robots."""
    try:
        return ROBOTS[name]
    except KeyError:
        raise UnknownNameError("robot", name, ROBOTS) from None


def robot_files(spec: RobotSpec) -> tuple[Path, Path | None, Path]:
    """Absolute (urdf, srdf, package_dir) for a registry entry."""
    share = example_robot_data_share()
    robots = share / "example-robot-data" / "robots"
    urdf = robots / spec.urdf
    srdf = robots / spec.srdf if spec.srdf else None
    return urdf, srdf, share
