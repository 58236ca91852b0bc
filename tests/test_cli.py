"""The ``ompl-exact`` dispatcher (ompl_exact.cli): every subcommand listed, one that cannot be
imported says why (in --help, and exit code 2 with the import error when run), and importing the
core or its CLI package loads none of the floors above it."""

from __future__ import annotations

import subprocess
import sys

import pytest

from ompl_exact import cli


def test_every_subcommand_is_listed(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for name in ("plan", "certify", "verify", "check", "scenes", "bench"):
        assert name in out
    assert "unavailable" not in out


def test_a_missing_module_is_listed_as_unavailable_and_exits_2(monkeypatch, capsys):
    monkeypatch.setenv("COLUMNS", "200")        # argparse wraps help at the terminal's width
    monkeypatch.setitem(cli.COMMANDS, "ghost", ("ompl_exact.cli.no_such_subcommand", "a subcommand not written"))
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "ghost unavailable: No module named 'ompl_exact.cli.no_such_subcommand'" in out
    assert cli.main(["ghost", "--any", "option"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ompl-exact ghost: unavailable: ompl_exact.cli.no_such_subcommand cannot be imported")
    assert "ModuleNotFoundError" in err


def test_a_missing_dependency_makes_a_subcommand_unavailable(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("COLUMNS", "200")
    # A subcommand module that imports, but whose options need a package that is not installed.
    (tmp_path / "ghost_subcommand.py").write_text(
        '"""A subcommand whose dependency is missing."""\n'
        "def add_arguments(parser):\n"
        "    import ompl_exact_no_such_dependency  # noqa: F401\n"
        "def run(args):\n"
        "    return 0\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setitem(cli.COMMANDS, "ghost", ("ghost_subcommand", "needs a missing package"))
    assert cli.main(["ghost"]) == 2
    err = capsys.readouterr().err
    assert "ompl-exact ghost: unavailable" in err and "No module named 'ompl_exact_no_such_dependency'" in err
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    assert "unavailable: No module named 'ompl_exact_no_such_dependency'" in " ".join(capsys.readouterr().out.split())


def test_unknown_options_of_an_available_subcommand_are_still_errors(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["scenes", "--no-such-option"])
    assert exc.value.code == 2
    assert "unrecognized arguments: --no-such-option" in capsys.readouterr().err


def test_the_core_and_its_cli_import_no_upper_floor():
    code = ("import sys, ompl_exact, ompl_exact.cli; "
            "up = sorted({m.split('.')[0] for m in sys.modules} & {'planners', 'scenes', 'ompl_exact_bench'}); "
            "print(up); sys.exit(1 if up else 0)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_no_generic_bench_package_is_installed():
    proc = subprocess.run([sys.executable, "-c", "import bench"], capture_output=True, text=True, timeout=60)
    assert proc.returncode != 0 and "No module named 'bench'" in proc.stderr
