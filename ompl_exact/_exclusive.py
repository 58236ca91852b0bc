"""One-thread-at-a-time use of a checker, enforced: a second thread gets a typed error.

The checkers own mutable state (queues, caches, coal requests and results, the compiled
engine's buffers). Rather than serialise callers silently — which would hide a design error
and make a parallel planner run at the speed of one thread — a checker refuses a call made
while another thread's call is running (:class:`~ompl_exact.errors.ConcurrentUseError`). Use one
checker per thread; checkers of one world can run concurrently (see ``CollisionWorld``).

Why not a ``threading.Lock`` in a ``with`` block: a KeyboardInterrupt can land after the lock is
acquired and before the block is set up (measured: the line event of the ``with`` statement
itself), leaving the lock held and the checker refusing every later call. Here the owner is
claimed with one atomic dict operation *inside* the ``try`` whose ``finally`` releases it, and
the release only clears a claim made by the calling thread — so an interruption anywhere leaves
the guard either free or released by that ``finally``.
"""

from __future__ import annotations

import functools
import threading

from .errors import ConcurrentUseError

__all__ = ["ExclusiveUse", "exclusive"]


class ExclusiveUse:
    """Records which thread is inside a checker call (not reentrant: public methods only).

    Args:
        what: the object's kind for the error message (``"SegmentChecker"``).
    """

    __slots__ = ("_slot", "_what")

    def __init__(self, what: str):
        self._slot: dict[str, int] = {}
        self._what = what

    def enter(self) -> None:
        me = threading.get_ident()
        if self._slot.setdefault("owner", me) != me:  # atomic under the GIL
            raise ConcurrentUseError(
                f"this {self._what} is already running a call in another thread; a checker holds "
                f"mutable state, so create one {self._what} per thread (they can share one world)")

    def exit(self) -> None:
        if self._slot.get("owner") == threading.get_ident():
            self._slot.pop("owner", None)


def exclusive(method):
    """Decorator for a checker's public method: refuse concurrent entry (see module docstring)."""

    @functools.wraps(method)
    def guarded(self, *args, **kwargs):
        guard = self._exclusive
        try:
            guard.enter()
            return method(self, *args, **kwargs)
        finally:
            guard.exit()

    return guarded
