"""The paper's experiments as a registry, and the driver that runs one through an executor.

The experiments and their modules: :mod:`ompl_exact_bench.registry`.

Each experiment module defines an :class:`Experiment` object (what to run: scenes, item counts,
parameters, how to cut the work into :class:`~ompl_exact_bench.executors.Task` objects, how to
summarise and report) and a module-level ``run_trial(task) -> list[record]`` executed by the
workers. A record is ``{"item": i, "data": {...}, "timing": {...}}``: ``data`` is a pure function
of the task (identical on every executor), ``timing`` holds wall-clock measurements.

:func:`run_experiment` runs the phases of an experiment (most have one; ``free-segments`` first
finds the resolution a discrete checker needs, then times the free segments at it), writes
``<out>/<name>.json`` with every record, then the experiment's Markdown table, CSV and PNG plot.
:func:`render` rebuilds the tables and plots from an existing JSON file.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ompl_exact.errors import InvalidArgumentError, UnknownNameError

from . import report
from .executors import SerialExecutor, Task, chunks, run_tasks
from .registry import EXPERIMENTS, ORDER, trial_module

__all__ = ["EXPERIMENTS", "ORDER", "Experiment", "Context", "experiment", "trial_module", "run_experiment",
           "render", "load_result", "deterministic", "load_scene", "results_page"]


@dataclass
class Context:
    """One run of an experiment: what the user asked for, resolved and validated."""

    experiment: str
    scenes: list[str]
    n: int
    seed: int
    params: dict
    out: Path
    tiny: bool = False


@dataclass
class Experiment:
    """Description of an experiment (subclassed per module).

    Attributes:
        name: registry name.
        title: one line for the reports ("Table 1: ...").
        n_meaning: what ``--n`` counts.
        default_n: full-size ``n`` (the paper's).
        tiny_n: ``n`` of ``--tiny`` runs (the test suite's size).
        chunk: items per task (scheduling only; results do not depend on it).
        phases: phase names, run in order.
    """

    name: str = ""
    title: str = ""
    n_meaning: str = "items per scene"
    default_n: int = 1000
    tiny_n: int = 3
    chunk: int = 10
    phases: tuple[str, ...] = ("main",)
    defaults: Mapping = field(default_factory=dict)
    tiny_params: Mapping = field(default_factory=dict)

    # -- scenes
    def scene_names(self) -> list[str]:
        """Valid values of ``--scenes``."""
        raise NotImplementedError

    def default_scenes(self) -> list[str]:
        return self.scene_names()

    def tiny_scenes(self) -> list[str]:
        return self.default_scenes()[:1]

    # -- parameters
    def resolve_params(self, overrides: Mapping | None, tiny: bool) -> dict:
        """Defaults (tiny defaults with ``tiny``) updated with ``overrides``; unknown keys raise."""
        params = dict(self.defaults)
        if tiny:
            params.update(self.tiny_params)
        for k, v in dict(overrides or {}).items():
            if k not in self.defaults:
                raise UnknownNameError(f"parameter of experiment {self.name!r}", k, self.defaults)
            if v is not None:
                params[k] = v
        self.check_params(params)
        return params

    def check_params(self, params: dict) -> None:
        """Raise InvalidArgumentError for bad values (override per experiment)."""

    # -- work
    def plan(self, ctx: Context, phase: str, previous: Mapping[str, list[dict]]) -> list[Task]:
        """Tasks of ``phase`` (default: every scene's ``n`` items cut in chunks)."""
        return [Task(self.name, scene, k, (a, b), ctx.seed, ctx.params, phase)
                for scene in ctx.scenes for k, (a, b) in enumerate(chunks(ctx.n, self.chunk))]

    def summarize(self, doc: dict) -> dict:
        """Summary numbers from the full result document (JSON-compatible)."""
        raise NotImplementedError

    def write(self, doc: dict, out: Path) -> list[Path]:
        """Write the Markdown table, CSV and PNG; returns the paths."""
        raise NotImplementedError

    def headline(self, doc: dict) -> list[str]:
        """A few lines for the results page and the README."""
        return []


def experiment(name: str) -> Experiment:
    """The :class:`Experiment` registered as ``name``."""
    if name not in EXPERIMENTS:
        raise UnknownNameError("experiment", name, [*EXPERIMENTS, "all", "report", "list"])
    module = importlib.import_module(EXPERIMENTS[name])
    return module.EXPERIMENTS[name]


_SCENES: dict = {}


def load_scene(name: str):
    """``scenes.load(name)``, cached per process (worlds are never modified by the benchmarks)."""
    s = _SCENES.get(name)
    if s is None:
        import scenes  # noqa: PLC0415

        s = _SCENES[name] = scenes.load(name)
    return s


def _check_scenes(exp: Experiment, names: Sequence[str] | None, tiny: bool) -> list[str]:
    if not names:
        return exp.tiny_scenes() if tiny else exp.default_scenes()
    valid = exp.scene_names()
    out = []
    for s in names:
        if s not in valid:
            raise UnknownNameError(f"scene for experiment {exp.name!r}", s, valid)
        if s not in out:
            out.append(s)
    return out


def _check_n(n) -> None:
    if isinstance(n, bool) or not isinstance(n, int) or n <= 0:
        raise InvalidArgumentError(f"--n must be a positive integer, got {n!r}")


def _check_seed(seed) -> None:
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise InvalidArgumentError(f"--seed must be an integer in [0, 2^63), got {seed!r}")


def make_context(name: str, *, scenes: Sequence[str] | None = None, n: int | None = None, seed: int = 0,
                 out: Path | str = "results", params: Mapping | None = None, tiny: bool = False) -> Context:
    """Validate the arguments of an experiment run (before any work or output)."""
    exp = experiment(name)
    if n is None:
        n = exp.tiny_n if tiny else exp.default_n
    _check_n(n)
    _check_seed(seed)
    names = _check_scenes(exp, scenes, tiny)
    p = exp.resolve_params(params, tiny)
    return Context(name, names, int(n), int(seed), p, Path(out), tiny)


def run_experiment(name: str, *, scenes: Sequence[str] | None = None, n: int | None = None, seed: int = 0,
                   executor: SerialExecutor | None = None, out: Path | str = "results",
                   params: Mapping | None = None, tiny: bool = False, progress: bool = True,
                   write: bool = True) -> dict:
    """Run experiment ``name`` and write its files into ``out``; returns the result document.

    Args:
        scenes: scene names (default: the experiment's scenes of the paper).
        n: items per scene (see ``Experiment.n_meaning``); default the paper's count.
        seed: base seed; every item's generator derives from it.
        executor: where trials run (default: this process).
        params: experiment parameters overriding the defaults.
        tiny: the test-suite size (small ``n``, one scene, short limits).

    Raises:
        UnknownNameError, InvalidArgumentError: bad names or values (before any work).
        TrialError: a trial failed.
    """
    ctx = make_context(name, scenes=scenes, n=n, seed=seed, out=out, params=params, tiny=tiny)
    exp = experiment(name)
    if write:
        report.check_output_dir(ctx.out)
        _check_matplotlib()
    executor = executor or SerialExecutor()
    t0 = time.perf_counter()
    phases: dict[str, list[dict]] = {}
    for phase in exp.phases:
        tasks = exp.plan(ctx, phase, phases)
        label = name if len(exp.phases) == 1 else f"{name} ({phase})"
        phases[phase] = run_tasks(executor, tasks, label, progress)
    doc = {
        "schema": report.SCHEMA,
        "experiment": name,
        "title": exp.title,
        "seed": ctx.seed,
        "n": ctx.n,
        "n_meaning": exp.n_meaning,
        "scenes": ctx.scenes,
        "params": ctx.params,
        "tiny": ctx.tiny,
        "executor": executor.describe(),
        "environment": report.environment(),
        "elapsed_s": time.perf_counter() - t0,
        "phases": phases,
    }
    doc["summary"] = exp.summarize(doc)
    if write:
        files = [report.write_json(ctx.out / f"{name}.json", doc)]
        files += exp.write(doc, ctx.out)
        doc["files"] = [str(f) for f in files]
    return doc


def _check_matplotlib() -> None:
    try:
        import matplotlib  # noqa: F401, PLC0415
    except ImportError:
        raise InvalidArgumentError("the benchmark plots need matplotlib: pip install 'ompl-exact[bench]'") from None


def load_result(path: Path | str) -> dict:
    """An experiment's JSON file with its summary recomputed from the records (current code)."""
    path = Path(path)
    doc = report.read_json(path)
    if doc.get("schema") != report.SCHEMA:
        raise InvalidArgumentError(f"{path}: not an ompl-exact benchmark result (schema {doc.get('schema')!r})")
    doc["summary"] = experiment(doc["experiment"]).summarize(doc)
    return doc


def render(path: Path | str) -> list[Path]:
    """Rewrite the table, CSV and plot of an experiment from its JSON file."""
    doc = load_result(path)
    return experiment(doc["experiment"]).write(doc, Path(path).parent)


def deterministic(doc: dict) -> dict:
    """The executor-independent part of a result: every record's ``data`` per phase and task."""
    return {phase: [{"scene": r["scene"], "index": r["index"], "items": r["items"],
                     "records": [{"item": rec["item"], "data": rec["data"]} for rec in r["records"]]}
                    for r in results]
            for phase, results in doc["phases"].items()}


def records(doc: dict, phase: str = "main", scene: str | None = None) -> list[dict]:
    """All records of a phase (optionally of one scene), in item order."""
    out = []
    for r in doc["phases"].get(phase, []):
        if scene is None or r["scene"] == scene:
            out.extend(r["records"])
    return sorted(out, key=lambda rec: (rec.get("scene", ""), rec["item"]))


def results_page(out: Path, docs: Sequence[dict], command: str) -> Path:
    """``<out>/RESULTS.md``: every experiment's table and plot, and each one's command and date.

    Args:
        command: the command that builds this page (``ompl-exact bench all ...`` or ``... report``).
    """
    out = Path(out)
    # Each experiment records the command and date of its own run; list them all (a results
    # directory may hold experiments run one by one, rebuilt with `ompl-exact bench report`).
    env = docs[0]["environment"] if docs else {}
    lines = ["# Benchmark results", "",
             f"Rebuilt by `{command}`; machine: {env.get('host', '?')}, {env.get('cpu_count', '?')} CPUs. "
             "The paper's numbers are from a 1 GHz Pentium III: compare ratios, not absolute times.", "",
             "| experiment | command | date |", "|:---|:---|:---|"]
    for doc in docs:
        e = doc["environment"]
        lines.append(f"| {doc['experiment']} | `{e.get('command', '?')}` | {e.get('date', '?')} |")
    lines.append("")
    heads = []
    for doc in docs:
        exp = experiment(doc["experiment"])
        heads += [f"- {h}" for h in exp.headline(doc)]
    if heads:
        lines += ["## Headlines", "", *heads, ""]
    for doc in docs:
        md = out / f"{doc['experiment']}.md"
        if md.exists():
            text = md.read_text().strip()
            # demote the experiment's own title one level
            lines += ["#" + text if text.startswith("# ") else text, ""]
        if (out / f"{doc['experiment']}.png").exists():
            lines += [f"![{doc['experiment']}]({doc['experiment']}.png)", ""]
    path = out / "RESULTS.md"
    path.write_text("\n".join(lines) + "\n")
    return path
