"""ompl-exact: exact motion validation for OMPL (Schwarzer, Saha & Latombe, "Exact Collision
Checking of Robot Paths").

Reading order: :mod:`~ompl_exact.certificate` (the inequality) → :mod:`~ompl_exact.motion`
(λ, motion bounds) → :mod:`~ompl_exact.distance` (η, distance bounds) →
:mod:`~ompl_exact.checker` (segments) → :mod:`~ompl_exact.path` (paths) →
:mod:`~ompl_exact.validator` (OMPL glue). :mod:`~ompl_exact.world` holds the robots and
obstacles; :mod:`~ompl_exact.errors` the typed errors.
"""

from .certify import PathCertificate, Witness, certify
from .checker import BACKENDS, BackendUnavailableError, SegmentChecker
from .constants import DEFAULT_BREAK_DISTANCE, MIN_MARGIN
from .errors import (
    CertificateFormatError,
    CertificationError,
    ConcurrentUseError,
    EmptyPathError,
    InvalidArgumentError,
    InvalidConfigurationError,
    InvalidGeometryError,
    InvalidTypeError,
    ModelFileError,
    OmplExactError,
    PathFileError,
    PathTooShortError,
    StaticOverlapError,
    StaticOverlapWarning,
    UnknownNameError,
    UnsupportedModelError,
    WorldChangedError,
)
from .geometry import as_placement, load_mesh, mesh
from .judge import Judge, Judgement
from .linkage import linkage
from .motion import MotionBounds
from .path import PathChecker
from .results import CheckStats, LastFreeResult, PathResult, SegmentResult
from .robots import robot_names
from .settings import CheckerConfig
from .validator import ExactMotionValidator, make_setup, make_space
from .verify import VerifyResult, verify, world_fingerprint
from .world import Body, CollisionWorld, DistanceReport, StaticChecker, StaticOverlap

__all__ = [
    "CollisionWorld",
    "Body",
    "DistanceReport",
    "StaticChecker",
    "StaticOverlap",
    "mesh",
    "load_mesh",
    "as_placement",
    "linkage",
    "robot_names",
    "MotionBounds",
    "Judge",
    "Judgement",
    "SegmentChecker",
    "SegmentResult",
    "LastFreeResult",
    "CheckStats",
    "CheckerConfig",
    "BACKENDS",
    "BackendUnavailableError",
    "PathChecker",
    "PathResult",
    "ExactMotionValidator",
    "make_setup",
    "make_space",
    "MIN_MARGIN",
    "DEFAULT_BREAK_DISTANCE",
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
    "certify",
    "PathCertificate",
    "Witness",
    "verify",
    "VerifyResult",
    "world_fingerprint",
]

__version__ = "0.2.0"

from . import _compiled as _compiled_backend  # noqa: E402

if not _compiled_backend.available():  # said once, at import (README, "Backends")
    import warnings as _warnings

    _warnings.warn(f"ompl_exact: {_compiled_backend.unavailable_reason()}; using the Python reference "
                   "backend (slower, same verdicts)", RuntimeWarning, stacklevel=2)
