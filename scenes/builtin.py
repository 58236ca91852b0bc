"""The paper's benchmark worlds (section 4, Figs. 1, 2, 6, 7, 8, Table 5) as scene specs.

Each built-in scene is a function returning a spec (the data of a scene file, see
:mod:`scenes.files`); its keyword arguments are the scene's loading options
(``scenes.load("cage", wire_radius=0.002)``). The robots are example-robot-data arms standing in
for the paper's (no ABB IRB 2400 or Fanuc there): UR10 for the IRB 2400 class (1.3 m reach, 6 R),
UR5 for the smaller Fanuc carrying the welding gun. Obstacles are procedural meshes of
:mod:`scenes.meshes`, sized like the paper's.

Start and goal configurations were found once with a seeded search (``scripts/find_configs.py``)
and are hard-coded here with full float precision: loading is fast and identical every time. With
the default options they are collision-free with >= 5 mm clearance (exact static check) and the
straight start→goal segment collides (arm scenes); a load with options that change the geometry
re-checks them and fails with a typed error if they collide (pass ``start=`` / ``goal=`` then).
RRTConnect with the exact validator solves every arm scene in seconds (cage-gun and car-body are
the slowest); the car-body start/goal keep all six tools outside the shell (side panels, window
line, over the hood) so that the 36-DOF problem stays solvable.

Beyond the paper, ``table-scan``: a UR5 at a cluttered table it knows only as a simulated depth
scan (:mod:`scenes.scan`), a point-cloud obstacle at 1 cm voxels
(:meth:`ompl_exact.CollisionWorld.add_point_cloud`); start and goal reach between the objects.

Linkage scenes (``tori``, ``lattice``, ``lattice-9``): each skinny 20-link revolute chain (links
0.07 m x 5 mm, 5-sided prisms as convex solids, joint axes alternating z/y, limits ±π) hangs from a
joint 0.35 m *below* a thin base plate (z in [-5, 5] mm) with one hole per chain, points straight
up through its hole (q = 0) and threads the obstacles above (0.25-0.75 m above the plate; the
chain ends 1.05 m above it). Link 1 can never reach the plate, whatever its angle, so every chain
can swing down through its hole by moving joints. The goal region is "every link below the
plate" (``below_z = -0.005``); its documented goal state (``seed``) is every chain hanging
straight down (joint 1 at π). A random walk changing one joint by up to ±0.3-0.5 rad per step
(segments checked exactly) reached the region after 8.7k-16.5k segments on ``tori`` and
10k-18k on ``lattice`` (2 seeds each; paper Table 5: 85,784 and 6,795).
"""

from __future__ import annotations

import inspect
import math

from . import meshes

__all__ = ["BUILTINS"]

PI = math.pi
_ARM_BOUNDS = {"lower": [-PI] * 6, "upper": [PI] * 6}

