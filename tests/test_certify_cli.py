"""``ompl-exact certify`` / ``verify`` / ``plan --certificate``: exit codes 0 / 1 / 2, the three
path formats, progress on stderr, typed one-line errors. Verdicts on the scene's paths are
confirmed by the independent oracle (tests/oracle.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import scenes
from conftest import robot_oracle
from ompl_exact.cli import main
from oracle import assert_path_free


@pytest.fixture(scope="module")
def cage():
    return scenes.load("cage")


@pytest.fixture(scope="module")
def planned(tmp_path_factory, cage):
    """A certified plan on the cage scene (our plan JSON, and its certificate)."""
    d = tmp_path_factory.mktemp("plan")
    out, cert = d / "plan.json", d / "plan_cert.json"
    code = main(["plan", "--scene", "cage", "--planner", "asbl", "--time", "30", "--seed", "1", "--smooth", "20",
                 "--quiet", "--out", str(out), "--certificate", str(cert)])
    assert code == 0
    return out, cert, np.array(json.loads(out.read_text())["path"])


@pytest.fixture(scope="module")
def oracle(cage):
    return robot_oracle(cage.world, "ur5")


def _write(path, rows, fmt):
    if fmt == "csv":
        path.write_text("j1,j2,j3,j4,j5,j6\n" + "\n".join(",".join(repr(float(x)) for x in q) for q in rows) + "\n")
    else:
        path.write_text("\n".join(" ".join(repr(float(x)) for x in q) for q in rows) + "\n")
    return path


def test_plan_certificate_verifies(planned, oracle, capsys):
    out, cert, path = planned
    assert_path_free(oracle, path, what="the planned path")
    assert main(["verify", "--scene", "cage", str(cert), "--path", str(out)]) == 0
    assert "VERIFIED collision-free" in capsys.readouterr().out


def test_free_path_in_every_format(planned, tmp_path, capsys):
    out, _, path = planned
    cert = tmp_path / "cert.json"
    assert main(["certify", "--scene", "cage", str(out), "--certificate", str(cert), "--quiet"]) == 0
    assert "CERTIFIED collision-free" in capsys.readouterr().out
    assert main(["verify", "--scene", "cage", str(cert)]) == 0
    for fmt, name in (("csv", "path.csv"), ("ompl", "path.txt")):
        f = _write(tmp_path / name, path, fmt)
        assert main(["certify", "--scene", "cage", str(f), "--quiet"]) == 0, fmt
        assert main(["verify", "--scene", "cage", str(cert), "--path", str(f)]) == 0, fmt  # bit for bit
    json_list = tmp_path / "list.json"
    json_list.write_text(json.dumps(path.tolist()))
    assert main(["certify", "--scene", "cage", str(json_list), "--quiet"]) == 0


_PRINT_AS_MATRIX = """
import json, sys
from ompl import base as ob, geometric as og
path = json.load(sys.stdin)
space = ob.RealVectorStateSpace(len(path[0]))
bounds = ob.RealVectorBounds(len(path[0])); bounds.setLow(-10.0); bounds.setHigh(10.0); space.setBounds(bounds)
si = ob.SpaceInformation(space); si.setStateValidityChecker(lambda s: True); si.setup()
p = og.PathGeometric(si)
for q in path:
    s = si.allocState()
    for i, x in enumerate(q):
        s[i] = x
    p.append(s)
