"""Planning on an OMPL.app-like rigid-body problem, ours against C++ OMPL + FCL, side by side.

The problem (generated here): an L-shaped robot of two cylinders (256 triangles) in SE(3),
among ~3,600 triangles of closed obstacles (a wall across the box with one window, the
narrow passage, plus pillars and balls on both sides) merged into one BVH; the box boundary
is the state space's bounds, as OMPL.app's volume. RRTConnect and PRM (stopping at its first
solution) run with 10 seeds each.

The C++ side is ``bench/cpp/rigid_plan.cpp``, built here with g++ against Debian's
``libompl-dev`` and ``libfcl-dev`` (installed with apt-get when missing). It reads the same
meshes (exported as text), the same bounds, start and goal, and checks motions with our local
planner's rule (same steps, same interpolation, in order up to the first invalid point); its
state check is OMPL.app's (the bounds, then one ``fcl::collide``). It seeds
``ompl::RNG::setSeed`` with the same seeds, one process per run.

Our side is :func:`vizmo.planning.run.plan_request` (no simplification) in this process, its
checks by :mod:`vizmo.planning.validity` (a :class:`StateChecker` per state, motions checked in
order with an early exit).

Times are solve times: ours :attr:`QueryOutcome.time` (the planner's ``solve()`` calls of the
query), C++ the ``solve()`` call; checks/s is collision checks over that time. Our checks obey
more rules than OMPL.app's (every hull vertex inside the boundary, containment in closed
bodies); see the notes printed at the end.

Run: ``.venv/bin/python bench/bench_planning.py [--seeds N] [--time-limit S] [--planners ...]``
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import statistics
import subprocess
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from vizmo.collision import CollisionWorld
from vizmo.kinematics.rotations import euler_to_quaternion
from vizmo.model import Body, Boundary, Environment, Mesh, MultiBody, Query, QuerySet
from vizmo.model.arrays import FloatArray
from vizmo.model.geometry import recentring_offset
from vizmo.planning import run
from vizmo.planning.request import PlanRequest
from vizmo.planning.space import PlanningSpace

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "cpp" / "rigid_plan.cpp"
PACKAGES = [
    "g++",
    "pkg-config",
    "libompl-dev",
    "libfcl-dev",
    "libccd-dev",
    "libeigen3-dev",
    "libboost-dev",
    "libboost-serialization-dev",
    "libboost-filesystem-dev",
    "libboost-system-dev",
]
PLANNERS = ["RRTConnect", "PRM"]
LOW, HIGH = (-6.0, -4.0, -4.0), (6.0, 4.0, 4.0)


# --- the problem -----------------------------------------------------------------------------


def _cylinder(
    radius: float, height: float, axis: str, center: tuple[float, ...]
) -> trimesh.Trimesh:
    """A closed cylinder of 32 sections (128 triangles) along ``axis`` about ``center``."""
    shape = trimesh.creation.cylinder(radius=radius, height=height, sections=32)
    vertices = np.asarray(shape.vertices)[:, {"x": [2, 1, 0], "y": [0, 2, 1], "z": [0, 1, 2]}[axis]]
    flip = axis != "z"  # an odd permutation of the axes turns the faces inside out
    faces = np.asarray(shape.faces)[:, ::-1] if flip else np.asarray(shape.faces)
    return trimesh.Trimesh(vertices + np.asarray(center), faces, process=False)


def _mesh(parts: list[trimesh.Trimesh]) -> Mesh:
    vertices, faces, offset = [], [], 0
    for part in parts:
        vertices.append(np.asarray(part.vertices))
        faces.append(np.asarray(part.faces) + offset)
        offset += len(part.vertices)
    return Mesh(vertices=np.concatenate(vertices), faces=np.concatenate(faces))


def rigid_problem() -> tuple[Environment, QuerySet]:
    """The benchmark problem: the L robot, the world mesh, the start left of the wall and the
    goal right of it."""
    robot = [
        _cylinder(0.15, 1.2, "x", (0.45, 0.0, 0.0)),
        _cylinder(0.15, 0.8, "y", (0.0, 0.25, 0.0)),
    ]
    window_lo, window_hi = (-0.2, -0.9), (1.0, 0.3)  # y, z of the hole in the wall at x = 0
    # Four closed boxes around the window, overlapping (no shared vertices: the mesh stays
    # closed, so containment in it is tested as for any closed obstacle).
    lap = 0.05
    wall = [
        trimesh.creation.box(bounds=[(-0.2, LOW[1], LOW[2]), (0.2, window_lo[0], HIGH[2])]),
        trimesh.creation.box(bounds=[(-0.2, window_hi[0], LOW[2]), (0.2, HIGH[1], HIGH[2])]),
        trimesh.creation.box(
            bounds=[(-0.2, window_lo[0] - lap, LOW[2]), (0.2, window_hi[0] + lap, window_lo[1])]
        ),
        trimesh.creation.box(
            bounds=[(-0.2, window_lo[0] - lap, window_hi[1]), (0.2, window_hi[0] + lap, HIGH[2])]
        ),
    ]
    clutter = [
        trimesh.creation.icosphere(subdivisions=3, radius=0.9).apply_translation((-3.0, 1.8, 1.5)),
        trimesh.creation.icosphere(subdivisions=3, radius=0.9).apply_translation((3.2, -1.5, -1.8)),
    ]
    for x, y in ((-2.0, -2.0), (-4.0, 2.5), (-1.5, 1.0), (2.0, 2.0), (4.0, -2.5), (1.5, -0.8)):
        clutter.append(_cylinder(0.3, 7.0, "z", (x, y, 0.0)))
    meshes = {"robot": _mesh(robot), "world": _mesh(wall + clutter)}
    environment = Environment(
        boundary=Boundary(shape="box", ranges=list(zip(LOW, HIGH, strict=True))),
        multibodies=[
            MultiBody(
                kind="active",
                bodies=[Body(mesh="robot", base_type="volumetric", base_motion="rotational")],
            ),
            MultiBody(kind="passive", bodies=[Body(mesh="world", recenter="none")]),
        ],
        meshes=meshes,
    )
    start = [-4.5, -1.0, 0.5, 0.3, 0.0, 0.4]
    goal = [4.5, 1.0, -0.5, 0.0, 1.2, -0.5]
    return environment, QuerySet(queries=[Query(waypoints={0: np.array([start, goal])})])


def export_problem(environment: Environment, queries: QuerySet, resolution: float) -> str:
    """The problem as rigid_plan.cpp reads it: the robot in its body frame (our collision
    geometry's vertices), the world in world frame, bounds, start and goal as quaternions."""
    world = CollisionWorld(environment)
    space = PlanningSpace(environment, world.scene_bounds())
    body = environment.robots[0].bodies[0]
    robot = environment.meshes[body.mesh]
    robot_vertices = np.asarray(robot.vertices) + recentring_offset(robot, body.recenter)
    obstacle = environment.meshes[environment.obstacles[0].bodies[0].mesh]
    lines: list[str] = []

    def mesh(name: str, vertices: FloatArray, faces: np.ndarray) -> None:
        lines.append(f"{name} {len(vertices)} {len(faces)}")
        lines.extend(" ".join(repr(float(v)) for v in row) for row in vertices)
        lines.extend(" ".join(str(int(i)) for i in row) for row in faces)

    mesh("robot", robot_vertices, np.asarray(robot.faces))
    mesh("world", np.asarray(obstacle.vertices), np.asarray(obstacle.faces))
    lines.append("bounds " + " ".join(repr(v) for v in (*LOW, *HIGH)))
    waypoints = queries.queries[0].waypoints[0]
    for key, config in (("start", waypoints[0]), ("goal", waypoints[-1])):
        w, x, y, z = euler_to_quaternion(config[3:]).tolist()
        lines.append(f"{key} " + " ".join(repr(float(v)) for v in (*config[:3], w, x, y, z)))
    lines.append(f"resolution {resolution!r}")
    lines.append(f"extent {space.components[0].extent!r}")
    return "\n".join(lines) + "\n"


# --- the C++ reference -------------------------------------------------------------------------


def debian_version(package: str) -> str:
    policy = ["apt-cache", "policy", package]
    out = subprocess.run(policy, check=False, capture_output=True, text=True).stdout
    for line in out.splitlines():
        if line.strip().startswith("Installed:"):
            return line.split(":", 1)[1].strip()
    return "unknown"


def ensure_packages() -> None:
    """The Debian packages the C++ side needs, installed with apt-get when missing."""
    have = shutil.which("g++") is not None and shutil.which("pkg-config") is not None
    probe = ["pkg-config", "--exists", "ompl", "fcl", "eigen3"]
    if have and subprocess.run(probe, check=False).returncode == 0:
        return
    sudo = [] if os.geteuid() == 0 else ["sudo"]
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    print("installing Debian packages:", " ".join(PACKAGES), flush=True)
    subprocess.run([*sudo, "apt-get", "update"], check=True, env=env)
    install = ["apt-get", "install", "-y", "--no-install-recommends", *PACKAGES]
    subprocess.run([*sudo, *install], check=True, env=env)


def build() -> Path:
    """rigid_plan built from its source (once per source version) in a temporary folder."""
    digest = hashlib.sha1(SOURCE.read_bytes()).hexdigest()[:12]
    folder = Path(tempfile.gettempdir()) / "vizmo-bench-build"
    folder.mkdir(exist_ok=True)
    binary = folder / f"rigid_plan-{digest}"
    if binary.exists():
        return binary
    flags = subprocess.run(
        ["pkg-config", "--cflags", "--libs", "ompl", "fcl", "eigen3"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.split()
    flags = [f for f in flags if not f.startswith("-L_link_dirs")]
    command = ["g++", "-O2", str(SOURCE), "-o", str(binary), *flags, "-std=c++17"]
    print("building:", " ".join(command), flush=True)
    subprocess.run(command, check=True)
    return binary


def run_cpp(binary: Path, problem: Path, planner: str, limit: float, seed: int) -> dict[str, Any]:
    out = subprocess.run(
        [str(binary), str(problem), planner, repr(limit), str(seed)],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    figures: dict[str, Any] = json.loads(out.strip().splitlines()[-1])
    return figures


# --- running and printing ----------------------------------------------------------------------


def run_ours(
    environment: Environment, queries: QuerySet, planner: str, limit: float, seed: int
) -> dict[str, Any]:
    request = PlanRequest(planner=planner, time_limit=limit, seed=seed, simplify=False)
    result = run.plan_request(environment, queries, request)
    return {
        "solved": result.exact,
        "time": result.queries[0].time,
        "checks": result.collision_checks,
        "nodes": result.nodes,
        "path_length": result.path_length,
    }


def spread(values: list[float]) -> str:
    low, high = np.percentile(values, [25, 75])
    return f"{statistics.median(values):8.3f} [{low:.3f}, {high:.3f}]"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--planners", nargs="*", default=PLANNERS)
    args = parser.parse_args()
    seeds = list(range(1, args.seeds + 1))
    ensure_packages()
    binary = build()
    environment, queries = rigid_problem()
    resolution = PlanRequest().resolution
    folder = Path(tempfile.mkdtemp(prefix="vizmo-bench-"))
    problem = folder / "problem.txt"
    problem.write_text(export_problem(environment, queries, resolution))
    robot_faces = len(environment.meshes["robot"].faces)
    world_faces = len(environment.meshes["world"].faces)
    print(
        f"SE(3) L robot {robot_faces} triangles, world {world_faces} triangles, "
        f"bounds {LOW}..{HIGH}, resolution {resolution}, seeds 1..{args.seeds}, "
        f"time limit {args.time_limit:g} s"
    )
    print(f"load average at the start: {os.getloadavg()[0]:.2f} ({os.cpu_count()} cores)")
    ompl_deb = debian_version("libompl-dev")
    fcl_deb = debian_version("libfcl-dev")
    print(
        f"C++: Debian libompl-dev {ompl_deb}, libfcl-dev {fcl_deb}; "
        f"ours: OMPL {_wheel('ompl')} (Python wheel), python-fcl {_wheel('python-fcl')}"
    )
    for planner in args.planners:
        results: dict[str, list[dict[str, Any]]] = {"C++": [], "ours": []}
        for seed in seeds:  # interleaved: each seed on both sides before the next seed
            results["C++"].append(run_cpp(binary, problem, planner, args.time_limit, seed))
            results["ours"].append(run_ours(environment, queries, planner, args.time_limit, seed))
        print(f"\n{planner}: median solve time [quartiles] s, checks/s (median of runs)")
        cpp_time = statistics.median(r["time"] for r in results["C++"])
        cpp_rate = statistics.median(r["checks"] / r["time"] for r in results["C++"])
        for name, rows in results.items():
            times = [r["time"] for r in rows]
            rate = statistics.median(r["checks"] / r["time"] for r in rows)
            solved = sum(bool(r["solved"]) for r in rows)
            line = (
                f"  {name:13s} time {spread(times)}  checks/s {rate:9.0f}  "
                f"checks {statistics.median(r['checks'] for r in rows):9.0f}  "
                f"solved {solved}/{len(rows)}"
            )
            if name != "C++":
                ratio = statistics.median(times) / cpp_time
                line += f"  time ratio {ratio:5.2f}x  rate ratio {rate / cpp_rate:4.2f}x"
            print(line)
        pure = statistics.median(r["checks"] / r["checker_time"] for r in results["C++"])
        print(f"  C++ checker alone: {pure:9.0f} checks/s (time inside isValid)")
    print(f"\nload average at the end: {os.getloadavg()[0]:.2f}")
    print(
        "\nnotes: targets: time ratio <= 1.5x (goal 1.2x), rate ratio >= 0.8x. Our checks also "
        "test every hull vertex against the boundary and containment in closed bodies "
        "(OMPL.app's: the position's bounds and fcl::collide). Debian 12 ships OMPL "
        f"{ompl_deb} (1.5), our planners are OMPL {_wheel('ompl')}: same algorithms and "
        "defaults for RRTConnect and PRM, different builds."
    )
    shutil.rmtree(folder, ignore_errors=True)


def _wheel(name: str) -> str:
    from importlib import metadata

    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "unknown"


if __name__ == "__main__":
    main()