# ----------------------------------------------------------------------------- configurations
# Found by scripts/find_configs.py (seeded); see the module docstring.
CAGE_START = [
    2.8077304463144888, -0.03018840023073155, -1.3608274566103953, -0.18436596860505938, -0.2822676588816768,
    1.2346940402451647,
]
CAGE_GOAL = [
    -0.3316428247009368, -0.9121705164651588, -0.030101435789478437, -0.851046830563928, -0.3603044046644408,
    0.7862216819635925,
]
CAGE_GUN_START = [
    -3.0186158329423893, -1.5971566959264112, 1.438506544917157, 0.7054136607048576, 1.3303390882829493,
    2.233547086185438,
]
CAGE_GUN_GOAL = [
    1.0977514588541042, -0.1555234822679461, -1.7908955680048373, -0.8432186411635421, -1.2793267396932926,
    -2.389079470465653,
]
THIN_ROD_START = [
    -0.2536720789385734, -1.5899519171064838, 0.2596471781031018, -1.6361488526405399, -1.0082128167672892,
    -1.5986085725572874,
]
THIN_ROD_GOAL = [
    -0.6663057767352778, -0.8525692643556675, -1.2289359153405959, 1.9193844065529477, 1.4817646109273017,
    -3.0595582250726943,
]
MACHINE_TOOL_START = [
    -0.4936353340298518, -1.8916891793481807, 1.2589171673695057, 0.31218497763829545, 1.3560257846981312,
    0.0005822988847086208,
]
MACHINE_TOOL_GOAL = [
    1.9327676605304205, -1.7156858959426433, 1.7256787628747015, -0.06262377825441634, 1.3783237600570137,
    1.3549337250633906,
]
WORKSHOP_START = [
    1.71430296451805, -0.3977822977839349, 0.505883638554911, -1.9741613467177062, -2.95623898637772,
    1.2152122256194957,
]
WORKSHOP_GOAL = [
    -3.139876585236463, -0.34559118042244563, -0.26403757238140324, -0.6001936575822922, 1.2565415338628947,
    1.7079843183030814,
]
CAR_BODY_START = [
    0.42597986771871377, -2.1338648755064518, 2.064480071787819, -0.5681776055542618, -2.0374375904834547,
    -1.5960452362980382, 0.5114900749309318, -1.9533562714818062, 2.017563959895626, 0.43402009399666586,
    1.347063146307634, -1.969505672423347, 0.4768473721267886, -2.1640311262478225, 1.915822244567826,
    -1.3606695868274628, -0.7891174907564475, -0.9685388019966634, 0.1692888603354491, -2.1590448446450776,
    2.099197379459822, -0.2688107191563356, 0.1374626777231116, 0.615923615631274, -0.02902319548770471,
    -2.181028852579281, 2.157419026716407, 2.258665211131987, -0.8385653110961502, 1.6151300904949872,
    0.4449108511613803, -2.199857960122054, 2.041846511586952, -0.513596478524442, 1.6944166004571448,
    -2.0437415149915994,
]
CAR_BODY_GOAL = [
    0.5938216228701217, -1.3880083854363092, -0.008951948624682071, 0.02876612580296589, 0.8446542668888388,
    1.2763336482449184, -0.010085521182266022, -1.9219329572970216, 1.2464285470800744, 2.868374006094241,
    -1.4847889901415494, -0.012213091042708513, 0.3123142223958487, -1.5724562666046706, 0.6818933797668212,
    -0.5960004673469186, 2.89630822536427, 3.082645661838895, -0.33722206901491514, -1.6758132402769588,
    0.48336205638930174, 1.0147547357382916, -0.7018474712368077, 0.026029412691585208, -0.26944543461352,
    -1.713127493271251, 0.6497588918879185, 1.4513520536199724, -0.11312410849775789, -1.270447502521882,
    -0.8784944552908031, -1.433820167747339, 0.16901514708207488, -1.1345165775731427, -0.39791238145743746,
    1.6770378839846023,
]


def _default(builder, arg: str):
    """Default of a :mod:`scenes.meshes` builder argument (tessellation follows the mesh module)."""
    return inspect.signature(getattr(meshes, builder)).parameters[arg].default


def _floor(size: float = 6.0) -> dict:
    """A 2 cm floor slab whose top is 1 mm below z = 0 (robot bases stand at z = 0).

    The UR5's base mesh reaches 3 mm below its frame, so a UR5 standing on this floor (or on a
    pedestal whose top is 1 mm below the base) cuts 2 mm into it: a scene that stands one there
    lists the pair under ``disable``, the contact being the mounting itself.
    """
    return {"name": "floor", "geometry": {"box": [size, size, 0.02]}, "placement": [0.0, 0.0, -0.011]}


