"""Our exact segment checker against HPP's continuous validation, on the same segments in one run.

HPP (Humanoid Path Planner, hpp-core 9.0.2) validates straight paths with a method of the same
family as ours (Schwarzer, Saha & Latombe): at a configuration q(t) of the path, a lower bound
``d`` on a pair's distance and an upper bound ``V`` on how fast any point of one body moves
relative to the other per unit of path parameter give a collision-free interval
``|t' − t| ≤ d / V``; samples are added until the intervals cover the path or a sample collides.

Method (everything below happens in one call of :func:`compare`):

1. **One world, described twice.** The world is built on our side (:func:`load_scene`). HPP gets
   the same robot files (our example-robot-data URDF/SRDF text, meshes through ``package://``
   resolved in *our* share directory first), the same base placement, every attached tool as a
   URDF link fixed to the link it is attached to, and every obstacle as a fixed link of an
   obstacle URDF (:func:`obstacles_urdf`; meshes written to binary STL in metres, no scale; boxes,
   cylinders and spheres as URDF primitives). HPP's collision pairs (every pair of bodies on
   different joints minus the SRDF) are reduced to ours: pairs we do not check are deactivated in
   HPP's ``GeometryData`` before its validators are built, and a pair of ours that HPP lacks is an
   error. Before anything is timed the two worlds are compared (:func:`compare_placements`):
   joint names and configuration order, the world placement of every body at random
   configurations, and the triangle count of every body; a difference raises
   :class:`WorldMismatchError`.
2. **Two processes.** HPP ships its own Pinocchio/coal build, which must not be imported into the
   process that has ours. :func:`run_hpp` writes the job (world description, segments as ``.npz``)
   to a temporary directory and runs :data:`WORKER_SOURCE` with the HPP virtual environment's
   interpreter; the worker imports only HPP, NumPy and the standard library and writes verdicts,
   witness parameters and times back as JSON.
3. **Timing.** Each checker sees every segment after a warm-up on the first few; only the call
   that decides the segment is timed (``time.perf_counter``): ``SegmentChecker.check(qa, qb)`` on
   our side, ``validator.validate(path, False)`` on HPP's (the ``Straight`` steering that builds the
   path is not timed). With ``repeat > 1`` each segment's time is the minimum over the repeats.
4. **Verdicts.** Segments are split into free and colliding by *our* verdict at δ = 0 (the
   reference). Wherever an HPP verdict differs from it, :class:`ompl_exact.Judge` (coal's exact
   distance, dense conservative-advancement sampling — independent of both checkers) judges the
   segment, and the exact distance is evaluated at every witness configuration a checker reported
   (HPP's report gives the path parameter of its colliding sample). A segment *collides* when the
   judge finds contact or a witness has exact distance ≤ 0.

What each verdict means (units: distances in [m]):

* **ours, δ = 0** (``SegmentChecker(world, 0.0)``): *free* is a proof that no pair comes closer
  than 0 along the segment and that every evaluated configuration keeps each pair more than the
  10 µm floor margin apart; *colliding* means an evaluated configuration has a pair within 10 µm
  (exact distance ≤ 1e-5) — a contact or a near-contact.
* **ours, δ = 1e-3** (our default): the same proof; *colliding* = an evaluated configuration has a
  pair within 1 mm. It rejects more segments than δ = 0 by design (not counted as errors).
* **HPP Dichotomy(robot, 0.0)**: at each sample, per pair of joints, coal's ``collide`` with
  ``DISTANCE_LOWER_BOUND``, security margin 0 and break distance 0.01 m (HPP's default).
  *Colliding* = some sample where coal found an overlap (distance ≤ 0: penetration or exact
  touching, no margin). Otherwise coal's distance lower bound ``d`` and the velocity bound
  ``V = Σ_k c_k |q̇_k|`` give ``t ± d / V``; ``c_k`` sums the body radius (Pinocchio's
  ``computeBodyRadius``: farthest corner of each geometry's local AABB from its joint) and the
  joint-to-parent distances along the chain between the two bodies (the smaller of the two chain
  directions). The first sample is the path's start, each next one the middle of the first
  uncovered gap. *Free* = the intervals cover
  the path: a proof of no overlap — with no margin, so a segment passing at 0 < d ≤ 10 µm is free
  for HPP and colliding for ours. HPP refuses a tolerance ≠ 0 for Dichotomy.
* **HPP Progressive(robot, tol)**, tol = 0.01 m: the same bounds, but every interval is widened by
  ``2·tol / V`` (bodies may travel up to 2·tol past where contact could begin) and the samples walk
  from the start, each at the end of the previous interval. HPP documents tol as the "maximal
  penetration allowed": *free* tolerates penetrations of that order — **not a proof** (a 6 mm wire
  could be crossed) — and *colliding* is a real overlap at a sample.

The HPP semantics above are read from hpp-core's sources (``src/continuous-validation*``,
v6.0.0 on GitHub); the installed 9.0.2 headers of these classes are identical to that version.

Other differences worth knowing when reading the times: HPP groups the pairs per pair of joints
(one interval per group, the smallest first at the next sample) and reuses GJK guesses between
calls; we bound per pair (λ per pair, η from coal's collision traversal with margin) and probe a
few bisection points first. Obstacle and tool meshes reach HPP through STL and its Assimp loader
(single precision: ≤ 0.2 µm rounding within the scenes' 3.2 m of the origin); the robot meshes go
through the same loader on both sides.
"""

