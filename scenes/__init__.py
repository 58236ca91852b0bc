"""Benchmark scenes of the paper and user scene files.

    import scenes
    scenes.names()                            # ['cage', 'cage-gun', 'thin-rod', ...]
    s = scenes.load("cage", wire_radius=0.002)
    s.world, s.start, s.goal, s.lower, s.upper, s.figures
    ss = s.make_setup("exact")                # og.SimpleSetup with bounds, start and goal
    scenes.export(s, "cage.toml")             # TOML scene file ...
    scenes.load("cage.toml")                  # ... that loads back identical
    scenes.load("cell.scene", robot="ur5", start=[...], goal=[...])   # a MoveIt .scene file

Built-in scenes (:mod:`scenes.builtin`) and scene files (:mod:`scenes.files`) are the same data
(a *spec*) built by :func:`scenes.spec.build`; each load returns a new world.

Procedural meshes and their BVHs are cached per process (:func:`clear_cache`), so a second load
only assembles the world (URDF parsing, pair list, static checks of start and goal). Each
``pinocchio.Data`` of lattice-9's 180-DOF model is large (Pinocchio allocates nv^3 derivative
tensors; the world and each of its static checkers hold one). Measured loading times:
results/core-benchmarks.md.
"""

from __future__ import annotations

import inspect
import os
from pathlib import Path

from ompl_exact.errors import InvalidArgumentError, UnknownNameError

from .builtin import BUILTINS
from .errors import SceneFileError
from .files import export, load_file
from .scene import GOAL_THRESHOLD, GoalRegionSpec, RegionGoal, Scene
from .spec import build, clear_cache

__all__ = [
    "SceneFileError",
    "names",
    "load",
    "load_moveit",
    "MOVEIT_OPTIONS",
    "export",
    "options",
    "builtin_spec",
    "clear_cache",
    "Scene",
    "GoalRegionSpec",
    "RegionGoal",
    "GOAL_THRESHOLD",
]

#: Options every built-in scene accepts: replace the hard-coded problem.
COMMON_OPTIONS = ("start", "goal", "lower", "upper")


def names() -> list[str]:
    """Names of the built-in scenes, in the paper's order."""
    return list(BUILTINS)


def options(name: str) -> dict[str, object]:
    """Loading options of built-in scene ``name`` with their defaults (plus start/goal/lower/upper)."""
    func = _builtin(name)
    out = {p.name: p.default for p in inspect.signature(func).parameters.values()}
    out.update({k: None for k in COMMON_OPTIONS})
    return out


def builtin_spec(name: str, **opts) -> dict:
    """The spec (scene-file data) of built-in scene ``name`` with options applied."""
    func = _builtin(name)
    valid = options(name)
    for k in opts:
        if k not in valid:
            raise UnknownNameError(f"option of scene {name!r}", k, valid)
    geometry = {k: v for k, v in opts.items() if k not in COMMON_OPTIONS}
    try:
        data = func(**geometry)
    except (TypeError, ValueError, ArithmeticError) as exc:
        raise InvalidArgumentError(f"built-in scene {name!r}: bad option value in {geometry}: {exc}") from exc
    for k in ("start", "goal", "lower", "upper"):
        if opts.get(k) is not None:
            try:
                opts[k] = [float(x) for x in opts[k]]
            except (TypeError, ValueError) as exc:
                raise InvalidArgumentError(f"option {k} must be a sequence of numbers, got {opts[k]!r}") from exc
    for k in ("start", "goal"):
        if opts.get(k) is not None:
            data[k] = opts[k]
    if opts.get("goal") is not None:
        data.pop("goal_region", None)
    for k in ("lower", "upper"):
        if opts.get(k) is not None:
            data.setdefault("bounds", {})
            data["bounds"] = dict(data["bounds"], **{k: opts[k]})
    return data


def load(name_or_path: str | os.PathLike, **opts) -> Scene:
    """A built-in scene by name (with options), or a scene file by path.

    Raises:
        UnknownNameError: unknown scene name (lists the valid ones) or unknown option.
        InvalidArgumentError: an option value the scene cannot be built with (e.g. a wire radius
            that makes the default start collide; pass ``start=``/``goal=`` then).
        SceneFileError, ModelFileError: a malformed scene file / missing referenced file.
    """
    if not isinstance(name_or_path, (str, os.PathLike)):
        raise InvalidArgumentError(f"scene must be a name or a file path, got {name_or_path!r}")
    if isinstance(name_or_path, str) and name_or_path in BUILTINS:
        data = builtin_spec(name_or_path, **opts)
        source = f"built-in scene {name_or_path!r}" + (f" with options {opts}" if opts else "")
        try:
            return build(data, source)
        except SceneFileError as exc:
            raise InvalidArgumentError(str(exc)) from exc
    p = Path(name_or_path)
    if p.suffix.lower() == ".scene":
        return load_moveit(p, **opts)
    if (isinstance(name_or_path, os.PathLike) or p.suffix.lower() == ".toml" or os.sep in str(name_or_path)
            or p.is_file()):
        if opts:
            raise InvalidArgumentError(f"options {sorted(opts)} apply to built-in scenes only, not to files")
        return load_file(p)
    raise UnknownNameError("scene", name_or_path, names())


#: Options of :func:`load` for a MoveIt ``.scene`` file (which holds obstacles only).
MOVEIT_OPTIONS = ("robot", "base", "start", "goal")


def load_moveit(path: str | os.PathLike, **opts) -> Scene:
    """A scene from a MoveIt ``.scene`` file (:mod:`scenes.moveit`) and the robot, start and goal
    it does not hold: ``robot`` (an example-robot-data name), ``start``, ``goal`` (configurations),
    ``base`` (the robot's placement, default the origin). The same as a TOML scene whose
    obstacles are ``[{ moveit = "cell.scene" }]``.

    Raises:
        InvalidArgumentError: a missing or unknown option; SceneFileError: a malformed file (its
            line) or a start/goal that collides; ModelFileError: the file is missing.
    """
    for k in opts:
        if k not in MOVEIT_OPTIONS:
            raise UnknownNameError("option of a MoveIt .scene file", k, MOVEIT_OPTIONS)
    missing = [k for k in ("robot", "start", "goal") if opts.get(k) is None]
    if missing:
        raise InvalidArgumentError(f"a MoveIt .scene file holds no robot, start or goal: give {', '.join(missing)} "
                                   f"(options {', '.join(MOVEIT_OPTIONS)}; on the command line --robot, --start, "
                                   "--goal)")
    p = Path(path).resolve()
    spec = {"name": p.stem, "description": f"MoveIt scene {p.name} with {opts['robot']}",
            "robots": [{"robot": opts["robot"], **({"base": opts["base"]} if opts.get("base") is not None else {})}],
            "obstacles": [{"moveit": str(p)}],
            "start": [float(x) for x in opts["start"]], "goal": [float(x) for x in opts["goal"]]}
    return build(spec, str(p), p.parent)


def _builtin(name: str):
    if name not in BUILTINS:
        raise UnknownNameError("scene", name, names())
    return BUILTINS[name]