# ----------------------------------------------------------------------------- arm scenes
def cage(wire_radius: float = 0.003, spacing: float = 0.2, size: tuple = (1.6, 1.6, 1.6),
         segments: int | None = None, separate_wires: bool = False) -> dict:
    """UR10 at the origin inside a box cage of thin wires (Fig. 6(a)).

    Options: ``wire_radius`` [m] (paper: thin, <= 3 mm), ``spacing`` [m] wire pitch, ``size`` [m]
    cage extent (x, y centred, z from the floor), ``segments`` sides per wire, ``separate_wires``
    one obstacle per wire as in the paper instead of one BVH for the whole cage.
    """
    size = [float(s) for s in size]
    segments = _default("cage", "segments") if segments is None else segments
    if separate_wires:
        from .meshes import cage_wire_axes  # noqa: PLC0415

        axes = cage_wire_axes(size, spacing, True)
        wires = [{"name": f"wire{i:03d}",
                  "geometry": {"builtin": "cylinder", "p0": [float(x) for x in a], "p1": [float(x) for x in b],
                               "radius": wire_radius, "segments": segments, "caps": True}}
                 for i, (a, b) in enumerate(axes)]
    else:
        wires = [{"name": "cage", "geometry": {"builtin": "cage", "size": size, "spacing": spacing,
                                               "wire_radius": wire_radius, "segments": segments, "roof": True}}]
    return {
        "name": "cage",
        "paper": "Fig. 6(a)",
        "description": "UR10 (stands in for the ABB IRB 2400) in a cage of 3 mm wires, reaching out "
                       "through the wires on one side; goal: reach out on the other side",
        "robots": [{"robot": "ur10", "prefix": "", "base": [0.0, 0.0, 0.0]}],
        "obstacles": [_floor(), *wires],
        "bounds": dict(_ARM_BOUNDS),
        "start": CAGE_START,
        "goal": CAGE_GOAL,
    }


def _gun() -> dict:
    return {"builtin": "welding_gun", **{a: _default("welding_gun", a)
                                         for a in ("torch_length", "bend_deg", "tube_radius", "segments")}}



def cage_gun(wire_radius: float = 0.003, spacing: float = 0.2, size: tuple = (1.2, 1.2, 1.2),
             segments: int | None = None) -> dict:
    """UR5 with an arc-welding gun on its flange inside a wire cage (Fig. 6(b))."""
    size = [float(s) for s in size]
    segments = _default("cage", "segments") if segments is None else segments
    return {
        "name": "cage-gun",
        "paper": "Fig. 6(b)",
        "description": "UR5 (stands in for the Fanuc 200) with an arc-welding gun (10 mm torch) in a "
                       "cage of 3 mm wires, gun out through one side; goal: out through another side",
        "robots": [{"robot": "ur5", "prefix": "", "base": [0.0, 0.0, 0.0],
                    "tools": [{"name": "gun", "link": "tool0", "geometry": _gun()}]}],
        "obstacles": [_floor(), {"name": "cage", "geometry": {
            "builtin": "cage", "size": size, "spacing": spacing, "wire_radius": wire_radius,
            "segments": segments, "roof": True}}],
        "disable": [["base_link_0", "floor"]],   # the base stands on the floor (see _floor)
        "bounds": dict(_ARM_BOUNDS),
        "start": CAGE_GUN_START,
        "goal": CAGE_GUN_GOAL,
    }


def thin_rod(rod_length: float = 1.0, rod_radius: float = 0.005) -> dict:
    """UR10 carrying a long thin rod among posts and a table (Fig. 2)."""
    return {
        "name": "thin-rod",
        "paper": "Fig. 2",
        "description": "UR10 (stands in for the ABB IRB 2400) carrying a 1 m x 5 mm rod among posts; "
                       "the straight path sweeps the rod through a post",
        "robots": [{"robot": "ur10", "prefix": "", "base": [0.0, 0.0, 0.0],
                    "tools": [{"name": "rod", "link": "tool0",
                               "geometry": {"builtin": "thin_rod", "length": rod_length, "radius": rod_radius,
                                            "segments": _default("thin_rod", "segments")}}]}],
        "obstacles": [
            _floor(),
            {"name": "table", "geometry": {"box": [0.6, 1.2, 0.04]}, "placement": [1.05, 0.0, 0.7]},
            {"name": "table_leg", "geometry": {"box": [0.1, 0.1, 0.68]}, "placement": [1.05, 0.0, 0.34]},
            {"name": "post_left", "geometry": {"cylinder": [0.03, 1.8]}, "placement": [0.8, 0.75, 0.9]},
            {"name": "post_right", "geometry": {"cylinder": [0.03, 1.8]}, "placement": [0.8, -0.75, 0.9]},
            {"name": "crossbar", "geometry": {"cylinder": [0.02, 1.5]},
             "placement": {"xyz": [0.8, 0.0, 1.6], "rpy": [PI / 2, 0.0, 0.0]}},
            {"name": "post_back", "geometry": {"cylinder": [0.04, 1.8]}, "placement": [-0.7, 0.5, 0.9]},
        ],
        # The crossbar's ends are set into the posts (a gate), a contact by design.
        "disable": [["post_left", "crossbar"], ["post_right", "crossbar"]],
        "bounds": dict(_ARM_BOUNDS),
        "start": THIN_ROD_START,
        "goal": THIN_ROD_GOAL,
    }


