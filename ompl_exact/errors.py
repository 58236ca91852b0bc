"""Typed errors raised by ompl-exact.

Every error derives from :class:`OmplExactError`, so ``except OmplExactError`` catches anything
this library raises on bad input. Messages name the offending value and, where a closed set of
choices exists, list the valid ones. The subclasses also derive from the matching built-in
exception (``ValueError``, ``TypeError``, ``KeyError``, ``FileNotFoundError``) so generic handlers keep working.
"""

from __future__ import annotations

from collections.abc import Iterable

__all__ = [
    "OmplExactError",
    "UnknownNameError",
    "InvalidConfigurationError",
    "InvalidArgumentError",
    "InvalidTypeError",
    "ModelFileError",
    "UnsupportedModelError",
    "InvalidGeometryError",
    "EmptyPathError",
    "WorldChangedError",
    "ConcurrentUseError",
    "CertificationError",
    "PathTooShortError",
    "CertificateFormatError",
    "PathFileError",
    "StaticOverlapError",
    "StaticOverlapWarning",
]


class OmplExactError(Exception):
    """Root of every error raised by ompl-exact."""


def _choices(valid: Iterable[object]) -> str:
    items = sorted(str(v) for v in valid)
    return ", ".join(items) if items else "(none)"


class UnknownNameError(OmplExactError, KeyError):
    """A name (robot, scene, planner, body, joint, ...) is not one of the known ones."""

    def __init__(self, kind: str, name: object, valid: Iterable[object]):
        self.kind = kind
        self.name = name
        self.valid = tuple(sorted(str(v) for v in valid))
        super().__init__(f"unknown {kind} {name!r}; valid choices: {_choices(self.valid)}")

    def __str__(self) -> str:  # KeyError would otherwise print the repr of the message
        return self.args[0]


class InvalidConfigurationError(OmplExactError, ValueError):
    """A configuration vector is malformed: wrong length, NaN/inf, or outside the joint limits."""


class InvalidArgumentError(OmplExactError, ValueError):
    """A numeric or categorical argument is outside its valid range."""


class InvalidTypeError(OmplExactError, TypeError):
    """An argument has the wrong type (e.g. a geometry the viewer cannot draw, a non-Mesh to merge)."""


class ModelFileError(OmplExactError, FileNotFoundError):
    """A URDF, SRDF or mesh file is missing or cannot be parsed."""

    def __init__(self, what: str, path: object, detail: str = ""):
        self.path = path
        msg = f"{what} {str(path)!r}"
        if detail:
            msg += f": {detail}"
        super().__init__(msg)

    def __str__(self) -> str:
        return self.args[0]


class UnsupportedModelError(OmplExactError, ValueError):
    """The kinematic model uses a feature the motion bounds cannot handle (e.g. a free-flyer)."""


class InvalidGeometryError(OmplExactError, ValueError):
    """A mesh or primitive is malformed (bad shapes, NaN vertices, out-of-range indices, ...)."""


class EmptyPathError(OmplExactError, ValueError):
    """A path with fewer than one configuration was given."""


class WorldChangedError(OmplExactError, RuntimeError):
    """The CollisionWorld was modified after a checker was built from it."""


class ConcurrentUseError(OmplExactError, RuntimeError):
    """A checker was called from a second thread while a call in another thread was running.

    A checker owns mutable state (queues, caches, coal results); create one checker per thread
    (they can share one :class:`~ompl_exact.CollisionWorld`).
    """


class CertificationError(OmplExactError, RuntimeError):
    """coal gave no usable distance bound where one is needed, so nothing can be proven.

    Raised instead of a verdict (never a silent "free"): e.g. a pair whose every query returns
    NaN. The message names the pair and the configuration.
    """


class PathTooShortError(EmptyPathError):
    """A path to certify has one configuration: it needs at least two (one segment)."""


class CertificateFormatError(OmplExactError, ValueError):
    """A certificate's text is not one (not JSON, truncated, wrong schema, a field missing or
    malformed); the message names the field. Its *contents* are judged by ``verify``."""


class PathFileError(OmplExactError, ValueError):
    """A path file (plan JSON, CSV, OMPL ``printAsMatrix`` text) cannot be read; the message names
    the file, the line or key, and the formats accepted."""


class StaticOverlapError(OmplExactError, ValueError):
    """Bodies that never move relative to each other are in contact: a robot's static part (a base
    link, a body attached to it) against an obstacle or another robot. Every configuration would
    collide, and no collision pair covers them, so checking refuses the world.

    Attributes:
        overlaps: the :class:`~ompl_exact.world.StaticOverlap` errors (names, distance [m]).
    """

    def __init__(self, overlaps):
        self.overlaps = tuple(overlaps)
        first = self.overlaps[0]
        a, b = first.bodies
        n = len(self.overlaps)
        more = f" ({n} such pairs; world.static_overlaps() lists them)" if n > 1 else ""
        super().__init__(
            f"bodies {a!r} and {b!r} never move relative to each other and are in contact (distance "
            f"{first.distance:.6g} m){more}: every configuration collides. Move one of them, or, if the contact is by "
            f"design (a base bolted to a table), disable the pair knowingly: world.disable_pair({a!r}, {b!r})")


class StaticOverlapWarning(UserWarning):
    """Two obstacles are in contact (e.g. a box resting in a tray): no verdict changes, but it may
    be a placement mistake."""