from __future__ import annotations

from .common import (
    DEFAULT_CLEARANCES,
    DEFAULT_HPP_VENV,
    DEFAULT_VALIDATORS,
    HPP_OBSTACLES_NAME,
    HPP_ROBOT_NAME,
    HPP_VERSION,
    JUDGE_SPACING,
    SCENES,
    HppWorkerError,
    WorldMismatchError,
)
from .job import (
    WORKER_SOURCE,
    HppJob,
    check_validators,
    compare_placements,
    describe_world,
    load_segments,
    run_hpp,
    save_segments,
)
from .measure import (
    CheckerRun,
    Disagreement,
    SceneComparison,
    compare,
    hpp_label,
    joint_pair_groups,
    judge_disagreements,
    our_label,
    time_ours,
)
from .report import _margin, _wrongness, format_report, semantics  # noqa: F401  (private ones: tests)
from .urdf import (
    geometry_urdf,
    matrix_from_rpy,
    mesh_arrays,
    obstacles_urdf,
    read_stl,
    robot_urdf_with_tools,
    rpy_from_matrix,
    write_stl,
)
from .venv import HppVenv, create_hpp_venv, find_hpp_venv, install_hint, load_scene

__all__ = [
    "SCENES",
    "DEFAULT_HPP_VENV",
    "HPP_VERSION",
    "HPP_ROBOT_NAME",
    "HPP_OBSTACLES_NAME",
    "DEFAULT_VALIDATORS",
    "DEFAULT_CLEARANCES",
    "JUDGE_SPACING",
    "WORKER_SOURCE",
    "WorldMismatchError",
    "HppWorkerError",
    "HppVenv",
    "find_hpp_venv",
    "create_hpp_venv",
    "install_hint",
    "load_scene",
    "rpy_from_matrix",
    "matrix_from_rpy",
    "write_stl",
    "read_stl",
    "mesh_arrays",
    "geometry_urdf",
    "obstacles_urdf",
    "robot_urdf_with_tools",
    "save_segments",
    "load_segments",
    "HppJob",
    "describe_world",
    "compare_placements",
    "check_validators",
    "run_hpp",
    "CheckerRun",
    "Disagreement",
    "our_label",
    "hpp_label",
    "joint_pair_groups",
    "SceneComparison",
    "time_ours",
    "judge_disagreements",
    "compare",
    "semantics",
    "format_report",
]
