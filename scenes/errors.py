"""The scene package's own error: a malformed scene file (a core ``ompl_exact`` error subclass)."""

from __future__ import annotations

from ompl_exact.errors import OmplExactError

__all__ = ["SceneFileError"]


class SceneFileError(OmplExactError, ValueError):
    """A scene file is malformed; the message names the file, the key and what was expected."""
