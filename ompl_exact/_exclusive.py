"""One-thread-at-a-time use of a checker, enforced: a second thread gets a typed error.

The checkers own mutable state (queues, caches, coal requests and results, the compiled
engine's buffers). Rather than serialise callers silently — which would hide a design error
and make a parallel planner run at the speed of one thread — a checker refuses a call made
while another thread's call is running (:class:`~ompl_exact.errors.ConcurrentUseError`). Use one
checker per thread; checkers of one world can run concurrently (see ``CollisionWorld``).
"""

from __future__ import annotations

import threading

from .errors import ConcurrentUseError

__all__ = ["ExclusiveUse"]


class ExclusiveUse:
    """Context manager admitting one thread at a time; a concurrent entry raises.

    Args:
        what: the object's kind for the error message (``"SegmentChecker"``).
    """

    __slots__ = ("_lock", "_what")

    def __init__(self, what: str):
        self._lock = threading.Lock()
        self._what = what

    def __enter__(self) -> None:
        if not self._lock.acquire(blocking=False):
            raise ConcurrentUseError(
                f"this {self._what} is already running a call in another thread; a checker holds "
                f"mutable state, so create one {self._what} per thread (they can share one world)")

    def __exit__(self, *exc: object) -> None:
        self._lock.release()