def machine_tool(segments: int | None = None) -> dict:
    """UR5 with the welding gun on a pedestal in front of a machine tool (Fig. 7(a))."""
    segments = _default("machine_tool", "segments") if segments is None else segments
    return {
        "name": "machine-tool",
        "paper": "Fig. 7(a)",
        "description": "UR5 (stands in for the Fanuc 200) with an arc-welding gun next to a machining "
                       "centre (paper: 34,171 triangles); gun inside the machine at the start, outside at the goal",
        "robots": [{"robot": "ur5", "prefix": "", "base": [0.0, 0.0, 0.5],
                    "tools": [{"name": "gun", "link": "tool0", "geometry": _gun()}]}],
        "obstacles": [
            _floor(),
            {"name": "pedestal", "geometry": {"box": [0.3, 0.3, 0.5]}, "placement": [0.0, 0.0, 0.249]},
            {"name": "machine", "geometry": {"builtin": "machine_tool", "position": [0.45, 0.0, 0.0],
                                             "yaw": 0.0, "segments": segments}},
        ],
        "disable": [["base_link_0", "pedestal"]],   # the base is bolted to the pedestal (see _floor)
        "bounds": dict(_ARM_BOUNDS),
        "start": MACHINE_TOOL_START,
        "goal": MACHINE_TOOL_GOAL,
    }


def workshop(segments: int | None = None) -> dict:
    """UR10 in a cluttered workshop (Fig. 7(b))."""
    segments = _default("workshop", "segments") if segments is None else segments
    return {
        "name": "workshop",
        "paper": "Fig. 7(b)",
        "description": "UR10 (stands in for the ABB IRB 2400) in a workshop: benches, shelves, machines, "
                       "pipes (paper: 74,681 triangles)",
        "robots": [{"robot": "ur10", "prefix": "", "base": [0.0, 0.0, 0.0]}],
        "obstacles": [_floor(), {"name": "workshop", "geometry": {"builtin": "workshop", "segments": segments}}],
        "bounds": dict(_ARM_BOUNDS),
        "start": WORKSHOP_START,
        "goal": WORKSHOP_GOAL,
    }


_CAR_ROBOTS = [(-1.2, 1.25), (0.0, 1.25), (1.2, 1.25), (-1.2, -1.25), (0.0, -1.25), (1.2, -1.25)]


def car_body(n_length: int | None = None, n_section: int | None = None) -> dict:
    """Six UR10 around a car-body shell (Fig. 7(c)); arm-arm pairs included."""
    n_length = _default("car_body", "n_length") if n_length is None else n_length
    n_section = _default("car_body", "n_section") if n_section is None else n_section
    robots = []
    for k, (x, y) in enumerate(_CAR_ROBOTS):
        yaw = -PI / 2 if y > 0 else PI / 2      # shoulder_pan = 0 points at the car
        robots.append({"robot": "ur10", "prefix": f"r{k + 1}/",
                       "base": {"xyz": [x, y, 0.0], "rpy": [0.0, 0.0, yaw]}})
    return {
        "name": "car-body",
        "paper": "Fig. 7(c)",
        "description": "six UR10 (stand in for six ABB IRB 2400) working on a car-body shell "
                       "(paper: 19,668 triangles), 36 DOF, arm-arm pairs checked",
        "robots": robots,
        "obstacles": [_floor(8.0), {"name": "car", "geometry": {"builtin": "car_body", "n_length": n_length,
                                                                "n_section": n_section}}],
        "bounds": {"lower": [-PI] * 36, "upper": [PI] * 36},
        "start": CAR_BODY_START,
        "goal": CAR_BODY_GOAL,
    }


# ----------------------------------------------------------------------------- linkage scenes
LINK_LENGTH = 0.07
LINK_RADIUS = 0.005
N_LINKS = 20
ROOT_DEPTH = 0.35            # joint 1 this far below the plate's mid-plane [m] (5 links)
PLATE_THICKNESS = 0.01
BELOW_Z = -PLATE_THICKNESS / 2
_UP = [0.0, -PI / 2, 0.0]    # rpy taking the chain's local x axis to world +z


