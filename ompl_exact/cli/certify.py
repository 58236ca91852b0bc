"""Certify a path from any planner: ``ompl-exact certify``.

    ompl-exact certify --scene cage path.json --certificate cert.json --html view.html
    ompl-exact certify --scene my_cell.toml path.csv --clearance 0.002 --strict

The path is read from our plan JSON (``ompl-exact plan --out``: its ``path``; a bare JSON list of
configurations works too), CSV (one configuration per row, a header row allowed) or OMPL's
``PathGeometric.printAsMatrix`` text (one configuration per line, numbers separated by spaces);
``--format`` defaults from the extension (.json, .csv, anything else: ompl). Configurations in
the scene's joint order, [rad] / [m]. Reading is :func:`planners.path_files.read_path`,
certifying :func:`ompl_exact.certify`.

Exit codes: 0 = certified collision-free; 1 = colliding (the first collision is printed: segment,
t, body pair, configuration); 2 = bad input (unknown scene, unreadable path, wrong dimension,
NaN, outside the joint limits, fewer than two configurations). Progress on stderr for long paths
(``--quiet`` silences it). ``--verify`` replays the certificate with :func:`ompl_exact.verify`
and prints its cost relative to certifying.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from ompl_exact.certify import certify
from ompl_exact.errors import InvalidArgumentError, PathFileError
from ompl_exact.verify import verify

from ._output import Progress, check_writable, write_text

__all__ = ["add_arguments", "run", "summary", "EXIT_CERTIFIED", "EXIT_COLLIDING", "EXIT_BAD_INPUT"]

EXIT_CERTIFIED, EXIT_COLLIDING, EXIT_BAD_INPUT = 0, 1, 2


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``ompl-exact certify`` (module docstring)."""
    from planners.path_files import FORMATS  # noqa: PLC0415 (the CLI imports the upper floors on use)

    parser.add_argument("--scene", required=True, metavar="NAME|FILE.toml", help="built-in scene or scene file")
    parser.add_argument("path", metavar="PATH", help="the path: plan JSON, CSV or OMPL printAsMatrix text")
    parser.add_argument("--format", default="auto", choices=FORMATS, help="path file format (default: by extension)")
    parser.add_argument("--clearance", type=float, default=1e-3, metavar="DELTA", help="δ [m] (default 1e-3)")
    parser.add_argument("--strict", action="store_true", help="prove every pair > δ apart along the whole path")
    parser.add_argument("--certificate", default=None, metavar="OUT.json", help="write the certificate (JSON)")
    parser.add_argument("--html", default=None, metavar="VIEW.html", help="write a page animating the path")
    parser.add_argument("--verify", action="store_true", help="replay the certificate and print verify/certify cost")
    parser.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def run(args: argparse.Namespace, out=None) -> int:
    """Run ``ompl-exact certify``; returns the exit code (module docstring)."""
    import scenes  # noqa: PLC0415 (the CLI imports the upper floors on use)
    from planners.path_files import read_path  # noqa: PLC0415
    from scenes.view import write_view  # noqa: PLC0415

    out = out or sys.stdout
    check_writable("--certificate", args.certificate)
    check_writable("--html", args.html)
    if not (np.isfinite(args.clearance) and 0 <= args.clearance <= 1):
        raise InvalidArgumentError(f"--clearance must be in [0, 1] metres, got {args.clearance!r}")
    world = scenes.load(args.scene).world
    path = read_path(args.path, args.format)
    if path.shape[1] != world.nq:
        raise PathFileError(f"path file {args.path!r}: configurations have {path.shape[1]} numbers; scene "
                            f"{args.scene!r} has {world.nq} joints ({', '.join(world.joint_names)})")
    cert = certify(world, path, args.clearance, strict=args.strict, progress=Progress(args.quiet, "certify"))
    for line in summary(cert):
        print(line, file=out)
    if args.verify:
        v = verify(world, cert, progress=Progress(args.quiet, "verify"))
        print(f"verify: {'VERIFIED' if v.ok else 'FAILED: ' + str(v.reason)} in {v.seconds * 1e3:.1f} ms "
              f"({v.entries} entries, {v.distance_queries} coal queries); certify took {cert.seconds * 1e3:.1f} ms "
              f"({cert.backend} backend): verify/certify = {v.seconds / max(cert.seconds, 1e-9):.3g}", file=out)
    if args.certificate is not None:
        write_text("--certificate", args.certificate, cert.to_json() + "\n")
    if args.html is not None:
        try:
            write_view(args.html, world, list(path), f"{args.scene}: certify", "\n".join(summary(cert)),
                       certificate=cert)
        except OSError as exc:
            raise InvalidArgumentError(f"--html {args.html!r}: cannot write: {exc.strerror or exc}") from None
    return EXIT_CERTIFIED if cert.free else EXIT_COLLIDING


def summary(cert) -> list[str]:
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
