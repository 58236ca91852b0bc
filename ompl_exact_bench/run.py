"""Re-run the paper's experiments: ``ompl-exact bench EXPERIMENT`` (through :mod:`ompl_exact.cli.bench`).

    ompl-exact bench EXPERIMENT [--scenes NAME ...] [--n N] [--seed S]
                     [--workers K | --dask tcp://host:port] [--out DIR]
                     [--param KEY=VALUE ...] [--tiny] [--quiet]

EXPERIMENT is one of ``greedy-dist`` (Table 1), ``bounds`` (Fig. 5), ``colliding-segments``
(Table 2), ``free-segments`` (Table 3), ``planners`` (Table 4), ``smoothing`` (Table 5), or

* ``all`` — the six in that order, then ``DIR/RESULTS.md`` with every table and plot;
* ``report`` — rebuild the tables, CSVs, plots and ``RESULTS.md`` from the JSON files in DIR;
* ``list`` — the experiments with their scenes, ``--n`` meaning and parameters.

Each experiment writes ``DIR/NAME.json`` (every trial's record, settings, versions, date),
``DIR/NAME.md`` (our numbers beside the paper's), ``DIR/NAME.csv`` and ``DIR/NAME.png``;
``planners`` also ``DIR/planners-SCENE.log`` (OMPL benchmark logs) and ``DIR/planners.db``
(Planner Arena database). ``--tiny`` is the test-suite size (seconds, not hours).

Exit codes: 0 done; 1 a trial failed (message and traceback in ``DIR/NAME.error.txt``);
2 bad input (unknown experiment/scene/parameter, n <= 0, unreachable Dask scheduler,
unwritable output directory), one line on stderr.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ompl_exact.errors import InvalidArgumentError, UnknownNameError

from . import experiments as ex
from . import report
from .executors import DEFAULT_DASK_TIMEOUT, TrialError, make_executor

__all__ = ["add_arguments", "run"]

_SPECIAL = ("all", "report", "list")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``ompl-exact bench`` (module docstring)."""
    parser.add_argument("experiment", metavar="EXPERIMENT",
                        help=f"one of {', '.join(ex.EXPERIMENTS)}, or {', '.join(_SPECIAL)}")
    parser.add_argument("--scenes", nargs="+", metavar="NAME", default=None,
                        help="scenes (default: the paper's scenes of the experiment; bounds: planar ur5 panda)")
    parser.add_argument("--n", type=int, default=None, metavar="N",
                        help="items per scene (configurations, segments, runs; see 'list'); default: the paper's "
                             "(with 'all' it applies to every experiment: usually leave it out)")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="base random seed (default 0)")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--workers", type=int, default=1, metavar="K",
                       help="local worker processes (default 1 = run in this process)")
    group.add_argument("--dask", default=None, metavar="ADDRESS",
                       help="run trials on a Dask scheduler, e.g. tcp://127.0.0.1:8786")
    parser.add_argument("--dask-timeout", type=float, default=DEFAULT_DASK_TIMEOUT, metavar="S",
                        help=f"seconds to wait for the Dask scheduler (default {DEFAULT_DASK_TIMEOUT:g})")
    parser.add_argument("--out", default="results", metavar="DIR", help="output directory (default ./results)")
    parser.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                        help="experiment parameter (JSON value), repeatable; see 'ompl-exact bench list'")
    parser.add_argument("--tiny", action="store_true", help="test-suite size: tiny n, one scene, short limits")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def _parse_params(items: list[str]) -> dict:
    out = {}
    for item in items:
        if "=" not in item:
            raise InvalidArgumentError(f"--param expects KEY=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        try:
            out[k.strip()] = json.loads(v)
        except json.JSONDecodeError:
            out[k.strip()] = v
    return out


def _list() -> str:
    lines = []
    for name in ex.EXPERIMENTS:
        e = ex.experiment(name)
        lines.append(f"{name}: {e.title}")
        lines.append(f"  --n: {e.n_meaning} (default {e.default_n}, --tiny {e.tiny_n})")
        lines.append(f"  scenes: {' '.join(e.scene_names())} (default: {' '.join(e.default_scenes())})")
        if e.defaults:
            lines.append("  params: " + ", ".join(f"{k}={json.dumps(v)}" for k, v in e.defaults.items()))
    return "\n".join(lines)


def _plan(args) -> list[tuple[str, dict]]:
    """(experiment, run_experiment kwargs) for every experiment to run, all validated."""
    params = _parse_params(args.param)
    names = list(ex.ORDER) if args.experiment == "all" else [args.experiment]
    for name in names:
        ex.experiment(name)  # unknown names raise, listing the valid ones
    plans = []
    used_params, used_scenes = set(), set()
    for name in names:
        e = ex.experiment(name)
        scenes = args.scenes
        if args.experiment == "all" and scenes:
            scenes = [s for s in scenes if s in e.scene_names()]
            used_scenes.update(scenes)
            if not scenes:
                continue
        p = {k: v for k, v in params.items() if k in e.defaults} if args.experiment == "all" else params
        used_params.update(p)
        kwargs = {"scenes": scenes, "n": args.n, "seed": args.seed, "out": Path(args.out), "params": p,
                  "tiny": args.tiny}
        ex.make_context(name, **kwargs)       # validates names and values before any work
        plans.append((name, kwargs))
    if args.experiment == "all":
        for s in args.scenes or []:
            if s not in used_scenes:
                valid = sorted({v for n in names for v in ex.experiment(n).scene_names()})
                raise UnknownNameError("scene", s, valid)
        for k in params:
            if k not in used_params:
                valid = sorted({v for n in names for v in ex.experiment(n).defaults})
                raise UnknownNameError("parameter", k, valid)
    return plans


def run(args) -> int:
    """Run ``ompl-exact bench``; returns the exit code (module docstring)."""
    if args.experiment == "list":
        print(_list())
        return 0
    if args.experiment == "report":
        out = report.check_output_dir(args.out)
        docs = []
        for name in ex.ORDER:
            path = out / f"{name}.json"
            if path.exists():
                files = ex.render(path)
                docs.append(ex.load_result(path))     # headlines from the recomputed summary too
                print(f"{name}: " + ", ".join(str(f) for f in files))
        if not docs:
            raise InvalidArgumentError(f"--out {str(out)!r} holds no benchmark JSON files to report on")
        print(ex.results_page(out, docs, report.environment()["command"]))
        return 0
    plans = _plan(args)
    if args.workers is not None and args.workers < 1:
        raise InvalidArgumentError(f"--workers must be >= 1, got {args.workers}")
    out = report.check_output_dir(args.out)
    docs = []
    with make_executor(args.workers if args.dask is None else None, args.dask, args.dask_timeout) as executor:
        if not args.quiet:
            print(f"ompl-exact bench: running on {executor.describe()}, output in {out}/", file=sys.stderr)
        for name, kwargs in plans:
            try:
                doc = ex.run_experiment(name, executor=executor, progress=not args.quiet, **kwargs)
            except TrialError as exc:
                err = out / f"{name}.error.txt"
                err.write_text(str(exc) + "\n")
                print(f"ompl-exact bench: {name}: {str(exc).splitlines()[0]} (details in {err})", file=sys.stderr)
                return 1
            docs.append(doc)
            print(f"{name}: {doc['elapsed_s']:.1f} s -> " + ", ".join(doc.get("files", [])))
    if args.experiment == "all" and docs:
        print(ex.results_page(out, docs, _command(docs)))
    return 0


def _command(docs: list[dict]) -> str:
    return docs[0]["environment"].get("command", "ompl-exact bench") if docs else "ompl-exact bench"
