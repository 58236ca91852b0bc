"""OMPL glue: the exact validator inside real OMPL planners, the simplifier, a clean exit."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import coal
import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

import ompl_exact as oe
from conftest import robot_oracle
from ompl_exact.validator import array_to_state, state_to_array
from oracle import assert_path_free

START = np.array([-0.303, -1.589, 1.636, -1.45, -1.74, -0.093])
GOAL = np.array([1.385, -1.651, 1.405, -1.323, -1.362, -0.14])


@pytest.fixture(scope="module")
def plate_world():
    w = oe.CollisionWorld.from_robot("ur5")
    # A 2 mm plate between start and goal: the straight motion sweeps the arm through it.
    w.add_obstacle("plate", coal.Box(0.6, 0.002, 0.5), [0.45, 0.12, 0.45])
    return w


def _path_array(ss, n):
    path = ss.getSolutionPath()
    return [state_to_array(path.getState(i), n) for i in range(path.getStateCount())]


def test_problem_is_not_trivial(plate_world):
    assert plate_world.is_valid(START, 1e-3) and plate_world.is_valid(GOAL, 1e-3)
    assert not oe.SegmentChecker(plate_world).check(START, GOAL).free


@pytest.mark.parametrize("planner", ["RRTConnect", "PRM", "KPIECE1", "BKPIECE1", "LBKPIECE1", "RRTstar", "BITstar"])
def test_ompl_planners_solve_with_exact_validator(plate_world, planner):
    ou.setLogLevel(ou.LOG_WARN)
    ou.RNG.setSeed(7)
    # Planning bounds around the problem keep the single-tree planners' search small.
    lo, hi = np.minimum(START, GOAL) - 1.0, np.maximum(START, GOAL) + 1.0
    ss = oe.make_setup(plate_world, "exact", lower=lo, upper=hi)
    si = ss.getSpaceInformation()
    ss.setStartAndGoalStates(array_to_state(si, START), array_to_state(si, GOAL))
    # Any solution satisfies the objective, so the optimizing planners stop at the first one.
    objective = ob.PathLengthOptimizationObjective(si)
    objective.setCostThreshold(ob.Cost(1e9))
    ss.setOptimizationObjective(objective)
    ss.setPlanner(getattr(og, planner)(si))
    status = ss.solve(30.0)
    assert ss.haveExactSolutionPath(), (planner, status)
    mv = si.getMotionValidator()
    assert isinstance(mv, oe.ExactMotionValidator)
    assert mv.valid_count > 0
    path = _path_array(ss, plate_world.nq)
    assert np.allclose(path[0], START) and np.allclose(path[-1], GOAL)
    # Independent audit: a fresh path checker and the dense oracle on every segment.
    assert oe.PathChecker(plate_world, cache_size=0).check(path).free
    assert_path_free(robot_oracle(plate_world, "ur5"), path, what=f"{planner}'s path")


def test_path_simplifier_keeps_paths_exact(plate_world):
    ou.setLogLevel(ou.LOG_WARN)
    ou.RNG.setSeed(3)
    ss = oe.make_setup(plate_world, "exact")
    si = ss.getSpaceInformation()
    ss.setStartAndGoalStates(array_to_state(si, START), array_to_state(si, GOAL))
    ss.setPlanner(og.RRTConnect(si))
    assert ss.solve(20.0)
    path = ss.getSolutionPath()
    path.interpolate(20)
    before = path.length()
    og.PathSimplifier(si).simplifyMax(path)
    assert path.length() <= before + 1e-9
    assert path.check()  # PathGeometric.check() goes through our validator
    q = [state_to_array(path.getState(i), 6) for i in range(path.getStateCount())]
    assert oe.PathChecker(plate_world, cache_size=0).check(q).free


def test_discrete_setup_and_swap(plate_world):
    ss = oe.make_setup(plate_world, "discrete", resolution=0.05)
    si = ss.getSpaceInformation()
    si.setup()  # (SimpleSetup.setup() without a goal segfaults inside OMPL 2.0.1)
    assert not isinstance(si.getMotionValidator(), oe.ExactMotionValidator)
    # The README's swap: two lines on an existing setup.
    si.setMotionValidator(oe.ExactMotionValidator(si, plate_world))
    assert isinstance(si.getMotionValidator(), oe.ExactMotionValidator)
    a, b = array_to_state(si, START), array_to_state(si, GOAL)
    assert si.checkMotion(a, b) is False


def test_bad_setup_arguments(plate_world):
    with pytest.raises(oe.UnknownNameError, match="discrete"):
        oe.make_setup(plate_world, "fuzzy")
    with pytest.raises(oe.InvalidArgumentError, match="resolution"):
        oe.make_setup(plate_world, "discrete", resolution=0.0)
    space = ob.RealVectorStateSpace(3)
    b = ob.RealVectorBounds(3)
    b.setLow(-1)
    b.setHigh(1)
    space.setBounds(b)
    si = ob.SpaceInformation(space)
    with pytest.raises(oe.InvalidArgumentError, match="dimension 3"):
        oe.ExactMotionValidator(si, plate_world)


def test_clean_interpreter_exit():
    script = textwrap.dedent("""
        import numpy as np, coal
        import ompl_exact as oe
        from ompl import geometric as og, util as ou
        ou.setLogLevel(ou.LOG_WARN)
        w = oe.CollisionWorld.from_robot("ur5")
        w.add_obstacle("plate", coal.Box(0.6, 0.002, 0.5), [0.45, 0.12, 0.45])
        ss = oe.make_setup(w)
        si = ss.getSpaceInformation()
        ss.setStartAndGoalStates(oe.validator.array_to_state(si, np.array(%r)),
                                 oe.validator.array_to_state(si, np.array(%r)))
        ss.setPlanner(og.RRTConnect(si))
        ss.solve(10.0)
        og.PathSimplifier(si).simplifyMax(ss.getSolutionPath())
        print("solved", ss.haveExactSolutionPath())
    """ % (START.tolist(), GOAL.tolist()))
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "solved True" in out.stdout
    assert "leaked" not in out.stderr, out.stderr[-2000:]