#: Link shape of the linkage scenes (``link_shape`` loading option; ompl_exact.linkage): convex
#: solids, not the paper's 16-triangle surface meshes (``"prism"``). The same prisms — a segment
#: free for the solid is free for the surface — ~1.8x faster to smooth on tori, where link-torus
#: queries dominate, and as fast on lattice-9 (scripts/bench_link_shapes.py).
LINK_SHAPE = "convex"


def _chain(name: str, x: float, y: float, length: float, radius: float, shape: str) -> dict:
    return {"name": name, "links": N_LINKS, "length": length, "radius": radius, "axes": "zy",
            "limits": [-PI, PI], "shape": shape, "sides": 5,
            "base": {"xyz": [x, y, -ROOT_DEPTH], "rpy": list(_UP)}}


def _hanging(n_chains: int) -> list[float]:
    """Every chain hanging straight down from its root (joint 1 at π): the documented goal state."""
    return ([PI] + [0.0] * (N_LINKS - 1)) * n_chains


def tori(minor_radius: float = 0.01, link_radius: float = LINK_RADIUS, n_major: int | None = None,
         n_minor: int | None = None, link_shape: str = LINK_SHAPE) -> dict:
    """Two skinny 20-DOF linkages threaded through three thin tori (Fig. 1)."""
    n_major = _default("torus_obstacle", "n_major") if n_major is None else n_major
    n_minor = _default("torus_obstacle", "n_minor") if n_minor is None else n_minor
    hole_x = 0.17       # hole centres of the base plate below
    heights = [0.25, 0.5, 0.75]
    axes = [[math.sin(0.3), 0.0, math.cos(0.3)], [0.0, 0.0, 1.0], [0.0, math.sin(0.3), math.cos(0.3)]]
    tori_obs = [{"name": f"torus{k + 1}", "geometry": {
        "builtin": "torus_obstacle", "major_radius": 0.3, "minor_radius": minor_radius, "n_major": n_major,
        "n_minor": n_minor, "center": [0.0, 0.0, h], "axis": a}} for k, (h, a) in enumerate(zip(heights, axes))]
    return {
        "name": "tori",
        "paper": "Fig. 1",
        "description": "two skinny 20-DOF revolute linkages (convex 5-sided prism links) threaded up through a "
                       "base plate and three thin tori (6,300 triangles each); goal: retract below the plate",
        "linkages": [_chain("a/link", -hole_x, 0.0, LINK_LENGTH, link_radius, link_shape),
                     _chain("b/link", hole_x, 0.0, LINK_LENGTH, link_radius, link_shape)],
        "obstacles": [
            {"name": "plate", "geometry": {"builtin": "lattice", "width": 0.8, "height": 0.5, "holes": [2, 1],
                                           "bar_width": 0.12, "thickness": PLATE_THICKNESS,
                                           "center": [0.0, 0.0, 0.0]}},
            *tori_obs,
        ],
        "start": [0.0] * (2 * N_LINKS),
        "goal_region": {"below_z": BELOW_Z, "seed": _hanging(2), "spread": 0.4},
    }


_GRID = {"width": 1.0, "height": 1.0, "holes": [5, 5], "bar_width": 0.03, "thickness": PLATE_THICKNESS}
_PITCH = (1.0 - 0.03) / 5    # hole-centre pitch of the 5 x 5 grids [m]
_OFFSETS = [[0.0, 0.0], [0.03, 0.02], [-0.02, 0.03]]


def _lattice_spec(name: str, paper: str, description: str, chains: list[tuple[float, float]],
                  bar_width: float, link_radius: float, plate: dict, link_shape: str) -> dict:
    grid = dict(_GRID, bar_width=bar_width)
    return {
        "name": name,
        "paper": paper,
        "description": description,
        "linkages": [_chain(f"c{k + 1}/link" if len(chains) > 1 else "link", x, y, LINK_LENGTH, link_radius,
                            link_shape) for k, (x, y) in enumerate(chains)],
        "obstacles": [
            {"name": "plate", "geometry": {"builtin": "lattice", **plate, "thickness": PLATE_THICKNESS,
                                           "center": [0.0, 0.0, 0.0]}},
            {"name": "grids", "geometry": {"builtin": "lattice_stack", "levels": [0.25, 0.5, 0.75], **grid,
                                           "offsets": [list(o) for o in _OFFSETS]}},
        ],
        "start": [0.0] * (N_LINKS * len(chains)),
        "goal_region": {"below_z": BELOW_Z, "seed": _hanging(len(chains)), "spread": 0.4},
    }


