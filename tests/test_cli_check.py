"""`ompl-exact check` end to end, and the CLI's handling of bad input."""

from __future__ import annotations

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
    (["check", "--clearance", "5"], "--clearance must be in [0, 1] m, got 5.0"),
    (["check", "--clearance", "nan"], "--clearance must be in [0, 1] m"),
    (["check", "--seed", "-1"], "--seed must be an integer in [0, 2**63), got -1"),
])
def test_bad_input_exit_code_and_message(capsys, argv, match):
    assert cli.main(argv) == 2
    assert match in capsys.readouterr().err


def test_console_script_help():
    out = subprocess.run([sys.executable, "-m", "ompl_exact.cli", "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "check" in out.stdout


def test_random_segments_gives_up_instead_of_hanging():
    # Half a metre from everything is impossible for a UR5 inside the cage: a typed error, fast.
    import numpy as np

    from ompl_exact.errors import InvalidArgumentError
    from ompl_exact_bench.segments import random_segments
    from scenes.demo import demo_world

    with pytest.raises(InvalidArgumentError, match="endpoint_clearance=0.5 m: only 0 of 2 segments"):
        random_segments(demo_world("ur5", "cage"), 2, np.random.default_rng(0), endpoint_clearance=0.5)
