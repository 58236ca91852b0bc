"""Time from a fresh interpreter to the first exact verdict: ``import ompl_exact``, a UR5 world,
a checker and one segment, in a new process (``python -c``) of a given interpreter.

Measured inside the child with ``time.perf_counter`` from before the import to after the verdict
(interpreter start-up itself is reported apart: the whole process's wall time). No compilation
happens at first use: the compiled core is built at ``pip install``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass

__all__ = ["FirstCheck", "CHILD_SOURCE", "measure"]

#: Runs in the child interpreter; prints one JSON line.
CHILD_SOURCE = r"""
import json, time
t0 = time.perf_counter()
import numpy as np
import ompl_exact as oe
t1 = time.perf_counter()
world = oe.CollisionWorld.from_robot("ur5")
checker = oe.SegmentChecker(world, 1e-3)
t2 = time.perf_counter()
r = checker.check(world.neutral(), world.neutral() + 0.3)
t3 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "world": t2 - t1, "check": t3 - t2, "total": t3 - t0,
                  "backend": checker.backend, "free": bool(r.free), "module": oe.__file__}))
"""


@dataclass(frozen=True)
class FirstCheck:
    """Seconds [s] of each phase in the child, and the child's whole wall time."""

    python: str
    module: str          # the ompl_exact package the child imported
    import_s: float
    world_s: float
    check_s: float
    total_s: float
    process_s: float
    backend: str


def measure(python: str = sys.executable) -> FirstCheck:
    """One fresh process of ``python``, started in an empty directory without ``PYTHONPATH`` (so it
    imports the *installed* package, not a source tree)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    with tempfile.TemporaryDirectory() as cwd:
        t0 = time.perf_counter()
        out = subprocess.run([python, "-c", CHILD_SOURCE], capture_output=True, text=True, check=False, cwd=cwd,
                             env=env)
    wall = time.perf_counter() - t0
    if out.returncode != 0:
        raise RuntimeError(f"{python} failed:\n{out.stderr}")
    d = json.loads(out.stdout.strip().splitlines()[-1])
    return FirstCheck(python, d["module"], d["import"], d["world"], d["check"], d["total"], wall, d["backend"])
