"""HPP's virtual environment (found or created) and the scenes it can be given."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import scenes
from ompl_exact.errors import InvalidArgumentError, UnsupportedModelError

from ..segments import cage_world
from .common import DEFAULT_HPP_VENV, HPP_VERSION, SCENES


def install_hint(path: Path | str) -> str:
    """How to create the HPP venv at ``path`` (the shell commands)."""
    return (f"python3 -m venv {path} && {path}/bin/pip install hpp-core=={HPP_VERSION} "
            f"hpp-python=={HPP_VERSION}  (or pass --create-hpp-venv)")


@dataclass(frozen=True)
class HppVenv:
    """A virtual environment with hpp-core and hpp-python installed (cmeel wheels).

    Attributes:
        root: the venv directory.
        python: its interpreter.
        prefix: ``<site-packages>/cmeel.prefix`` (libraries in ``lib``, data in ``share``).
    """

    root: Path
    python: Path
    prefix: Path

    def env(self, package_dirs: Sequence[Path | str] = ()) -> dict[str, str]:
        """Environment for the worker: HPP's libraries first, ``package://`` resolved in
        ``package_dirs`` (ours, so both sides load the same robot meshes) then HPP's share, and
        no ``PYTHONPATH`` (ours must not leak into HPP's interpreter)."""
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
        lib = str(self.prefix / "lib")
        env["LD_LIBRARY_PATH"] = lib + (os.pathsep + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
        env["ROS_PACKAGE_PATH"] = os.pathsep.join([*(str(p) for p in package_dirs), str(self.prefix / "share")])
        return env


def find_hpp_venv(path: Path | str | None = None) -> HppVenv:
    """The HPP venv at ``path`` (default :data:`DEFAULT_HPP_VENV`).

    Raises:
        InvalidArgumentError: no such venv, or no hpp-core in it; the message says how to create it.
    """
    root = Path(path) if path is not None else DEFAULT_HPP_VENV
    python = root / "bin" / "python"
    if not python.exists():
        raise InvalidArgumentError(f"no HPP virtual environment at {str(root)!r} (no bin/python); "
                                   f"create it with: {install_hint(root)}")
    prefixes = sorted(root.glob("lib/python3*/site-packages/cmeel.prefix"))
    if not prefixes or not list(prefixes[-1].glob("lib/libhpp-core*")):
        raise InvalidArgumentError(f"{str(root)!r} has no hpp-core (no cmeel.prefix/lib/libhpp-core*); "
                                   f"install it with: {install_hint(root)}")
    return HppVenv(root, python, prefixes[-1])


def create_hpp_venv(path: Path | str, python: str | None = None) -> HppVenv:
    """Create a venv at ``path`` and pip-install hpp-core and hpp-python :data:`HPP_VERSION` (minutes)."""
    root = Path(path)
    if not (root / "bin" / "python").exists():
        subprocess.run([python or sys.executable, "-m", "venv", str(root)], check=True)
    subprocess.run([str(root / "bin" / "pip"), "install", f"hpp-core=={HPP_VERSION}", f"hpp-python=={HPP_VERSION}"],
                   check=True)
    return find_hpp_venv(root)


# ---------------------------------------------------------------------- scenes
def load_scene(name: str, wire_radius: float = 0.003):
    """``(world, robot name, label)`` of a scene of :data:`SCENES`.

    ``cage`` is the UR5 in a cage of ``wire_radius`` [m] wires (one mesh, no floor), as in
    ``ompl_exact_bench/segments.py``; the others are the built-in scenes of :mod:`scenes`.

    Raises:
        InvalidArgumentError: ``name`` not in :data:`SCENES` (the message lists them).
    """
    if name not in SCENES:
        raise InvalidArgumentError(f"unknown scene {name!r}; valid choices: {', '.join(SCENES)}")
    if name == "cage":

        return cage_world("ur5", wire_radius), "ur5", f"UR5 in a cage of {wire_radius * 1e3:g} mm wires (no floor)"

    scene = scenes.load(name)
    robots = scene.spec["robots"]
    if len(robots) != 1:
        raise UnsupportedModelError(f"scene {name!r} has {len(robots)} robots; this benchmark handles one arm")
    robot = robots[0]["robot"]
    tools = [t["name"] for t in robots[0].get("tools", [])]
    label = f"{robot.upper()} in {name!r}" + (f" with tool {', '.join(tools)}" if tools else "")
    return scene.world, robot, label
