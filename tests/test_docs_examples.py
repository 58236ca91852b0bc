"""The documentation's examples run, and the documentation site builds with warnings as errors.

Each script under docs/examples/ runs in a fresh interpreter against the installed package, as a
reader would run it; its exit code and the verdicts it prints are checked. The site build needs
mkdocs (``pip install '.[docs]'``; CI installs it) and is skipped without it.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "docs" / "examples"

#: Each example and lines its output must contain (its verdicts, not its timings).
EXPECTED = {
    "simple_setup_swap.py": ["certified by a fresh exact checker: True"],
    "certify_and_verify.py": ["straight line: free=False", "verify: ok=True (the witness holds)",
                              "free=True; verify: ok=True"],
    "world_with_tool.py": ["collision pairs", "segments proven free", "judge on a free segment: contact=False"],
}

#: Per call, so that a hung example fails instead of stalling the suite (not a speed assertion).
CALL_TIMEOUT_S = 600


def test_every_example_is_run_here():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example_runs(name, tmp_path):
    # A scratch working directory: an example must not depend on (or write into) the checkout.
    proc = subprocess.run([sys.executable, str(EXAMPLES / name)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=CALL_TIMEOUT_S)
    assert proc.returncode == 0, f"{name} exited {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
    for line in EXPECTED[name]:
        assert line in proc.stdout, f"{name}: {line!r} not in its output:\n{proc.stdout}"


def test_docs_build_strict(tmp_path):
    if importlib.util.find_spec("mkdocs") is None or importlib.util.find_spec("mkdocstrings") is None:
        pytest.skip("mkdocs is not installed (pip install '.[docs]'; CI installs it)")
    command = [sys.executable, "-m", "mkdocs", "build", "--strict", "--quiet", "-d", str(tmp_path / "site")]
    proc = subprocess.run(command,
                          cwd=ROOT, capture_output=True, text=True, timeout=CALL_TIMEOUT_S,
                          env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (tmp_path / "site" / "api" / "ompl_exact.html").is_file()
    assert (tmp_path / "site" / "results" / "RESULTS.html").is_file()
