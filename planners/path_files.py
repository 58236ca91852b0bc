"""Path files: the configurations of a path written by any planner.

:func:`read_path` reads

* ``json``: our plan JSON (:mod:`planners.query`, ``ompl-exact plan --out``: its ``"path"``) or a
  bare JSON list of configurations;
* ``csv``: one configuration per row, a header row allowed;
* ``ompl``: OMPL's ``PathGeometric.printAsMatrix`` text (one configuration per line, numbers
  separated by spaces).

Blank lines and lines starting with ``#`` are skipped in the text formats. ``auto`` picks the
format from the extension (``.json``, ``.csv``, anything else: ``ompl``). Configurations are in the
world's joint order, [rad] / [m]; whether they fit a world (dimension, limits) is for the checker
that uses them to decide (:func:`ompl_exact.certify` raises a typed error naming the bad value).
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np

from ompl_exact.errors import PathFileError

__all__ = ["FORMATS", "read_path"]

#: Values of ``fmt`` :func:`read_path` accepts.
FORMATS = ("auto", "json", "csv", "ompl")


def read_path(file: str | Path, fmt: str = "auto") -> np.ndarray:
    """The configurations in ``file`` as an (n, nq) array (module docstring for the formats).

    Raises:
        PathFileError: unreadable file, unknown format, ragged rows, non-numbers, no path.
    """
    if fmt not in FORMATS:
        raise PathFileError(f"unknown path format {fmt!r}; valid choices: {', '.join(FORMATS)}")
    p = Path(file)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise PathFileError(f"path file {str(file)!r} cannot be read: "
                            f"{getattr(exc, 'strerror', None) or exc}") from None
    if fmt == "auto":
        fmt = {".json": "json", ".csv": "csv"}.get(p.suffix.lower(), "ompl")
    if fmt == "json":
        try:
            doc = json.loads(text)
        except ValueError as exc:
            raise PathFileError(f"path file {str(file)!r} is not valid JSON ({exc})") from None
        rows = doc.get("path", None) if isinstance(doc, dict) else doc
        if isinstance(doc, dict) and rows is None:
            raise PathFileError(f"path file {str(file)!r}: no \"path\" in this JSON (a plan without a solution?); "
                                "expected our plan JSON or a list of configurations")

        def where(i: int) -> str:
            return f"path[{i}]"
    else:
        lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
        rows = list(csv.reader(io.StringIO("\n".join(lines)))) if fmt == "csv" else [ln.split() for ln in lines]
        if fmt == "csv" and rows and not _numeric(rows[0]):
            rows, lines = rows[1:], lines[1:]  # a header

        def where(i: int) -> str:
            return f"line {text.splitlines().index(lines[i]) + 1}"
    if not isinstance(rows, list) or not rows:
        raise PathFileError(f"path file {str(file)!r} holds no configuration (format {fmt})")
    out = []
    for i, row in enumerate(rows):
        try:
            out.append(np.array([float(x) for x in row], dtype=float))
        except (TypeError, ValueError):
            raise PathFileError(f"path file {str(file)!r}, {where(i)}: {row!r} is not a list of numbers "
                                f"(read as {fmt}; the formats: json, csv, ompl)") from None
        if len(out[-1]) != len(out[0]):
            raise PathFileError(f"path file {str(file)!r}, {where(i)}: {len(out[-1])} numbers, the first "
                                f"configuration has {len(out[0])}")
    return np.array(out)


def _numeric(row) -> bool:
    try:
        [float(x) for x in row]
    except ValueError:
        return False
    return True