def lattice(bar_width: float = 0.03, link_radius: float = LINK_RADIUS, link_shape: str = LINK_SHAPE) -> dict:
    """One skinny 20-DOF linkage threaded through three thin lattice grids (Fig. 8)."""
    return _lattice_spec("lattice", "Fig. 8",
                         "skinny 20-DOF revolute linkage (convex prism links) threaded up through a base plate "
                         "and three thin 5x5 lattice grids; goal: retract below the plate",
                         [(0.0, 0.0)], bar_width, link_radius,
                         # one 0.2 m hole in a 1 m plate
                         {"width": 1.0, "height": 1.0, "holes": [1, 1], "bar_width": 0.4}, link_shape)


def lattice_9(bar_width: float = 0.03, link_radius: float = LINK_RADIUS, link_shape: str = LINK_SHAPE) -> dict:
    """Nine 20-DOF linkages (180 DOF), each through its own column of grid holes (Table 5 (*))."""
    chains = [(i * _PITCH, j * _PITCH) for i in (-1, 0, 1) for j in (-1, 0, 1)]
    return _lattice_spec("lattice-9", "Table 5 (*)",
                         "nine skinny 20-DOF linkages (180 DOF), each threaded through its own holes of a "
                         "base plate and three thin lattice grids; goal: all retract below the plate",
                         chains, bar_width, link_radius,
                         # 3 x 3 holes of 0.12 m at the grids' hole pitch, one per chain
                         {"width": 3 * _PITCH + 0.074, "height": 3 * _PITCH + 0.074, "holes": [3, 3],
                          "bar_width": 0.074}, link_shape)


# ----------------------------------------------------------------------------- depth-scan scene
# Found by scripts/find_configs.py (seeded; clearance 5.1 / 4.4 cm from the voxels, the straight
# segment sweeps the forearm through the scan).
TABLE_SCAN_START = [
    -0.888605295125818, -1.3297593841011925, 2.5360719124055593, 3.0500610209543177, -1.0391655198303265,
    0.32626923204834135,
]
TABLE_SCAN_GOAL = [
    0.2688181959793381, -0.5633587924416035, 0.7656938586794633, -0.6636759992483685, 3.073224531820742,
    -0.5789453881090969,
]


def table_scan(resolution: float = 0.01, seed: int = 0, noise: float = 0.001, cameras: int = 2) -> dict:
    """UR5 at a cluttered table it only knows from a simulated depth scan (scenes.scan).

    Options: ``resolution`` [m] voxel edge of the cloud (the checker keeps the arm up to
    ``√3·resolution`` farther from the points than needed, ompl_exact.pointcloud), ``seed`` and
    ``noise`` [m] of the depth noise, ``cameras`` 1 or 2.
    """
    return {
        "name": "table-scan",
        "paper": "none (a world from a depth sensor)",
        "description": "UR5 reaching between objects on a table seen only as a depth scan: two virtual "
                       "cameras' points (1 mm noise), certified against at 1 cm voxels; goal: reach to the "
                       "other side of the clutter",
        "robots": [{"robot": "ur5", "prefix": "", "base": [0.0, 0.0, 0.0]}],
        "obstacles": [{"name": "scan", "geometry": {
            "points": {"builtin": "table_scan", "seed": seed, "noise": noise, "cameras": cameras},
            "resolution": resolution}}],
        "bounds": dict(_ARM_BOUNDS),
        "start": TABLE_SCAN_START,
        "goal": TABLE_SCAN_GOAL,
    }


#: name -> spec function (its keyword arguments are the loading options).
BUILTINS = {
    "cage": cage,
    "cage-gun": cage_gun,
    "thin-rod": thin_rod,
    "machine-tool": machine_tool,
    "workshop": workshop,
    "car-body": car_body,
    "tori": tori,
    "lattice": lattice,
    "lattice-9": lattice_9,
    "table-scan": table_scan,
}
