"""Replay a certificate: ``ompl-exact verify``.

    ompl-exact verify --scene cage cert.json [--path path.json]

Checks ``cert.json`` (written by ``ompl-exact certify --certificate`` or ``ompl-exact plan
--certificate``) against the scene with :func:`ompl_exact.verify` — its own motion bounds and coal
queries, no search, every claim of the certificate re-derived — and, with ``--path``, that it is
the certificate of that path (same configurations, bit for bit after reading). What it prints is
the verifier's, never copied from the file.

Exit codes: 0 = the certificate verifies and proves the path collision-free; 1 = it does not
verify (the first failing entry is printed), or it verifies a *collision* (the path is not
free); 2 = bad input (unknown scene, unreadable, truncated or malformed certificate, unreadable
path). So ``ompl-exact verify ... && run_the_path`` never runs an unproven path.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ompl_exact.certify import PathCertificate
from ompl_exact.errors import CertificateFormatError
from ompl_exact.verify import verify

from ._output import Progress

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``ompl-exact verify`` (module docstring)."""
    from planners.path_files import FORMATS  # noqa: PLC0415 (the CLI imports the upper floors on use)

    parser.add_argument("--scene", required=True, metavar="NAME|FILE.toml", help="built-in scene or scene file")
    parser.add_argument("certificate", metavar="CERT.json", help="the certificate")
    parser.add_argument("--path", default=None, metavar="PATH", help="also check it certifies this path")
    parser.add_argument("--format", default="auto", choices=FORMATS, help="format of --path (default: by extension)")
    parser.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def run(args: argparse.Namespace, out=None) -> int:
    """Run ``ompl-exact verify``; returns the exit code (module docstring)."""
    import scenes  # noqa: PLC0415 (the CLI imports the upper floors on use)
    from planners.path_files import read_path  # noqa: PLC0415

    out = out or sys.stdout
    try:
        text = Path(args.certificate).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise CertificateFormatError(f"certificate {args.certificate!r} cannot be read: "
                                     f"{getattr(exc, 'strerror', None) or exc}") from None
    cert = PathCertificate.from_json(text)
    world = scenes.load(args.scene).world
    path = None if args.path is None else read_path(args.path, args.format)
    v = verify(world, cert, path=path, progress=Progress(args.quiet, "verify"))
    where = "" if v.segment is None else f" (segment {v.segment}" + (
        f", pair {v.pair[0]} / {v.pair[1]}" if v.pair else "") + (
        f", t in [{v.interval[0]:.6g}, {v.interval[1]:.6g}]" if v.interval else "") + ")"
    if not v.ok:
        print(f"NOT VERIFIED: {v.reason}{where}", file=out)
        return 1
    # Everything printed below is the verifier's (re-derived or checked by it), not the file's.
    mode = f"{'strict ' if v.strict else ''}clearance {v.clearance:g} m"
    work = f"{v.segments} segments, {v.entries} entries, {v.distance_queries} coal queries, {v.seconds * 1e3:.1f} ms"
    if v.free:
        print(f"VERIFIED collision-free, {mode} ({work}); clearance lower bound {1e3 * v.clearance_bound:.3f} mm"
              if v.clearance_bound is not None else f"VERIFIED collision-free, {mode} ({work})", file=out)
        return 0
    prefix = "" if v.t_free is None else f"; [0, {v.t_free:.6f}] of it free"
    print(f"VERIFIED COLLISION ({mode}): segment {v.witness_segment} at t = {v.witness_t:.6f}, {v.witness_pair[0]} and "
          f"{v.witness_pair[1]} within {v.witness_distance_bound:g} m; segments before it free{prefix} ({work})",
          file=out)
    return 1
