"""Replay a certificate: ``ompl-exact verify``.

    ompl-exact verify --scene cage cert.json [--path path.json]

Checks ``cert.json`` (written by ``ompl-exact certify --certificate`` or ``ompl-exact plan
--certificate``) against the scene with :func:`ompl_exact.verify` — its own motion bounds and coal
queries, no search — and, with ``--path``, that it is the certificate of that path (same
configurations, bit for bit after reading).

Exit codes: 0 = the certificate verifies and proves the path collision-free; 1 = it does not
verify (the first failing entry is printed), or it verifies a *collision* (the path is not
free); 2 = bad input (unknown scene, unreadable, truncated or malformed certificate, unreadable
path). So ``ompl-exact verify ... && run_the_path`` never runs an unproven path.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from ompl_exact.errors import CertificateFormatError

from .certify import FORMATS, Progress, read_path

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scene", required=True, metavar="NAME|FILE.toml", help="built-in scene or scene file")
    parser.add_argument("certificate", metavar="CERT.json", help="the certificate")
    parser.add_argument("--path", default=None, metavar="PATH", help="also check it certifies this path")
    parser.add_argument("--format", default="auto", choices=FORMATS, help="format of --path (default: by extension)")
    parser.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def run(args: argparse.Namespace, out=None) -> int:
    import scenes
    import ompl_exact as oe

    out = out or sys.stdout
    try:
        text = Path(args.certificate).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise CertificateFormatError(f"certificate {args.certificate!r} cannot be read: "
                                     f"{getattr(exc, 'strerror', None) or exc}") from None
    cert = oe.PathCertificate.from_json(text)
    world = scenes.load(args.scene).world
    if args.path is not None:
        path = read_path(args.path, args.format)
        if path.shape != cert.path.shape or not np.array_equal(path, cert.path):
            print(f"NOT VERIFIED: the certificate is for another path ({len(cert.path)} configurations; "
                  f"{args.path} has {len(path)}" + (", different values" if path.shape == cert.path.shape else "")
                  + ")", file=out)
            return 1
    v = oe.verify(world, cert, progress=Progress(args.quiet, "verify"))
    where = "" if v.segment is None else f" (segment {v.segment}" + (
        f", pair {v.pair[0]} / {v.pair[1]}" if v.pair else "") + (
        f", t in [{v.interval[0]:.6g}, {v.interval[1]:.6g}]" if v.interval else "") + ")"
    if not v.ok:
        print(f"NOT VERIFIED: {v.reason}{where}", file=out)
        return 1
    work = f"{v.segments} segments, {v.entries} entries, {v.distance_queries} coal queries, {v.seconds * 1e3:.1f} ms"
    if cert.free:
        print(f"VERIFIED collision-free ({work}); clearance lower bound {1e3 * v.clearance_bound:.3f} mm"
              if v.clearance_bound is not None else f"VERIFIED collision-free ({work})", file=out)
        return 0
    w = cert.witness
    print(f"VERIFIED COLLISION: segment {w.segment} at t = {w.t:.6f}, {w.pair[0]} and {w.pair[1]} within "
          f"{w.distance_bound:g} m; segments before it free ({work})", file=out)
    return 1
