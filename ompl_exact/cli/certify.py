"""Certify a path from any planner: ``ompl-exact certify``.

    ompl-exact certify --scene cage path.json --certificate cert.json --html view.html
    ompl-exact certify --scene my_cell.toml path.csv --clearance 0.002 --strict

The path is read from our plan JSON (``ompl-exact plan --out``: its ``path``; a bare JSON list of
configurations works too), CSV (one configuration per row, a header row allowed) or OMPL's
``PathGeometric.printAsMatrix`` text (one configuration per line, numbers separated by spaces);
``--format`` defaults from the extension (.json, .csv, anything else: ompl). Configurations in
the scene's joint order, [rad] / [m].

Exit codes: 0 = certified collision-free; 1 = colliding (the first collision is printed: segment,
t, body pair, configuration); 2 = bad input (unknown scene, unreadable path, wrong dimension,
NaN, outside the joint limits, fewer than two configurations). Progress on stderr for long paths
(``--quiet`` silences it). ``--verify`` replays the certificate with :func:`ompl_exact.verify`
and prints its cost relative to certifying.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
import time
from pathlib import Path

import numpy as np

from ompl_exact.errors import InvalidArgumentError, PathFileError

__all__ = ["add_arguments", "run", "read_path", "FORMATS", "EXIT_CERTIFIED", "EXIT_COLLIDING", "EXIT_BAD_INPUT"]

FORMATS = ("auto", "json", "csv", "ompl")
EXIT_CERTIFIED, EXIT_COLLIDING, EXIT_BAD_INPUT = 0, 1, 2


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scene", required=True, metavar="NAME|FILE.toml", help="built-in scene or scene file")
    parser.add_argument("path", metavar="PATH", help="the path: plan JSON, CSV or OMPL printAsMatrix text")
    parser.add_argument("--format", default="auto", choices=FORMATS, help="path file format (default: by extension)")
    parser.add_argument("--clearance", type=float, default=1e-3, metavar="DELTA", help="δ [m] (default 1e-3)")
    parser.add_argument("--strict", action="store_true", help="prove every pair > δ apart along the whole path")
    parser.add_argument("--certificate", default=None, metavar="OUT.json", help="write the certificate (JSON)")
    parser.add_argument("--html", default=None, metavar="VIEW.html", help="write a page animating the path")
    parser.add_argument("--verify", action="store_true", help="replay the certificate and print verify/certify cost")
    parser.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def read_path(file: str, fmt: str = "auto") -> np.ndarray:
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
        raise PathFileError(f"path file {file!r} cannot be read: {getattr(exc, 'strerror', None) or exc}") from None
    if fmt == "auto":
        fmt = {".json": "json", ".csv": "csv"}.get(p.suffix.lower(), "ompl")
    if fmt == "json":
        try:
            doc = json.loads(text)
        except ValueError as exc:
            raise PathFileError(f"path file {file!r} is not valid JSON ({exc})") from None
        rows = doc.get("path", None) if isinstance(doc, dict) else doc
        if isinstance(doc, dict) and rows is None:
            raise PathFileError(f"path file {file!r}: no \"path\" in this JSON (a plan without a solution?); "
                                "expected our plan JSON or a list of configurations")
        where = lambda i: f"path[{i}]"  # noqa: E731
    else:
        lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
        rows = list(csv.reader(io.StringIO("\n".join(lines)))) if fmt == "csv" else [ln.split() for ln in lines]
        if fmt == "csv" and rows and not _numeric(rows[0]):
            rows, lines = rows[1:], lines[1:]  # a header
        where = lambda i: f"line {text.splitlines().index(lines[i]) + 1}"  # noqa: E731
    if not isinstance(rows, list) or not rows:
        raise PathFileError(f"path file {file!r} holds no configuration (format {fmt})")
    out = []
    for i, row in enumerate(rows):
        try:
            out.append(np.array([float(x) for x in row], dtype=float))
        except (TypeError, ValueError):
            raise PathFileError(f"path file {file!r}, {where(i)}: {row!r} is not a list of numbers "
                                f"(format {fmt}; use --format json|csv|ompl)") from None
        if len(out[-1]) != len(out[0]):
            raise PathFileError(f"path file {file!r}, {where(i)}: {len(out[-1])} numbers, the first configuration "
                                f"has {len(out[0])}")
    return np.array(out)


def _numeric(row) -> bool:
    try:
        [float(x) for x in row]
    except ValueError:
        return False
    return True


class Progress:
    """At most one stderr line every ``interval`` seconds."""

    def __init__(self, quiet: bool, what: str, interval: float = 1.0):
        self.quiet, self.what, self.interval, self.last = quiet, what, interval, time.perf_counter()

    def __call__(self, done: int, total: int) -> None:
        now = time.perf_counter()
        if not self.quiet and (now - self.last >= self.interval or done == total) and total >= 20:
            print(f"{self.what}: {done}/{total} segments", file=sys.stderr, flush=True)
            self.last = now


def _check_writable(option: str, path: str | None) -> None:
    if path is None:
        return
    p = Path(path)
    if p.is_dir() or not (p.parent if str(p.parent) else Path(".")).is_dir():
        raise InvalidArgumentError(f"{option} {path!r}: not a writable file path (directory missing or a directory)")


def run(args: argparse.Namespace, out=None) -> int:
    import scenes
    import ompl_exact as oe

    out = out or sys.stdout
    _check_writable("--certificate", args.certificate)
    _check_writable("--html", args.html)
    if not (np.isfinite(args.clearance) and 0 <= args.clearance <= 1):
        raise InvalidArgumentError(f"--clearance must be in [0, 1] metres, got {args.clearance!r}")
    world = scenes.load(args.scene).world
    path = read_path(args.path, args.format)
    if path.shape[1] != world.nq:
        raise PathFileError(f"path file {args.path!r}: configurations have {path.shape[1]} numbers; scene "
                            f"{args.scene!r} has {world.nq} joints ({', '.join(world.joint_names)})")
    cert = oe.certify(world, path, args.clearance, strict=args.strict, progress=Progress(args.quiet, "certify"))
    for line in summary(cert, world):
        print(line, file=out)
    if args.verify:
        v = oe.verify(world, cert, progress=Progress(args.quiet, "verify"))
        print(f"verify: {'VERIFIED' if v.ok else 'FAILED: ' + str(v.reason)} in {v.seconds * 1e3:.1f} ms "
              f"({v.entries} entries, {v.distance_queries} coal queries); certify took {cert.seconds * 1e3:.1f} ms "
              f"({cert.backend} backend): verify/certify = {v.seconds / max(cert.seconds, 1e-9):.3g}", file=out)
    if args.certificate is not None:
        try:
            Path(args.certificate).write_text(cert.to_json() + "\n", encoding="utf-8")
        except OSError as exc:
            raise InvalidArgumentError(f"--certificate {args.certificate!r}: cannot write: "
                                       f"{exc.strerror or exc}") from None
    if args.html is not None:
        from .plan import write_view

        try:
            write_view(args.html, world, list(path), f"{args.scene}: certify", "\n".join(summary(cert, world)),
                       certificate=cert)
        except OSError as exc:
            raise InvalidArgumentError(f"--html {args.html!r}: cannot write: {exc.strerror or exc}") from None
    return EXIT_CERTIFIED if cert.free else EXIT_COLLIDING


def summary(cert, world) -> list[str]:
    """Human-readable lines on a :class:`~ompl_exact.PathCertificate`."""
    n = len(cert.path) - 1
    mode = f"{'strict ' if cert.strict else ''}clearance {cert.clearance:g} m"
    if cert.free:
        sc = np.array(cert.segment_clearance)
        return [f"CERTIFIED collision-free ({mode}): {n} segments, {sum(len(e) for e in cert.entries)} certificate "
                f"entries, {cert.seconds:.3f} s",
                f"clearance lower bound along the path {1e3 * sc.min():.3f} mm (per segment {1e3 * sc.min():.3f} .. "
                f"{1e3 * sc.max():.3f} mm)"]
    w = cert.witness
    q = np.array2string(np.asarray(w.q), precision=6, separator=", ", max_line_width=10**6)
    return [f"COLLISION ({mode}): segment {w.segment} of {n} (configurations {w.segment} -> {w.segment + 1}) at "
            f"t = {w.t:.6f}: {w.pair[0]} and {w.pair[1]} are within {w.distance_bound:g} m",
            f"configuration {q}",
            f"segments 0..{w.segment - 1} proven free" if w.segment else "no earlier segment",
            ] + ([f"[0, {w.t_free:.6f}] of segment {w.segment} proven free"] if w.t_free is not None else [])
