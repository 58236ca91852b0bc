"""`ompl-exact check` end to end, and the CLI's handling of bad input."""

from __future__ import annotations

import io
import subprocess
import sys

import pytest

from ompl_exact import cli


def test_check_runs_and_reports(capsys):
    rc = cli.main(["check", "--robot", "ur5", "--obstacles", "plate,wires", "--segments", "20", "--seed", "3"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "exact δ=0.001" in out and "discrete ε=0.01" in out
    assert "disagreements:" in out
    # Counts add up to the number of segments on both rows.
    rows = [line.split() for line in out.splitlines() if line.startswith(("exact", "discrete"))]
    for row in rows:
        assert int(row[2]) + int(row[3]) == 20


@pytest.mark.parametrize("argv, match", [
    (["check", "--robot", "ur42"], "unknown robot 'ur42'; valid choices: panda, ur10, ur3, ur5"),
    (["check", "--obstacles", "cage,moon"], "unknown obstacle set 'moon'"),
    (["check", "--segments", "0"], "--segments must be positive"),
    (["check", "--resolution", "0"], "--resolution must be in (0, 1]"),
])
def test_bad_input_exit_code_and_message(capsys, argv, match):
    assert cli.main(argv) == 2
    assert match in capsys.readouterr().err


def test_console_script_help():
    out = subprocess.run([sys.executable, "-m", "ompl_exact.cli", "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "check" in out.stdout
