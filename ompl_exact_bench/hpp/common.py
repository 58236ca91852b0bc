"""Constants and errors of the HPP comparison."""

from __future__ import annotations

from pathlib import Path

from ompl_exact.errors import OmplExactError

#: Scenes this benchmark can give to HPP: a single UR arm, obstacles that are meshes, boxes,
#: cylinders or spheres, tools as meshes. ``cage`` is :func:`ompl_exact_bench.segments.cage_world` (no floor).
SCENES = ("cage", "machine-tool", "workshop")

#: Where the HPP virtual environment is looked for when none is given.
DEFAULT_HPP_VENV = Path("/work/hpp-venv")

#: The hpp-core / hpp-python release this benchmark was written against.
HPP_VERSION = "9.0.2"

#: Model names given to HPP's URDF loader (HPP prefixes every joint and body with ``NAME/``).
HPP_ROBOT_NAME = "robot"
HPP_OBSTACLES_NAME = "obstacles"

#: HPP validators compared: (kind, tolerance [m]). Dichotomy needs 0, Progressive > 0.
DEFAULT_VALIDATORS: tuple[tuple[str, float], ...] = (("dichotomy", 0.0), ("progressive", 0.01))

#: Our clearances δ [m]: 0 (10 µm floor margin; the reference verdict) and our default 1e-3.
DEFAULT_CLEARANCES: tuple[float, ...] = (0.0, 1e-3)

#: Sample spacing of the independent judge near contact [m] (an eighth of the 6 mm cage wire).
JUDGE_SPACING = 7.5e-4

#: Largest placement difference accepted between the two worlds [m or rad] (STL is single precision).
PLACEMENT_TOLERANCE = 1e-6

#: Segments validated before timing starts, per checker.
WARMUP_SEGMENTS = 10

#: HPP validator kinds (hpp-core class names, lower case).
HPP_KINDS = ("dichotomy", "progressive")


class WorldMismatchError(OmplExactError, RuntimeError):
    """HPP's world differs from ours (joints, placements, triangles or pairs): nothing was timed."""


class HppWorkerError(OmplExactError, RuntimeError):
    """The HPP worker subprocess failed (its stderr was shown above the error)."""
