"""Every benchmark experiment end to end in its tiny configuration (``ompl-exact bench all --tiny``):
the files each writes, their content, the OMPL benchmark log → Planner Arena database, the PNGs,
and ``bench report`` rebuilding everything from the JSON files."""

from __future__ import annotations

import json
import math
import sqlite3
import subprocess
import sys

import numpy as np
import pytest

from ompl_exact.cli import main
from ompl_exact.errors import InvalidArgumentError
from ompl_exact_bench import experiments as ex
from ompl_exact_bench import report
from ompl_exact_bench.planners_table import merge_logs, split_log

EXPERIMENTS = list(ex.ORDER)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """One tiny run of all six experiments: the output directory. Its tests are marked slow (the
    run is most of this file's time)."""
    out = tmp_path_factory.mktemp("bench")
    code = main(["bench", "all", "--tiny", "--quiet", "--out", str(out), "--seed", "3"])
    assert code == 0
    return out


def load(out, name):
    return json.loads((out / f"{name}.json").read_text())


@pytest.mark.slow
@pytest.mark.parametrize("name", EXPERIMENTS)
def test_each_experiment_writes_json_csv_markdown_and_png(tiny, name):
    doc = load(tiny, name)
    assert doc["schema"] == report.SCHEMA and doc["experiment"] == name and doc["tiny"]
    assert doc["seed"] == 3 and doc["environment"]["versions"]["ompl"]
    assert doc["summary"] and all(doc["phases"].values())
    md = (tiny / f"{name}.md").read_text()
    assert md.startswith("# ") and "paper" in md.lower() and "|---" in md.replace(":---", "---")
    csv_lines = (tiny / f"{name}.csv").read_text().splitlines()
    assert len(csv_lines) >= 2 and "," in csv_lines[0]
    w, h = report.png_info(tiny / f"{name}.png")
    assert w > 200 and h > 100


def test_png_check_rejects_non_png(tmp_path):
    bad = tmp_path / "x.png"
    bad.write_bytes(b"GIF89a" + b"\0" * 40)
    with pytest.raises(ValueError, match="signature"):
        report.png_info(bad)
    good = tmp_path / "y.png"
    fig, ax = report.figure()
    ax.plot([0, 1], [1, 0])
    report.save_png(fig, good)
    data = bytearray(good.read_bytes())
    data[20] ^= 0xFF                           # corrupt the IHDR width
    (tmp_path / "z.png").write_bytes(bytes(data))
    with pytest.raises(ValueError, match="CRC"):
        report.png_info(tmp_path / "z.png")


@pytest.mark.slow
def test_results_page_and_report_rebuild(tiny):
    page = (tiny / "RESULTS.md").read_text()
    for name in EXPERIMENTS:
        assert ex.experiment(name).title in page
    assert "Headlines" in page
    before = (tiny / "free-segments.md").read_text()
    (tiny / "free-segments.md").unlink()
    (tiny / "bounds.png").unlink()
    assert main(["bench", "report", "--out", str(tiny)]) == 0
    assert (tiny / "free-segments.md").read_text() == before
    report.png_info(tiny / "bounds.png")


@pytest.mark.slow
def test_greedy_dist_bounds_are_sound_and_coal_counts_are_reported_missing(tiny):
    doc = load(tiny, "greedy-dist")
    row = doc["summary"]["cage"]
    assert row["eta_above_d"] == 0 and row["free_pairs"] > 0
    assert 0 < row["mu"] <= 1 and 0 < row["mu0"] <= row["mu"] + 1e-12   # larger break distance: tighter
    assert all(row[f"us_{m}"] > 0 for m in ("coll", "new0", "new", "dist", "approx"))
    md = (tiny / "greedy-dist.md").read_text()
    assert "not exposed by coal" in md and "Fig. 6(a)" in md


@pytest.mark.slow
def test_bounds_match_the_paper_formula_and_hold(tiny):
    doc = load(tiny, "bounds")
    s = doc["summary"]
    assert s["planar"]["weight_error"] == 0.0
    assert s["planar"]["violations"] == 0 and s["ur5"]["violations"] == 0
    assert s["planar"]["quadrature_error"] < 1e-8
    rows = s["planar"]["rows"]
    assert len(rows) == 12 and abs(rows[0]["lambda"]["rel_mean"]) < 1e-9    # one link: λ is exact
    assert all(r["rho_d"]["rel_mean"] >= r["lambda"]["rel_mean"] - 1e-12 for r in rows)


def test_planar_curve_length_agrees_with_pinocchio_forward_kinematics():
    import pinocchio as pin

    from ompl_exact.linkage import linkage
    from ompl_exact_bench.bounds import planar_length

    rng = np.random.default_rng(1)
    for m in (1, 3, 7):
        model, _ = linkage(m, length=1.0, axes="z")
        data = model.createData()
        qa, qb = rng.uniform(-math.pi, math.pi, m), rng.uniform(-math.pi, math.pi, m)
        pts = []
        for t in np.linspace(0, 1, 4001):
            pin.forwardKinematics(model, data, qa + t * (qb - qa))
            M = data.oMi[m]
            pts.append(M.translation + M.rotation @ np.array([1.0, 0, 0]))
        chord = np.linalg.norm(np.diff(np.array(pts), axis=0), axis=1).sum()
        assert planar_length(qa, qb) == pytest.approx(chord, rel=1e-5)


