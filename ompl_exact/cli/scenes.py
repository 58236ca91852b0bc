"""``ompl-exact scenes``: list the built-in scenes, show one, export one to a scene file.

    ompl-exact scenes                                   # table of every built-in scene
    ompl-exact scenes cage                              # details of one scene (or a .toml file)
    ompl-exact scenes cage -o wire_radius=0.002         # with loading options (TOML values)
    ompl-exact scenes cage --export cage.toml           # write it as a scene file

The scenes are :func:`scenes.load`'s; this module prints and exports them. Exit codes: 0 ok,
2 bad input of any kind (unknown scene name or option, malformed scene file, missing mesh,
unreadable file, unwritable ``--export`` path), with a one-line error naming it.
"""

from __future__ import annotations

import argparse
import sys
import time
import tomllib

import numpy as np

from ompl_exact.errors import InvalidArgumentError, OmplExactError

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``scenes`` subcommand's arguments to ``parser``."""
    parser.add_argument("scene", nargs="?", help="built-in scene name or scene file (.toml); omit for the table")
    parser.add_argument("--export", metavar="FILE.toml", help="write the scene as a TOML scene file")
    parser.add_argument("-o", "--option", action="append", default=[], metavar="KEY=VALUE",
                        help="loading option of a built-in scene, VALUE in TOML syntax (repeatable), "
                             "e.g. -o wire_radius=0.002 -o 'size=[1.4, 1.4, 1.4]'")


def _parse_options(items: list[str]) -> dict:
    opts = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InvalidArgumentError(f"option {item!r} must look like KEY=VALUE")
        try:
            opts[key] = tomllib.loads(f"v = {text.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            opts[key] = text.strip()          # bare words are strings
    return opts


def _table(out) -> None:
    import scenes  # noqa: PLC0415 (the CLI imports the upper floors on use)

    rows = []
    for name in scenes.names():
        t = time.perf_counter()
        s = scenes.load(name)
        dt = time.perf_counter() - t
        f = s.figures
        rows.append((name, s.paper, str(f["dof"]), str(f["bodies"]), str(f["pairs"]),
                     f"{f['obstacle_triangles']:,}", f"{dt:.2f}", s.description))
    head = ("scene", "paper", "DOF", "bodies", "pairs", "obst. tri", "load s", "description")
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(len(head) - 1)]
    right = {2, 3, 4, 5, 6}

    def fmt(r):
        cells = [r[i].rjust(widths[i]) if i in right else r[i].ljust(widths[i]) for i in range(len(widths))]
        return "  ".join(cells + [r[-1]])

    print(fmt(head), file=out)
    print("  ".join("-" * w for w in widths) + "  " + "-" * 11, file=out)
    for r in rows:
        print(fmt(r), file=out)


def _vec(q: np.ndarray) -> str:
    return "[" + ", ".join(f"{x:.4f}" for x in q) + "]"


def _details(scene, load_time: float, out) -> None:
    f = scene.figures
    w = scene.world
    print(f"scene        {scene.name}" + (f"  ({scene.paper})" if scene.paper else ""), file=out)
    if scene.description:
        print(f"description  {scene.description}", file=out)
    print(f"figures      {f['dof']} DOF, {f['bodies']} bodies, {f['pairs']} collision pairs, "
          f"{f['obstacle_triangles']:,} obstacle triangles, {f['robot_triangles']:,} robot triangles", file=out)
    print(f"load time    {load_time:.3f} s", file=out)
    print(f"start        {_vec(scene.start)}", file=out)
    if scene.goal is not None:
        print(f"goal         {_vec(scene.goal)}", file=out)
    else:
        g = scene.goal_region
        print(f"goal region  every one of {len(g.bodies)} bodies below z = {g.below_z} m "
              f"(start: top at {g.height(w, scene.start):.3f} m)", file=out)
        print(f"goal state   {_vec(g.seed)}", file=out)
    changed = [i for i in range(w.nq) if scene.lower[i] != w.lower[i] or scene.upper[i] != w.upper[i]]
    bounds = "joint limits" if not changed else f"planning bounds differ from the limits on {len(changed)} joints"
    print(f"bounds       {bounds}", file=out)
    print("joints       " + ", ".join(f"{n} [{lo:.3g}, {hi:.3g}]" for n, lo, hi in
                                     zip(w.joint_names, scene.lower, scene.upper)), file=out)
    print("bodies", file=out)
    for b in w.bodies:
        who = "obstacle" if b.owner is None else f"robot {b.owner!r}" if b.owner else "robot"
        print(f"  {b.name:28s} {who:14s} link {b.link:22s} {b.triangles:>7,} tri", file=out)


def run(args: argparse.Namespace, out=None, err=None) -> int:
    """Run the subcommand; returns the exit code."""
    import scenes  # noqa: PLC0415 (the CLI imports the upper floors on use)

    out = out or sys.stdout
    err = err or sys.stderr
    try:
        opts = _parse_options(args.option or [])
        if args.scene is None:
            if opts or args.export:
                print("error: --option and --export need a scene name", file=err)
                return 2
            _table(out)
            return 0
        t = time.perf_counter()
        scene = scenes.load(args.scene, **opts)
        dt = time.perf_counter() - t
        if args.export:
            path = scenes.export(scene, args.export)
            print(f"wrote {path} (scene {scene.name!r})", file=out)
            return 0
        _details(scene, dt, out)
        return 0
    except OmplExactError as exc:
        # Bad input of any kind (unknown name, bad option, malformed file, missing mesh): exit
        # code 2, as every other ompl-exact subcommand.
        print(f"error: {exc}", file=err)
        return 2
    except OSError as exc:
        what = f"cannot write {args.export}" if args.export else f"cannot read {args.scene}"
        print(f"error: {what}: {exc.strerror or exc}", file=err)
        return 2
