"""``ompl-exact bench`` on bad input: exit code 2 and a one-line message, before any work."""

from __future__ import annotations

import pytest

from ompl_exact.cli import main


def run(capsys, *argv) -> tuple[int, str]:
    code = main(["bench", *argv])
    err = capsys.readouterr().err.strip()
    return code, err


def one_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    return lines[0]


def test_unknown_experiment_lists_the_valid_ones(capsys, tmp_path):
    code, err = run(capsys, "tabel-7", "--out", str(tmp_path / "o"))
    assert code == 2
    line = one_line(err)
    assert "unknown experiment 'tabel-7'" in line and "greedy-dist" in line and "smoothing" in line
    assert not (tmp_path / "o").exists()          # nothing created before validation


def test_unknown_scene_lists_the_valid_ones(capsys, tmp_path):
    code, err = run(capsys, "bounds", "--scenes", "planar", "kuka", "--out", str(tmp_path))
    assert code == 2
    line = one_line(err)
    assert "'kuka'" in line and "panda" in line and "ur5" in line
    code, err = run(capsys, "all", "--scenes", "nowhere", "--out", str(tmp_path))
    assert code == 2 and "'nowhere'" in one_line(err)


@pytest.mark.parametrize("n", ["0", "-3"])
def test_non_positive_n(capsys, tmp_path, n):
    code, err = run(capsys, "greedy-dist", "--n", n, "--out", str(tmp_path))
    assert code == 2 and "--n must be a positive integer" in one_line(err)


def test_unknown_or_bad_parameters(capsys, tmp_path):
    code, err = run(capsys, "planners", "--param", "planers=ASBL", "--out", str(tmp_path))
    assert code == 2 and "planers" in one_line(err)
    code, err = run(capsys, "planners", "--param", "planners=[\"ASBL\", \"RRT*\"]", "--out", str(tmp_path))
    assert code == 2 and "RRT*" in one_line(err)
    code, err = run(capsys, "free-segments", "--param", "ladder=[]", "--out", str(tmp_path))
    assert code == 2 and "ladder" in one_line(err)
    code, err = run(capsys, "bounds", "--param", "oops", "--out", str(tmp_path))
    assert code == 2 and "KEY=VALUE" in one_line(err)


def test_unwritable_output_directory(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, err = run(capsys, "bounds", "--tiny", "--out", str(blocker))
    assert code == 2 and "not a directory" in one_line(err)
    code, err = run(capsys, "bounds", "--tiny", "--out", str(blocker / "sub"))
    assert code == 2 and "not writable" in one_line(err)


def test_unreachable_dask_scheduler(capsys, tmp_path):
    pytest.importorskip("distributed")
    from conftest import HANG_S, call_with_timeout

    code, err = call_with_timeout(HANG_S, run, capsys, "bounds", "--tiny", "--dask", "tcp://127.0.0.1:9",
                                  "--dask-timeout", "1", "--out", str(tmp_path))
    assert code == 2 and "cannot reach a Dask scheduler" in one_line(err)


def test_bad_workers_and_empty_report(capsys, tmp_path):
    code, err = run(capsys, "bounds", "--workers", "0", "--out", str(tmp_path))
    assert code == 2 and "--workers" in one_line(err)
    code, err = run(capsys, "report", "--out", str(tmp_path))
    assert code == 2 and "no benchmark JSON" in one_line(err)


def test_list(capsys):
    assert main(["bench", "list"]) == 0
    out = capsys.readouterr().out
    assert "free-segments" in out and "ladder=" in out