@pytest.mark.slow
def test_colliding_segments_are_found_by_both_checkers(tiny):
    doc = load(tiny, "colliding-segments")
    r = doc["summary"]["cage"]
    assert r["segments"] == 3 and r["exact_found"] == 3 and r["bisection_found"] == 3
    for rec in ex.records(doc, "main", "cage"):
        assert rec["data"]["witness_distance"] <= 1e-5 + 1e-6      # a verified collision
        assert rec["timing"]["exact_s"] > 0 and rec["timing"]["bisection_s"] > 0


@pytest.mark.slow
def test_free_segments_use_the_colliding_set_for_the_needed_resolution(tiny):
    doc = load(tiny, "free-segments")
    r = doc["summary"]["cage"]
    ladder = doc["params"]["ladder"]
    assert r["eps_needed"] in ladder and r["ladder_segments"] == 3
    if r["eps_found"]:
        finer = [e for e in ladder if e <= r["eps_needed"]]
        assert all(r["ladder_misses"][f"{e:g}"] == 0 for e in finer)
    assert r["exact_not_free"] == 0 and r["discrete_not_free"] == 0
    # The ladder's colliding segments are Table 2's (same seed → same segments).
    col = load(tiny, "colliding-segments")
    assert [x["data"]["candidates"] for x in ex.records(doc, "ladder", "cage")] == \
        [x["data"]["candidates"] for x in ex.records(col, "main", "cage")]


@pytest.mark.slow
def test_planner_logs_build_a_planner_arena_database(tiny):
    doc = load(tiny, "planners")
    configs = doc["params"]["planners"]
    log = tiny / "planners-cage.log"
    header, blocks = split_log(log.read_text())
    assert [b[0] for b in blocks] == [f"geometric_{c}" for c in configs]
    assert merge_logs([log.read_text()]) == log.read_text()
    con = sqlite3.connect(tiny / "planners.db")
    try:
        rows = con.execute(
            "SELECT plannerConfigs.name, COUNT(*), SUM(runs.really_collision_free IS NOT NULL), SUM(runs.solved) "
            "FROM runs JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id "
            "GROUP BY plannerConfigs.name").fetchall()
        exps = con.execute("SELECT name, runcount FROM experiments").fetchall()
    finally:
        con.close()
    counts = {name: (n, audited, solved) for name, n, audited, solved in rows}
    assert set(counts) == {f"geometric_{c}" for c in configs}
    assert all(n == doc["n"] for n, _, _ in counts.values())
    assert all(audited == solved for _, audited, solved in counts.values())   # every returned path audited
    assert exps == [("cage", doc["n"])]
    s = doc["summary"]["cage"]["configs"]
    assert s["ASBL"]["certified"] == s["ASBL"]["solved"]       # exact checking: every path certified
    # Every configuration's runs started from the same seeds (ompl_exact_bench.planners_table.trial_seeds).
    seeds = {(r["data"]["ompl_seed"], r["data"]["planner_seed"]) for r in ex.records(doc, "main", "cage")}
    assert len(seeds) == 1 and len({r["data"]["config"] for r in ex.records(doc, "main", "cage")}) == len(configs)


@pytest.mark.slow
def test_the_database_builder_is_the_wheels_ompl_benchmark_statistics(tiny, tmp_path):
    exe = [sys.executable, "-m", "ompl.ompl_benchmark_statistics", "-d", str(tmp_path / "x.db"),
           str(tiny / "planners-cage.log")]
    assert subprocess.run(exe, capture_output=True).returncode == 0


@pytest.mark.slow
def test_smoothing_is_certified_and_never_longer(tiny):
    doc = load(tiny, "smoothing")
    for rec in ex.records(doc, "main", "lattice"):
        d = rec["data"]
        assert d["walk_segments"] == doc["params"]["max_segments"] or d["reached"]
        assert d["length_after"] <= d["length_before"] and d["audit_valid"] is True
        assert d["smooth_steps"] == doc["params"]["smooth_steps"]


def test_smoothing_parameters_are_validated_with_their_names():
    from ompl_exact_bench.smoothing import EXPERIMENTS as SMOOTHING

    exp = SMOOTHING["smoothing"]
    exp.check_params(dict(exp.defaults))
    exp.check_params({**exp.defaults, "vertex_shortcuts": 0})        # the paper's smoother
    for bad in (1.5, -0.1, True, "all"):
        with pytest.raises(InvalidArgumentError, match="vertex_shortcuts"):
            exp.check_params({**exp.defaults, "vertex_shortcuts": bad})


def test_every_planner_configuration_of_a_scene_starts_from_the_same_seeds():
    from ompl_exact_bench.planners_table import trial_seeds

    a = trial_seeds(0, "planners", "cage-gun")
    assert a == trial_seeds(0, "planners", "cage-gun")          # stable, whatever the list of planners
    assert a != trial_seeds(1, "planners", "cage-gun") and a != trial_seeds(0, "planners", "cage")
    assert 1 <= a[0] < 2**31 and 0 <= a[1] < 2**32
