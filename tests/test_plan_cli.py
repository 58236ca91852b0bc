"""End-to-end tests of ``ompl-exact plan`` (ompl_exact.cli.plan, over planners.query) on the built-in scenes.

One run goes through a real subprocess (the console entry point); the others call
``ompl_exact.cli.main`` in-process, which is the same code path minus interpreter start-up.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import browser
import planners
import scenes
from ompl_exact.cli import EXIT_BAD_INPUT, main
from planners import query as plan_query

ROOT = Path(__file__).resolve().parents[1]

KEYS = {"schema", "scene", "seed", "settings", "status", "solved", "certified", "exit_code", "message",
        "times", "stats", "path_length", "smoothing", "audit", "path", "raw_path"}


@pytest.fixture(scope="module")
def cage():
    return scenes.load("cage")


def _plan(tmp_path, *extra) -> tuple[int, dict | None]:
    out = tmp_path / "result.json"
    code = main(["plan", "--quiet", "--out", str(out), *extra])
    data = json.loads(out.read_text()) if out.exists() else None
    return code, data


def _colliding(scene, rng) -> np.ndarray:
    while True:
        q = rng.uniform(scene.lower, scene.upper)
        if not scene.world.is_valid(q):
            return q


@pytest.mark.slow
def test_plan_end_to_end_subprocess(tmp_path, cage):
    out, html = tmp_path / "path.json", tmp_path / "view.html"
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.run([sys.executable, "-m", "ompl_exact.cli", "plan", "--scene", "cage", "--planner", "asbl",
                           "--time", "30", "--seed", "1", "--smooth", "50", "--out", str(out), "--html", str(html)],
                          capture_output=True, text=True, timeout=300, env=env, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "CERTIFIED" in proc.stdout and "EXACT_SOLUTION" in proc.stdout
    assert "planning on scene 'cage'" in proc.stderr              # progress on stderr
    data = json.loads(out.read_text())
    assert set(data) == KEYS and data["schema"] == plan_query.SCHEMA
    assert data["certified"] and data["exit_code"] == 0 and data["status"] == "EXACT_SOLUTION"
    path = [np.array(q) for q in data["path"]]
    assert np.allclose(path[0], cage.start) and np.allclose(path[-1], cage.goal)
    assert data["path_length"]["after"] <= data["path_length"]["before"] + 1e-12
    assert planners.audit(cage.world, path).valid                   # re-check what was written
    text = html.read_text()
    assert text.startswith("<!DOCTYPE html>") or "<html" in text[:200]
    assert not re.search(r"<(script|link)[^>]+(src|href)=[\"']https?:", text)   # self-contained


def test_json_schema_and_stats(tmp_path, cage):
    code, data = _plan(tmp_path, "--scene", "cage", "--time", "30", "--seed", "2")
    assert code == 0
    assert set(data) == KEYS
    s = data["settings"]
    assert s["planner"] == "asbl" and s["validator"] == "exact" and s["time_limit"] == 30.0
    assert len(s["start"]) == 6 and len(s["goal"]) == 6
    assert isinstance(data["times"]["solve"], float) and data["times"]["solve"] < 30 * 1.1
    st = data["stats"]
    assert st["milestones"] >= 2 and st["segments_checked"] >= 1 and st["pair_queries"] > 0
    assert data["audit"]["valid"] is True and data["audit"]["n_segments"] == len(data["path"]) - 1
    assert data["raw_path"] == data["path"] and data["smoothing"] is None


def test_sbl_coarse_resolution_can_return_an_uncertified_path(tmp_path):
    codes = []
    for seed in range(6):
        code, data = _plan(tmp_path, "--scene", "cage", "--planner", "sbl", "--resolution", "0.1", "--time", "20",
                           "--seed", str(seed))
        codes.append(code)
        assert code in (0, 4)
        assert data["settings"]["validator"] == "discrete"
        if code == 4:
            assert data["status"] == "EXACT_SOLUTION" and not data["certified"]
            assert data["audit"]["valid"] is False
            return
    pytest.fail(f"no uncertified SBL path in 6 seeds (exit codes {codes})")


def test_ompl_planner_with_exact_validator(tmp_path):
    code, data = _plan(tmp_path, "--scene", "cage", "--planner", "rrtconnect", "--time", "30", "--seed", "0")
    assert code == 0, data["message"]
    assert data["stats"]["pair_queries"] > 0 and data["stats"]["segments_checked"] > 0
    assert data["audit"]["valid"]


def test_timeout_exit_code(tmp_path):
    code, data = _plan(tmp_path, "--scene", "tori", "--planner", "asbl", "--time", "0.5")
    assert code == plan_query.EXIT_NO_SOLUTION
    assert data["status"] == "TIMEOUT" and data["path"] is None and not data["certified"]
    assert data["times"]["solve"] < 0.5 * 1.1 + 0.05


def test_start_or_goal_in_collision(tmp_path, cage):
    rng = np.random.default_rng(0)
    bad = ",".join(f"{x:.9f}" for x in _colliding(cage, rng))
    code, data = _plan(tmp_path, "--scene", "cage", "--start", bad, "--time", "5")
    assert code == plan_query.EXIT_INVALID_STATE and data["status"] == "INVALID_START"
    assert "collision" in data["message"]
    code, data = _plan(tmp_path, "--scene", "cage", "--goal", bad, "--time", "5")
    assert code == plan_query.EXIT_INVALID_STATE and data["status"] == "INVALID_GOAL"
    assert data["times"]["solve"] < 1.0                      # reported at once, not after the time limit
    code, data = _plan(tmp_path, "--scene", "cage", "--planner", "rrtconnect", "--start", bad, "--time", "2")
    assert code == plan_query.EXIT_INVALID_STATE and data["status"] == "INVALID_START"


def test_start_out_of_bounds(tmp_path, cage):
    q = np.array(cage.start)
    q[0] = cage.upper[0] + 1.0
    code, data = _plan(tmp_path, "--scene", "cage", "--start", ",".join(map(str, q)))
    assert code == plan_query.EXIT_INVALID_STATE and data["status"] == "INVALID_START"
    assert "outside" in data["message"]


@pytest.mark.parametrize("argv, needle", [
    (["--scene", "no-such-scene"], "cage"),
    (["--scene", "cage", "--planner", "nope"], "asbl"),
    (["--scene", "cage", "--planner", "rrtconnect", "--validator", "fuzzy"], "discrete"),
    (["--scene", "cage", "--planner", "asbl", "--validator", "discrete"], "sbl"),
    (["--scene", "cage", "--time", "0"], "--time"),
    (["--scene", "cage", "--time", "-3"], "--time"),
    (["--scene", "cage", "--resolution", "0"], "--resolution"),
    (["--scene", "cage", "--out", "/nonexistent-dir/x.json"], "does not exist"),
    (["--scene", "cage", "--html", "/"], "directory"),
    (["--scene", "cage", "--start", "1,2"], "--start"),
])
def test_bad_input_exit_2_with_clear_message(capsys, argv, needle):
    code = main(["plan", "--quiet", *argv])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT
    assert needle in err and "error" in err


# ----------------------------------------------------------------------------- the viewer in a browser
def test_html_view_renders_in_headless_chromium(tmp_path):
    chromium = browser.chromium()
    html = tmp_path / "view.html"
    code, data = _plan(tmp_path, "--scene", "cage", "--time", "30", "--seed", "1", "--html", str(html))
    assert code == 0 and html.exists()
    img = browser.screenshot(chromium, f"{html.as_uri()}#frame=10", tmp_path / "shot.png", tmp_path / "profile",
                             window=(640, 480))
    assert img.shape[:2] == (480, 640)
    # not blank: many distinct colours, and orange robot pixels somewhere
    assert len(np.unique(img.reshape(-1, 3) // 16, axis=0)) > 20
    r, g, b = (img[:, :, k].astype(int) for k in range(3))
    assert np.count_nonzero((r > 150) & (r - b > 80) & (g > 60)) > 30
