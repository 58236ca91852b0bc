"""The ``ompl-exact`` command line: one subcommand per task, each a thin wrapper over the library.

    ompl-exact plan    one planning query on a scene, certified (planners.query)
    ompl-exact certify certify a path from any planner (ompl_exact.certify)
    ompl-exact verify  replay a certificate with the independent verifier (ompl_exact.verify)
    ompl-exact check   exact checker vs OMPL's discrete validator on random segments
    ompl-exact scenes  list, show or export the built-in scenes
    ompl-exact bench   the paper's experiments (ompl_exact_bench)

Each subcommand is a module of this package defining ``add_arguments(parser)`` and
``run(args) -> int``. The CLI is the one part of :mod:`ompl_exact` that uses the floors above the
core (:mod:`planners`, :mod:`scenes`, :mod:`ompl_exact_bench`), and only inside those functions:
importing :mod:`ompl_exact` — or this package — never imports them. A subcommand whose module or
dependencies cannot be imported is listed in ``--help`` as "unavailable: <reason>", and running it
prints the import error and exits with 2.

Bad input (unknown names, bad values) ends with a one-line error and exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from ompl_exact.errors import OmplExactError

__all__ = ["main", "COMMANDS", "EXIT_BAD_INPUT"]

#: Exit code of every subcommand on bad input (and of an unavailable subcommand).
EXIT_BAD_INPUT = 2

#: name -> (module, one-line help)
COMMANDS = {
    "plan": ("ompl_exact.cli.plan", "run one planning query on a scene"),
    "certify": ("ompl_exact.cli.certify", "certify a path from any planner (exit 0 free, 1 colliding, 2 bad input)"),
    "verify": ("ompl_exact.cli.verify", "replay a path certificate (exit 0 verified free, 1 not, 2 bad input)"),
    "check": ("ompl_exact.cli.check", "exact checker vs OMPL's discrete validator on random segments"),
    "scenes": ("ompl_exact.cli.scenes", "list, show or export the built-in scenes"),
    "bench": ("ompl_exact.cli.bench", "the paper's experiments (tables and plots)"),
}


class _Unavailable:
    """Stands for a subcommand that cannot be imported: says why and exits with 2."""

    def __init__(self, name: str, module_name: str, error: ImportError):
        self.name, self.module_name, self.error = name, module_name, error

    @property
    def reason(self) -> str:
        return str(self.error) or type(self.error).__name__

    def run(self, args) -> int:
        print(f"ompl-exact {self.name}: unavailable: {self.module_name} cannot be imported: "
              f"{type(self.error).__name__}: {self.reason}", file=sys.stderr)
        return EXIT_BAD_INPUT


def _load(name: str, module_name: str):
    """``(module, its arguments as a parent parser)``, or ``(_Unavailable, None)``.

    The module's ``add_arguments`` imports what its options need (planner names, experiments):
    an ImportError there makes the subcommand unavailable too.
    """
    try:
        module = importlib.import_module(module_name)
        options = argparse.ArgumentParser(add_help=False)
        module.add_arguments(options)
    except ImportError as exc:
        return _Unavailable(name, module_name, exc), None
    return module, options


def _parser() -> tuple[argparse.ArgumentParser, dict]:
    parser = argparse.ArgumentParser(prog="ompl-exact", description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    modules = {}
    for name, (module_name, help_text) in COMMANDS.items():
        module, options = _load(name, module_name)
        if options is None:
            sub.add_parser(name, help=f"unavailable: {module.reason}",
                           description=f"unavailable: {module_name} cannot be imported: {module.reason}")
        else:
            # add_arguments may set the description (bench: the benchmark runner's docstring).
            doc = options.description or (module.__doc__.split("\n\n")[0] if module.__doc__ else help_text)
            sub.add_parser(name, help=help_text, description=doc, parents=[options])
        modules[name] = module
    return parser, modules


def main(argv: list[str] | None = None) -> int:
    """Run ``ompl-exact`` with ``argv`` (default: the process's arguments); returns the exit code."""
    parser, modules = _parser()
    # Known arguments only, so that an unavailable subcommand's options reach it (and it says why
    # it cannot run) instead of an "unrecognized arguments" error.
    args, extra = parser.parse_known_args(argv)
    if extra and not isinstance(modules.get(args.command), _Unavailable):
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    if not args.command:
        parser.print_help()
        return EXIT_BAD_INPUT
    try:
        return int(modules[args.command].run(args) or 0)
    except OmplExactError as exc:
        print(f"ompl-exact {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"ompl-exact {args.command}: interrupted", file=sys.stderr)
        return 130
