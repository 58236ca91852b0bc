"""The ``ompl-exact`` command line: one subcommand per task, each a thin wrapper over the library.

    ompl-exact check   exact checker vs OMPL's discrete validator on random segments
    ompl-exact scenes  list, show or export the built-in scenes
    ompl-exact plan    one planning query on a scene
    ompl-exact bench   the paper's experiments
    ompl-exact certify certify a path from any planner (JSON, CSV, OMPL text)
    ompl-exact verify  replay a certificate with the independent verifier

Every subcommand module defines ``add_arguments(parser)`` and ``run(args) -> int``. Bad input
(unknown names, bad values) ends with a one-line error and exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from ompl_exact.errors import OmplExactError

__all__ = ["main", "COMMANDS"]

#: name -> (module, one-line help)
COMMANDS = {
    "check": ("ompl_exact_bench.check", "exact checker vs OMPL's discrete validator on random segments"),
    "scenes": ("scenes.cli", "list, show or export the built-in scenes"),
    "plan": ("ompl_exact_bench.plan", "run one planning query on a scene"),
    "bench": ("ompl_exact_bench.run", "the paper's experiments (tables and plots)"),
    "certify": ("ompl_exact_bench.certify", "certify a path from any planner (exit 0 free, 1 colliding, 2 bad input)"),
    "verify": ("ompl_exact_bench.verify_cli", "replay a path certificate (exit 0 verified free, 1 not, 2 bad input)"),
}


def _parser() -> tuple[argparse.ArgumentParser, dict]:
    parser = argparse.ArgumentParser(prog="ompl-exact", description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    modules = {}
    for name, (module_name, help_text) in COMMANDS.items():
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name == module_name:  # that part of the project is not installed/written
                continue
            raise
        p = sub.add_parser(name, help=help_text, description=module.__doc__.split("\n\n")[0]
                           if module.__doc__ else help_text)
        module.add_arguments(p)
        modules[name] = module
    return parser, modules


def main(argv: list[str] | None = None) -> int:
    parser, modules = _parser()
    args = parser.parse_args(argv)
    if not args.command:
        parser.print_help()
        return 2
    try:
        return int(modules[args.command].run(args) or 0)
    except OmplExactError as exc:
        print(f"ompl-exact {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"ompl-exact {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