p.printAsMatrix()
"""


def test_ompl_print_as_matrix(planned, tmp_path):
    """The text OMPL's own PathGeometric.printAsMatrix writes (C++ stdout, hence a subprocess)."""
    import subprocess
    import sys

    _, _, path = planned
    proc = subprocess.run([sys.executable, "-c", _PRINT_AS_MATRIX], input=json.dumps(path.tolist()),
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    lines = [ln for ln in proc.stdout.splitlines() if ln.strip()]
    assert len(lines) == len(path) and all(len(ln.split()) == 6 for ln in lines)
    f = tmp_path / "ompl.txt"
    f.write_text(proc.stdout)
    code = main(["certify", "--scene", "cage", str(f), "--format", "ompl", "--quiet"])
    assert code in (0, 1)  # rounded to OMPL's 6 digits the path may graze: a verdict either way, no error


def test_colliding_path(cage, oracle, tmp_path, capsys):
    path = np.array([cage.start, cage.goal])
    assert oracle.path_collides(path)
    f, cert = _write(tmp_path / "straight.csv", path, "csv"), tmp_path / "cert.json"
    assert main(["certify", "--scene", "cage", str(f), "--certificate", str(cert), "--quiet"]) == 1
    text = capsys.readouterr().out
    assert "COLLISION" in text and "segment 0 of 1" in text and "configuration [" in text
    assert main(["verify", "--scene", "cage", str(cert)]) == 1
    assert "VERIFIED COLLISION" in capsys.readouterr().out


def test_progress_on_long_paths(planned, tmp_path, capsys):
    _, _, path = planned
    dense = np.vstack([np.linspace(a, b, 12, endpoint=False) for a, b in zip(path[:-1], path[1:])] + [path[-1:]])
    f = _write(tmp_path / "dense.txt", dense, "ompl")
    assert main(["certify", "--scene", "cage", str(f), "--verify"]) == 0
    captured = capsys.readouterr()
    n = len(dense) - 1
    assert f"certify: {n}/{n} segments" in captured.err and f"verify: {n}/{n} segments" in captured.err
    assert "verify: VERIFIED" in captured.out and "verify/certify = " in captured.out


def test_tampered_and_foreign_certificates(planned, tmp_path, capsys):
    _, cert, _ = planned
    doc = json.loads(cert.read_text())
    i = max(range(len(doc["entries"])), key=lambda s: len(doc["entries"][s]))
    doc["entries"][i][0][6] += 10.0  # an η 10 m larger: not a lower bound
    bad = tmp_path / "tampered.json"
    bad.write_text(json.dumps(doc))
    assert main(["verify", "--scene", "cage", str(bad)]) == 1
    assert "NOT VERIFIED" in capsys.readouterr().out
    assert main(["verify", "--scene", "cage-gun", str(cert)]) == 1
    assert "different world" in capsys.readouterr().out
    doc = json.loads(cert.read_text())
    other = np.array(doc["path"])
    other[1, 0] += 1e-9
    f = _write(tmp_path / "other.csv", other, "csv")
    assert main(["verify", "--scene", "cage", str(cert), "--path", str(f)]) == 1  # another path
    assert "NOT VERIFIED: the certificate is for another path" in capsys.readouterr().out
    doc["segment_clearance"] = [0.05] * len(doc["segment_clearance"])  # more than the verifier can prove
    bad.write_text(json.dumps(doc))
    assert main(["verify", "--scene", "cage", str(bad)]) == 1
    assert "segment_clearance" in capsys.readouterr().out


@pytest.mark.parametrize("rows, match", [
    ([[0.0] * 5, [0.0] * 5], "has 6 joints"),
    ([[0.0] * 6, [0.0, float("nan"), 0, 0, 0, 0]], "finite"),
    ([[0.0] * 6, [99.0, 0, 0, 0, 0, 0]], "outside its limits"),
    ([[0.0] * 6], "at least two"),
    ([[0.0] * 6, [0.0] * 5], "numbers, the first"),
])
def test_bad_paths_exit_2(tmp_path, capsys, rows, match):
    f = tmp_path / "bad.txt"
    f.write_text("\n".join(" ".join(str(x) for x in r) for r in rows) + "\n")
    assert main(["certify", "--scene", "cage", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ompl-exact certify: error:") and match in err, err


def test_bad_input_exit_2(planned, tmp_path, capsys):
    out, cert, _ = planned
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    words = tmp_path / "words.txt"
    words.write_text("a b c d e f\n1 2 3 4 5 6\n")
    truncated = tmp_path / "truncated.json"
    truncated.write_text(cert.read_text()[:-40])
    no_path = tmp_path / "nopath.json"
    no_path.write_text(json.dumps({"schema": "ompl-exact/plan/1", "path": None}))
    cases = [
        (["certify", "--scene", "cage", str(tmp_path / "missing.csv")], "cannot be read"),
        (["certify", "--scene", "cage", str(empty)], "no configuration"),
        (["certify", "--scene", "cage", str(words)], "not a list of numbers"),
        (["certify", "--scene", "cage", str(no_path)], "no \"path\""),
        (["certify", "--scene", "no-such-scene", str(out)], "no-such-scene"),
        (["certify", "--scene", "cage", str(out), "--clearance", "-1"], "--clearance"),
        (["certify", "--scene", "cage", str(out), "--certificate", str(tmp_path / "nodir" / "c.json")],
         "--certificate"),
        (["verify", "--scene", "cage", str(truncated)], "not valid JSON"),
        (["verify", "--scene", "cage", str(out)], "schema"),
        (["verify", "--scene", "cage", str(tmp_path / "missing.json")], "cannot be read"),
    ]
    for argv, match in cases:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert match in err, (argv, err)


def _page_data(html_path):
    import re

    m = re.search(r'<script type="application/json" id="ompl-data">(.*?)</script>', html_path.read_text(), re.S)
    return json.loads(m.group(1))


def test_html_views(planned, cage, tmp_path):
    """Colliding: opens at the witness (its configuration is that frame) with the pair in red;
    certified: the per-segment clearance bound under the scrub bar; framed on the robot."""
    import ompl_exact as oe

    out, _, path = planned
    straight = _write(tmp_path / "straight.txt", np.array([cage.start, cage.goal]), "ompl")
    html = tmp_path / "collision.html"
    assert main(["certify", "--scene", "cage", str(straight), "--html", str(html), "--quiet"]) == 1
    data = _page_data(html)
    witness = oe.certify(cage.world, [cage.start, cage.goal]).witness
    names = [b["name"] for b in data["bodies"]]
    assert {names[k] for k, b in enumerate(data["bodies"]) if b["highlight"]} == set(witness.pair)
    assert 0 < data["startFrame"] < data["nFrames"] and data["plot"] is None
    html = tmp_path / "free.html"
    assert main(["certify", "--scene", "cage", str(out), "--html", str(html), "--quiet"]) == 0
    data = _page_data(html)
    cert = oe.certify(cage.world, path)
    assert len(data["plot"]["values"]) == data["nFrames"] and data["startFrame"] is None
    assert min(data["plot"]["values"]) >= 1e3 * cert.clearance_bound - 1e-9  # the path's bound is the minimum
    assert len(set(np.round(data["plot"]["values"], 9))) > len(cert.segment_clearance)  # finer than per segment
    assert not any(b["highlight"] for b in data["bodies"])
    cage_box = np.array(data["bounds"])  # the robot's sweep, not the 6 m floor that framed it before
    assert (cage_box[3:] - cage_box[:3]).max() < 3.0
